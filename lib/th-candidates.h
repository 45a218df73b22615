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
} ThCandidate;

/* One frame of the trellis. */
typedef struct {
  guint n;            /* candidates */
  ThCandidate *cand;  /* [n] */
  double *acc;        /* [n] best path cost ending here; INFINITY where excluded */
  gint32 *back;       /* [n] index into the previous column, -1 in the first */
  guint32 *order;     /* [n] candidate indices by acc, best first, finite ones only */
  guint n_ranked;     /* entries of order */
} ThColumn;

/* The viseme whose units stand in for VIS: VIS itself when the table has units of
 * it, otherwise the viseme with units whose representative phoneme is visually
 * closest (M of eq. (1)). A table with no units at all gives TH_N_VISEMES. */
ThViseme th_candidates_viseme (const ThUnitTable *table, ThViseme vis);

typedef struct _ThCandidateSelector ThCandidateSelector;

/* K = 0 keeps every unit of the viseme (no pruning, no continuations needed). */
ThCandidateSelector *th_candidate_selector_new (const ThUnitTable *table,
                                                const ThCostParams *params, guint k);
void th_candidate_selector_free (ThCandidateSelector *selector);
/* The most candidates a column can get: the room that OUT needs. 0 for an empty table. */
guint th_candidate_selector_capacity (const ThCandidateSelector *selector);
/* Fills OUT with the candidates of a frame whose target window (frames i-n .. i+n)
 * is TARGETS, given the previous frame's ranked column PREV (NULL at the start).
 * Returns the number written. */
guint th_candidate_selector_select (ThCandidateSelector *selector, const guint8 *targets,
                                    const ThColumn *prev, ThCandidate *out);

G_END_DECLS
