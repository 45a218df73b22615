/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-av-offset.h: the audio/video offset of a talking-head clip, estimated from the
 * clip alone: a mouth-opening signal (one value per video frame) cross-correlated
 * with the audio amplitude envelope.
 *
 * The envelope of frame k is the RMS amplitude of the audio over the interval the
 * frame is shown, [k T - d, (k+1) T - d), for every lag d in steps of a
 * millisecond, so the offset is resolved below a frame without interpolating a
 * curve sampled once per frame. Both signals are smoothed by a centred moving
 * average of about 0.12 s first, which keeps the pixel noise of an opening
 * measure from pinning the peak to one frame.
 *
 * The envelope is linear, not in dB: in dB the pauses (breath, room noise, 40 dB
 * under the vowels) weigh as much as speech, and the estimate scatters twice as
 * much. A long detrending average is available but off by default: on the
 * synthetic speaker's 40 recordings it put fewer clips near the median (28/40
 * against 33/40).
 *
 * The opening and the sound are not one signal delayed: a mouth opens before its
 * vowel sounds and stays open while the sound decays. The estimate therefore has a
 * speaker's own lag even on in-sync recordings. th_av_offset_pool measures that on
 * a set of recordings (the mean correlation curve of many clips has one clear
 * peak where single clips of 3 s do not), and the offset of a synthesized clip
 * is best read against it.
 *
 * Sign: offset > 0 when the VIDEO LAGS the audio (the mouth moves after the sound).
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct {
  double max_lag_s;     /* lags searched: -max_lag_s .. +max_lag_s (0.4 s) */
  double step_s;        /* lag resolution (0.001 s) */
  double smooth_s;      /* centred moving average, both signals (0.12 s; 0 = off) */
  double detrend_s;     /* long moving average subtracted, both signals (0 = off) */
} ThAvOffsetParams;

void th_av_offset_params_init (ThAvOffsetParams *params);

typedef struct {
  double offset_s;      /* the lag of the correlation peak, seconds, + = video late */
  double peak;          /* Pearson correlation at the peak */
  double second;        /* the highest correlation 3 frames or more from the peak */
  guint n_lags;         /* curve[i] is the correlation at lag first_lag_s + i step_s */
  double first_lag_s;
  double step_s;
  double frame_s;       /* the frame duration the curve was measured at */
  guint n_clips;        /* clips averaged into the curve (1 for one estimate) */
  double *curve;        /* g_free */
} ThAvOffset;

/* Estimates the offset between OPENING (N_FRAMES values at FPS_N/FPS_D, frame k
 * shown from k T) and AUDIO (N_SAMPLES mono samples at RATE Hz, sample 0 at time
 * AUDIO_START_S on the video's clock). PARAMS may be NULL (the defaults). Fails
 * (G_IO_ERROR_INVALID_DATA) when the clip is shorter than 8 frames or than twice
 * the lag range, or when the opening or the audio does not change. */
gboolean th_av_offset_estimate (const float *opening, guint n_frames, int fps_n, int fps_d,
                                const float *audio, gsize n_samples, guint rate,
                                double audio_start_s, const ThAvOffsetParams *params,
                                ThAvOffset *out, GError **error);

/* Adds CLIP's curve into POOLED (zeroed the first time: ThAvOffset pooled = { 0 })
 * and sets POOLED's peak from the mean curve. Fails when the curves were measured
 * on other lags or at another frame rate. */
gboolean th_av_offset_pool (ThAvOffset *pooled, const ThAvOffset *clip, GError **error);

void th_av_offset_clear (ThAvOffset *result);

G_END_DECLS
