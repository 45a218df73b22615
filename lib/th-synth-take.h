/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-synth-take.h: one recording ("take") of the synthetic speaker reading a
 * sentence: espeak-ng audio padded to whole video frames, the true phoneme
 * timing, articulators per frame (coarticulated) and idle head motion. The
 * renderer turns a frame of it into pixels; everything follows from the text,
 * the voice and the seed, so a take is reproducible. */
#pragma once

#include <glib.h>

#include "th-coarticulation.h"
#include "th-head-motion.h"
#include "th-head-render.h"
#include "th-synth-version.h"
#include "th-tts.h"

G_BEGIN_DECLS

/* Rest the speaker holds before the first and after the last phoneme. */
#define TH_SYNTH_LEAD_SAMPLES 6615  /* 0.3 s at 22050 Hz */
#define TH_SYNTH_TAIL (TH_SECOND * 3 / 10)

typedef struct {
  char *text;
  char *voice;             /* owned copy of tts.voice */
  ThTtsOptions tts;
  int fps_n, fps_d;
  guint64 seed;
  gint16 *samples;         /* 22050 Hz mono, padded to n_frames exactly */
  gsize n_samples;
  ThTiming *timing;        /* true phonemes, a pause segment to the end */
  guint64 n_frames;
  guint8 *frame_phonemes;  /* ThPhoneme at each frame's middle (th_timing_sample_frames) */
  ThArticulators *art;     /* per frame */
  ThHeadMotion *motion;
} ThSynthTake;

/* Synthesizes TEXT with TTS (voice etc.) at FPS_N/FPS_D. Errors: TH_TTS_ERROR. */
ThSynthTake *th_synth_take_new (const char *text, const ThTtsOptions *tts, int fps_n,
                                int fps_d, guint64 seed, GError **error);
void th_synth_take_free (ThSynthTake *take);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThSynthTake, th_synth_take_free)

/* The face state and head pose of frame I. */
void th_synth_take_frame (const ThSynthTake *take, guint64 i, ThFaceState *state,
                          ThHeadPose *pose);

/* The "recorded" voice of sentence INDEX: VOICE (NULL: a male variant unlike
 * the synthesis default "en"), with rate and pitch varied from SEED. VOICE is
 * not copied. */
void th_synth_voice_for (guint64 seed, guint index, const char *voice, ThTtsOptions *out);

/* Per-frame ground truth as JSON (docs in the tool): TRUTHS has n_frames entries. */
char *th_synth_take_truth_json (const ThSynthTake *take, const char *id, guint width,
                                guint height, const ThRenderTruth *truths,
                                guint64 video_hash, guint64 audio_hash);

/* 64-bit FNV-1a, for frame and audio checksums. */
guint64 th_synth_hash (guint64 hash, const void *data, gsize len);
#define TH_SYNTH_HASH_INIT G_GUINT64_CONSTANT (0xcbf29ce484222325)

G_END_DECLS
