/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval.h: objective evaluation of unit selection on held-out recordings, the
 * paper's FIDM (section 3).
 *
 * A held-out sentence of the database (th_db_sequence_held_out: never offered as
 * units) is a real recording analysed like every other one. Its frames' phonemes are
 * the targets; unit selection (the batch Viterbi search of th-viterbi.h) animates
 * them from the selectable units, and the animation is compared with the recording:
 *
 *   tc_avg        eq. (7), TC of the chosen path per frame (lip synchronisation)
 *   vc_avg        eq. (8), visual cost f per frame (smoothness)
 *   sl_avg        eq. (9), mean length of the runs of consecutively recorded frames
 *   similarity    cross-correlation of the visual parameters of the animation and of
 *                 the recording: th_ncc_multi over TH_EVAL_N_PARAMS parameters per
 *                 frame, the best lag in -TH_EVAL_MAX_LAG .. +TH_EVAL_MAX_LAG frames.
 *                 The parameters are the mouth opening (geometry track "opening") and
 *                 the first three texture parameters (feature dimensions 0, 1, 2 of
 *                 feature group 0: the leading PCA components of the analysis). Each
 *                 is normalised by the Pearson correlation itself (mean removed, unit
 *                 variance per sentence), so the similarity is the mean of the four
 *                 correlations at one common lag, in [-1, 1]. A group 0 with fewer
 *                 than three dimensions contributes what it has.
 *   opening_rmse  RMS of animated minus real mouth opening per frame (lag 0), in
 *                 mouth-image pixels
 *   closed_share  share of the frames whose target is /p b m/ where the animated mouth
 *                 is closed: opening <= lo + TH_EVAL_CLOSED_FRACTION * (hi - lo), lo
 *                 and hi the 5th and 95th percentiles of the opening over the
 *                 selectable units (the speaker's opening range). closed_share_real
 *                 is the same share for the recording itself (what the measure can
 *                 reach); both are NaN for a sentence without /p b m/ frames and the
 *                 means skip them.
 *
 * How the motion moves, against the recording's (trajectory-guided selection is kept
 * only where these say the animation moves more like the speaker):
 *
 *   opening_corr  Pearson correlation of the animated and the real opening, lag 0
 *   jerk          mean |third difference| of the animated opening per frame, px;
 *                 jerk_real the same of the recording
 *   jump_rate     share of the frame-to-frame opening changes larger than the 95th
 *                 percentile of those of all the database's held-out recordings
 *                 (th_evaluator_jump_threshold); jump_rate_real the same of the
 *                 recording (about 0.05 by construction)
 *   tj_avg        mean trajectory distance of the chosen units (th-trajectory.h)
 *   predicted_corr  Pearson correlation of the predictor's opening (the trajectory
 *                 that guides the search) with the real one; NaN without a predictor
 *
 * Speed (training evaluates thousands of weight combinations): the evaluator works
 * out once per sentence and frame what does not depend on the weights wtc, wcc,
 * wccf, wccg: the target windows and the K best candidates by target cost with
 * their TC (TC depends on n and beta1 only). A run then only adds the recorded
 * continuations of the previous frame's best partial paths (they depend on the
 * ranking, see th-candidates.h) and runs th_viterbi_step, so its path is exactly
 * th_viterbi_search's. Parameters with another n or beta1 than the evaluator's
 * base fall back to th_viterbi_search itself.
 *
 * Thread-safety: a ThEvaluator is immutable after th_evaluator_new; any number of
 * threads may call th_evaluator_run* at once (each call has its own scratch).
 */
#pragma once

#include <glib.h>

#include "th-db.h"
#include "th-viterbi.h"

G_BEGIN_DECLS

#define TH_EVAL_N_PARAMS 4           /* opening + texture parameters 0..2 */
#define TH_EVAL_N_TEXTURE 3
#define TH_EVAL_MAX_LAG 2            /* frames, 80 ms at 25 fps */
#define TH_EVAL_CLOSED_FRACTION 0.2  /* of the speaker's opening range */
#define TH_EVAL_DEFAULT_K 200        /* candidates per frame, unitselect's default */
#define TH_EVAL_DEFAULT_VALIDATION_EVERY 4

#define TH_EVAL_ERROR (th_eval_error_quark ())
GQuark th_eval_error_quark (void);

typedef enum {
  TH_EVAL_ERROR_NO_SENTENCES, /* no held-out sentences (in the chosen set) */
  TH_EVAL_ERROR_FPS,          /* the expected frame rate differs from the database's */
  TH_EVAL_ERROR_PARAMS,       /* weights or parameters out of range */
  TH_EVAL_ERROR_INVALID,      /* a bad option (set, split) */
} ThEvalError;

/* Which held-out sentences. The split is deterministic: in the database's order of
 * held-out sequences, number j (from 0) is a validation sentence when
 * j % validation_every == validation_every - 1 (every 4th: 3, 7, 11, ...), a training
 * sentence otherwise. */
typedef enum {
  TH_EVAL_SET_HELD_OUT = 0,  /* all of them */
  TH_EVAL_SET_TRAINING,
  TH_EVAL_SET_VALIDATION,
} ThEvalSet;

/* "held-out", "training", "validation" <-> ThEvalSet; -1 for an unknown name. */
const char *th_eval_set_name (ThEvalSet set);
int th_eval_set_from_name (const char *name);

typedef struct {
  ThEvalSet set;
  guint validation_every;  /* >= 2; 0: TH_EVAL_DEFAULT_VALIDATION_EVERY */
  guint max_sentences;     /* use the first N of the set; 0 = all */
  guint k;                 /* candidates per frame; 0: TH_EVAL_DEFAULT_K */
  guint fps_n, fps_d;      /* the frame rate the caller expects; 0/0: the database's */
  /* base parameters (n, beta1, beta2, p, k_d; the weights are given per run);
   * NULL: th_db_get_weights (the stored ones, or the defaults) */
  const ThCostParams *base;
} ThEvalOptions;

void th_eval_options_init (ThEvalOptions *options);

typedef struct {
  double tc_avg, vc_avg, sl_avg, similarity;
  double opening_rmse;
  double closed_share, closed_share_real; /* NaN without /p b m/ frames */
  double pc;                              /* path cost, eq. (5) */
  double opening_corr, jerk, jerk_real, jump_rate, jump_rate_real, tj_avg, predicted_corr;
  int lag;                                /* of the similarity, frames */
  guint n_frames, n_closure_frames;
} ThEvalResult;

typedef struct _ThEvaluator ThEvaluator;

/* Loads the chosen held-out sentences of DB and precomputes their candidates.
 * Errors: TH_EVAL_ERROR_NO_SENTENCES, _FPS, _INVALID; TH_SEARCH_ERROR for bad base
 * parameters. */
ThEvaluator *th_evaluator_new (ThDb *db, const ThEvalOptions *options, GError **error);
void th_evaluator_free (ThEvaluator *ev);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThEvaluator, th_evaluator_free)

ThDb *th_evaluator_db (const ThEvaluator *ev);
/* The resolved base parameters (weights = th_cost_params_init's). */
void th_evaluator_base_params (const ThEvaluator *ev, ThCostParams *params);
/* PARAMS = the base with the four weights replaced. */
void th_evaluator_params_with_weights (const ThEvaluator *ev, double wtc, double wcc,
                                       double wccf, double wccg, ThCostParams *params);
guint th_evaluator_k (const ThEvaluator *ev);
/* The opening change per frame that counts as a jump, mouth-image pixels. */
double th_evaluator_jump_threshold (const ThEvaluator *ev);
/* The predictor's opening of sentence I per frame (NULL without a predictor). */
const float *th_evaluator_sentence_predicted_opening (const ThEvaluator *ev, guint i);
/* The closure threshold in mouth-image pixels, and the percentiles it comes from. */
double th_evaluator_closed_threshold (const ThEvaluator *ev, double *lo, double *hi);

guint th_evaluator_n_sentences (const ThEvaluator *ev);
const char *th_evaluator_sentence_name (const ThEvaluator *ev, guint i);
guint th_evaluator_sentence_frames (const ThEvaluator *ev, guint i);
/* The sentence's database sequence index. */
guint th_evaluator_sentence_sequence (const ThEvaluator *ev, guint i);
/* Its target phonemes (n_frames) and the real mouth opening per frame. */
const guint8 *th_evaluator_sentence_targets (const ThEvaluator *ev, guint i);
const float *th_evaluator_sentence_opening (const ThEvaluator *ev, guint i);

/* Checks the weights of PARAMS: finite, >= 0, at most 1e6, wtc > 0 and wcc * wccf or
 * wcc * wccg > 0 (otherwise the search has nothing to trade); TH_EVAL_ERROR_PARAMS. */
gboolean th_eval_check_weights (const ThCostParams *params, GError **error);

/* Sentence I with PARAMS (resolved against the database's table; the weights
 * checked by th_eval_check_weights). PATH_OUT, if given, gets the chosen path
 * (units are database unit indices); ANIMATED_OPENING, if given, n_frames values. */
gboolean th_evaluator_run_sentence (const ThEvaluator *ev, guint i, const ThCostParams *params,
                                    ThEvalResult *result, ThPath **path_out,
                                    float *animated_opening, GError **error);

/* Every sentence: PER_SENTENCE (n_sentences entries, may be NULL) and MEAN (means
 * over sentences; closed shares over the sentences that have /p b m/ frames). */
gboolean th_evaluator_run (const ThEvaluator *ev, const ThCostParams *params,
                           ThEvalResult *per_sentence, ThEvalResult *mean, GError **error);

/* The means of N results as th_evaluator_run gives them (lag 0). */
void th_eval_results_mean (const ThEvalResult *rs, guint n, ThEvalResult *mean);

G_END_DECLS
