/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-metrics.h: the objective criteria of paper section 3 (FIDM). */
#pragma once

#include "th-viterbi.h"

G_BEGIN_DECLS

/* Eq. (7): C1 / N. */
double th_metric_tc_avg (const ThPath *path);
/* Eq. (8): C2 / N (the paper divides by N, not by the N-1 transitions). */
double th_metric_vc_avg (const ThPath *path);
/* Eq. (9): the mean length of the runs of consecutively recorded frames (same
 * sequence, frame numbers increasing by one). 0 for an empty path. */
double th_metric_sl_avg (const ThUnitTable *table, const guint32 *units, guint n_frames);
/* The segment lengths themselves; returns the number of segments, LENGTHS may be
 * NULL (room for n_frames otherwise). */
guint th_metric_segments (const ThUnitTable *table, const guint32 *units, guint n_frames,
                          guint *lengths);

/* Normalised cross-correlation of two trajectories of N samples: the largest
 * Pearson correlation of A[i] and B[i + lag] over their overlap, for lags
 * -MAX_LAG .. MAX_LAG (frames; B lags A for lag > 0). MAX_LAG is clamped so the
 * overlap keeps at least half the samples. A constant trajectory correlates 0.
 * The lag found goes to *LAG (may be NULL). */
double th_ncc (const float *a, const float *b, guint n, guint max_lag, int *lag);
/* The Pearson correlation of A and B (N doubles each); 0 when either is constant. */
double th_pearson (const double *a, const double *b, guint n);

/* The same over DIMS parameters at once (A and B row-major, N x DIMS): at each
 * lag the mean of the per-parameter correlations, the best lag's mean returned. */
double th_ncc_multi (const float *a, const float *b, guint n, guint dims, guint max_lag,
                     int *lag);

G_END_DECLS
