/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-candidates.h: the candidate list of one frame (paper section 2.2.1): the
 * units of the target's viseme, pruned to the K best by target cost, plus the
 * recorded continuations of the previous frame's best partial paths.
 *
 * Why the continuations: the cheapest transitions (skip cost 0) lead to the frame
 * recorded next, and pruning by target cost alone throws them away whenever their
 * context matches a little worse; keeping up to K of them (those of the best
 * partial paths first) brings the pruned search close to the unpruned one. */
#pragma once

#include "th-cost.h"

G_BEGIN_DECLS

typedef struct {
  guint32 unit;
  float tc;      /* target cost, eq. (1) */
  float tj;      /* trajectory distance (th-trajectory.h); 0 when the term is off */
} ThCandidate;

/* One frame of the trellis. */
typedef struct {
  guint n;            /* candidates */
  ThCandidate *cand;  /* [n] */
  double *acc;        /* [n] best path cost ending here; INFINITY where excluded */
  gint32 *back;       /* [n] index into the previous column, -1 in the first */
  /* The finite candidates by (acc, index), best first, sorted lazily: the search
   * reads only the first few, so order[0 .. n_sorted) is sorted and the rest waits
   * in a binary heap. Read through th_column_ranked(). */
  guint32 *order;     /* [n] */
  guint32 *heap;      /* [n] */
  guint n_ranked;     /* finite candidates */
  guint n_sorted;     /* entries of order sorted so far */
  guint heap_n;       /* entries left in heap */
} ThColumn;

/* Ranks COL's finite candidates (after its acc are final). */
void th_column_rank (ThColumn *col);
/* Sorts the first WANT ranked entries (or all there are). */
void th_column_extend (ThColumn *col, guint want);

/* The index of COL's R-th best finite candidate, R < n_ranked. The column is a
 * lazy cache: reading it may sort a little more, hence the cast. */
static inline guint32
th_column_ranked (const ThColumn *col, guint r)
{
  if (r >= col->n_sorted)
    th_column_extend ((ThColumn *) col, r + 1);
  return col->order[r];
}

/* Restricts COL to its candidate J (a decision): the only finite one. */
void th_column_fix (ThColumn *col, guint32 j);

typedef struct {
  double acc;
  guint32 index;
  guint32 next;
} ThContinuation;

/* Appends to OUT (holding N candidates, all set in MARKED) up to K recorded
 * continuations of PREV's partial paths, those of the best (acc, index) first:
 * the unit recorded right after a candidate's, when it has viseme VIS and is not
 * MARKED; their target costs from TARGETS with the weights V (th_target_weights),
 * their trajectory distances to PREDICTED (NULL: 0, the term is off).
 * Marks what it adds. WORK has room for prev->n. Returns the new count. */
guint th_candidates_add_continuations (const ThUnitTable *table, const ThCostParams *params,
                                       const float *v, const guint8 *targets,
                                       const float *predicted, ThViseme vis,
                                       const ThColumn *prev, guint k, guint8 *marked,
                                       ThContinuation *work, ThCandidate *out, guint n);

/* The viseme whose units stand in for VIS: VIS itself when the table has units of
 * it, otherwise the viseme with units whose representative phoneme is visually
 * closest (M of eq. (1)). A table with no units at all gives TH_N_VISEMES. */
ThViseme th_candidates_viseme (const ThUnitTable *table, ThViseme vis);

typedef struct _ThCandidateSelector ThCandidateSelector;

/* K = 0 keeps every unit of the viseme (no pruning, no continuations needed).
 * With the trajectory term on (th_cost_trajectory) the K best are those of the
 * lowest wtc * TC + wtraj * TJ, otherwise of the lowest TC. */
ThCandidateSelector *th_candidate_selector_new (const ThUnitTable *table,
                                                const ThCostParams *params, guint k);
void th_candidate_selector_free (ThCandidateSelector *selector);
/* The most candidates a column can get: the room that OUT needs. 0 for an empty table. */
guint th_candidate_selector_capacity (const ThCandidateSelector *selector);
/* Fills OUT with the candidates of a frame whose target window (frames i-n .. i+n)
 * is TARGETS, given the previous frame's ranked column PREV (NULL at the start).
 * PREDICTED: the frame's predicted visual parameters (th_trajectory_predict), needed
 * when th_candidate_selector_trajectory is not NULL, ignored otherwise.
 * Returns the number written. */
guint th_candidate_selector_select (ThCandidateSelector *selector, const guint8 *targets,
                                    const float *predicted, const ThColumn *prev,
                                    ThCandidate *out);
/* The mouth flags' rule (th_unit_table_set_mouth_flags) on the N candidates OUT of a
 * frame whose target window is TARGETS: where the window is all silence only the
 * units at rest stay (and if none of them is among OUT, every rest unit up to ROOM,
 * their target costs with the weights V, trajectory distances to PREDICTED or 0);
 * where the target is /p b m/ only the closed ones (all of them if none is closed).
 * Returns the new count; a table without flags keeps all. th_candidate_selector_select
 * applies it last, after the continuations. */
guint th_candidates_keep_mouth (const ThUnitTable *table, const ThCostParams *params,
                                const float *v, const guint8 *targets, const float *predicted,
                                guint room, ThCandidate *out, guint n);
/* Whether th_candidate_selector_select applies the mouth rule (the default TRUE);
 * a caller that adds candidates of its own applies th_candidates_keep_mouth itself. */
void th_candidate_selector_set_mouth_rule (ThCandidateSelector *selector, gboolean apply);

/* The predictor the selector scores with, NULL when the trajectory term is off. */
const ThTrajectory *th_candidate_selector_trajectory (const ThCandidateSelector *selector);

G_END_DECLS
