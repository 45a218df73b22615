/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mfcc.h: mel-frequency cepstral features of mono audio, for alignment.
 *
 * Frames of FRAME_MS every HOP_MS (times in ms, so that audio at different rates
 * gives comparable frames), pre-emphasis, Hamming window, power spectrum by a
 * radix-2 FFT, a triangular mel filterbank between fmin and fmax (Hz, so the bands
 * are the same at every sample rate), log with a floor relative to the loudest
 * frame, DCT-II. Coefficient 0 is replaced by the frame's log energy relative to
 * the loudest frame (dB / 10, floored), which makes silence look alike whatever the
 * recording's noise or gain. Optional: deltas, cepstral mean normalization (and
 * variance normalization) over the speech frames.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct {
  double frame_ms;     /* window length, default 25 */
  double hop_ms;       /* frame step, default 5 */
  double fmin, fmax;   /* filterbank edges in Hz; fmax is clamped to Nyquist; 60, 7600 */
  guint n_mels;        /* filters, default 26 */
  guint n_ceps;        /* coefficients kept including c0 (log energy), default 13 */
  double floor_db;     /* mel energies and log energy floored this far below the
                          loudest frame (dB, > 0), default 50 */
  double preemphasis;  /* default 0.97, 0 = none */
  gboolean deltas;     /* append first differences (+-2 frames regression), default TRUE */
  gboolean cmn;        /* subtract the mean of c1.. over the speech frames, default TRUE */
  gboolean cvn;        /* and divide by their standard deviation, default FALSE */
  double speech_db;    /* frames within this many dB of the loudest are "speech" for
                          the normalization statistics, default 30 */
} ThMfccOptions;

void th_mfcc_options_init (ThMfccOptions *opts);

/* Features: n_frames = ceil (n_samples / hop) rows of dim floats, row-major.
 * Frame i stands for the time [i * hop_s, (i + 1) * hop_s): its window is centred
 * at (i + 0.5) * hop_s (zeros outside the signal), so the boundary between frames
 * i - 1 and i is at i * hop_s. */
typedef struct {
  guint n_frames;
  guint dim;           /* n_ceps, doubled with deltas */
  double hop_s;        /* frame step in seconds (exactly hop samples / rate) */
  double frame_s;      /* window length in seconds */
  float *data;         /* n_frames * dim */
  float *energy_db;    /* per frame log energy, dB relative to the loudest frame (<= 0) */
} ThFeatures;

#define TH_MFCC_ERROR (th_mfcc_error_quark ())
GQuark th_mfcc_error_quark (void);

typedef enum {
  TH_MFCC_ERROR_OPTION,  /* an option out of range (rate, times, counts) */
  TH_MFCC_ERROR_SHORT,   /* fewer samples than one frame */
} ThMfccError;

ThFeatures *th_mfcc_compute (const ThMfccOptions *opts, const float *samples, gsize n_samples,
                             guint rate, GError **error);
/* The same for S16 samples (scaled to [-1, 1)). */
ThFeatures *th_mfcc_compute_s16 (const ThMfccOptions *opts, const gint16 *samples,
                                 gsize n_samples, guint rate, GError **error);
void th_features_free (ThFeatures *features);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThFeatures, th_features_free)

static inline const float *
th_features_frame (const ThFeatures *f, guint i)
{
  return f->data + (gsize) i * f->dim;
}

/* In-place complex FFT of N (a power of two) points: re/im arrays. Forward
 * (e^{-i...}) without scaling. Exposed for the tests. */
void th_fft (float *re, float *im, guint n);

/* Mel scale (HTK form: 2595 log10 (1 + f / 700)) and back. */
double th_hz_to_mel (double hz);
double th_mel_to_hz (double mel);

G_END_DECLS
