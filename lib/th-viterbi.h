/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-viterbi.h: the Viterbi search of unit selection (paper section 2.2.1) over a
 * whole utterance (batch), and the column step that the incremental search
 * (th-search.h) shares.
 */
#pragma once

#include "th-candidates.h"
#include "th-search-error.h"

G_BEGIN_DECLS

/* The chosen path with its costs. Frame 0 has no predecessor: vc = sc = 0. */
typedef struct {
  guint n_frames;
  guint32 *units;   /* unit per frame */
  float *tc;        /* TC(i, S_i), eq. (1) */
  float *vc;        /* f(S_i, S_i-1), eq. (3) */
  float *sc;        /* g(S_i, S_i-1), eq. (4) */
  float *tj;        /* trajectory distance TJ(i, S_i); 0 where the table has no predictor */
  double c1, c2, c3; /* sums of tc, vc, sc: eq. (6) */
  double c4;        /* sum of tj */
  double pc;        /* wtc * C1 + wtraj * C4 + wcc * wccf * C2 + wcc * wccg * C3, eq. (5)/(6) */
} ThPath;

ThPath *th_path_new (guint n_frames);
void th_path_free (ThPath *path);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThPath, th_path_free)

/* Fills tc, vc, sc, tj and the sums of PATH from its units, for TARGETS (one phoneme
 * per frame). Used by both searches, and to score any given path. tj is measured
 * whenever the table has a predictor, whatever wtraj is. */
void th_path_score (ThPath *path, const ThUnitTable *table, const ThCostParams *params,
                    const guint8 *targets);

typedef struct _ThStepScratch ThStepScratch;
ThStepScratch *th_step_scratch_new (const ThUnitTable *table, guint max_candidates);
void th_step_scratch_free (ThStepScratch *scratch);

/* acc and back of CUR from PREV (NULL for the first frame of an utterance):
 *   acc[j] = wtc * tc_j + wtraj * tj_j + min_i (prev.acc[i] + wcc * CC(j, i)),
 * then CUR's order (its finite candidates by acc). Exact, but it skips
 * predecessors that cannot win: the near ones (same sentence, fewer than p frames
 * apart, found through the recording order) are tried first, then the others in
 * order of their acc until prev.acc[i] + wcc * wccg * w_p (their skip cost alone)
 * reaches the best. */
void th_viterbi_step (const ThUnitTable *table, const ThCostParams *params,
                      const ThColumn *prev, ThColumn *cur, ThStepScratch *scratch);

/* The target window of frame I (frames i-n .. i+n, SIL outside 0 .. n_frames-1). */
void th_target_window (const guint8 *targets, guint64 n_frames, guint64 i, guint n,
                       guint8 *window);

/* Batch search over N_FRAMES target phonemes. K = 0 keeps every candidate of the
 * viseme, otherwise the K best by target cost and up to K continuations (see
 * th-candidates.h). PARAMS must be resolved
 * (th_cost_params_resolve). Returns NULL with TH_SEARCH_ERROR when the table has no
 * units or the parameters are invalid. */
ThPath *th_viterbi_search (const ThUnitTable *table, const ThCostParams *params,
                           const guint8 *targets, guint n_frames, guint k, GError **error);

G_END_DECLS
