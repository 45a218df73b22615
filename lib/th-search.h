/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-search.h: incremental (live) unit selection with a bounded lookahead.
 *
 * Target phonemes arrive one video frame at a time. Frame i is scored once the
 * target context needs nothing unknown (frames up to i+n are known); frame t is
 * decided once frames up to t+L are scored, as the unit the surviving partial
 * paths favour together (each weighted by its cost behind the best), and is then
 * fixed, so later decisions stay consistent with what was
 * emitted. Frames on which all surviving partial paths already agree are decided
 * at once (early emission). With L at least the utterance's length the result is
 * the batch search's.
 *
 *   ThSearch *s = th_search_new (table, &params, 200, 8, &error);
 *   for each frame: th_search_push (s, phoneme);
 *                   while (th_search_pop (s, &d)) show (d.unit);
 *   at the end:     th_search_finish (s); while (th_search_pop (s, &d)) ...
 */
#pragma once

#include "th-viterbi.h"

G_BEGIN_DECLS

typedef struct {
  guint64 frame;   /* index of the frame in the utterance */
  guint32 unit;
  float tc;        /* eq. (1) */
  float vc;        /* eq. (3) against the previous decision (0 at the start) */
  float sc;        /* eq. (4) against the previous decision (0 at the start) */
} ThDecision;

typedef struct _ThSearch ThSearch;

/* PARAMS is copied and resolved against TABLE. K as in th_viterbi_search; LAG is
 * L in frames. */
ThSearch *th_search_new (const ThUnitTable *table, const ThCostParams *params, guint k,
                         guint lag, GError **error);
void th_search_free (ThSearch *search);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThSearch, th_search_free)

/* The next frame's target phoneme. */
void th_search_push (ThSearch *search, ThPhoneme target);
/* End of the utterance: every remaining frame is decided by a full traceback.
 * The next push starts a new utterance (frame 0, no predecessor). */
void th_search_finish (ThSearch *search);
/* Takes the oldest decision not yet taken. FALSE when there is none. */
gboolean th_search_pop (ThSearch *search, ThDecision *decision);
/* Forgets the utterance and the decisions not yet taken (a flush). */
void th_search_reset (ThSearch *search);

/* Frames between pushing a target and its decision at the latest: L + n, or
 * L + max (n, TH_TRAJECTORY_REACH = 2) with the trajectory term on (its prediction of
 * a frame reads that far ahead). */
guint th_search_latency_frames (const ThSearch *search);
/* Frames pushed in this utterance and not yet decided. */
guint64 th_search_pending (const ThSearch *search);

/* Runs the incremental search over a whole utterance and returns the emitted path
 * (scored as th_path_score does), for comparisons with the batch search. */
ThPath *th_search_run (const ThUnitTable *table, const ThCostParams *params,
                       const guint8 *targets, guint n_frames, guint k, guint lag,
                       GError **error);

G_END_DECLS
