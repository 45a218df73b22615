/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-dtw.h: dynamic time warping of two sequences, with step patterns that limit
 * the slope, a Sakoe-Chiba band and optional open begin / end.
 *
 * Sequence A has n elements (indexed i), B has m (indexed j). The path runs from
 * (0, 0) to (n - 1, m - 1), or, with open_begin / open_end, from (0, j0) to
 * (n - 1, j1) for any j0 <= j1 (A is then matched to a part of B). The cost of a
 * path is the weighted sum of the local distances it visits (weights as the step
 * pattern says; every step's weights add up to di + dj, so costs of paths of
 * different shapes compare fairly: "symmetric" normalization by n + m).
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef enum {
  /* (1,1) weight 2, (1,0) and (0,1) weight 1: any slope */
  TH_DTW_STEP_SYMMETRIC,
  /* Sakoe-Chiba P = 1/2: (1,1), (1,2), (2,1), (1,3), (3,1): slope 1/3 .. 3 */
  TH_DTW_STEP_P05,
  /* Sakoe-Chiba P = 1: (1,1), (1,2), (2,1): slope 1/2 .. 2 */
  TH_DTW_STEP_P1,
} ThDtwStep;

typedef struct {
  ThDtwStep step;
  double band;        /* half width of the band around the diagonal as a fraction of
                         max (n, m); <= 0: no band. Default 0 */
  guint band_min;     /* the band is at least this many elements wide each side */
  gboolean open_begin;/* the path may start at any (0, j) */
  gboolean open_end;  /* the path may end at any (n - 1, j) */
} ThDtwOptions;

void th_dtw_options_init (ThDtwOptions *opts);

/* Local distance of A[i] and B[j]. */
typedef double (*ThDtwDistance) (guint i, guint j, gpointer user_data);

/* A warping path: len cells (i[k], j[k]) with both non-decreasing and every
 * step (0 or 1, 0 or 1) (cells inside a long step are listed too). */
typedef struct {
  guint len;
  guint *i;
  guint *j;
  double cost;         /* total weighted cost */
  double normalized;   /* cost / (number of A + B elements the path covers) */
} ThDtwPath;

#define TH_DTW_ERROR (th_dtw_error_quark ())
GQuark th_dtw_error_quark (void);

typedef enum {
  TH_DTW_ERROR_EMPTY,    /* a sequence is empty */
  TH_DTW_ERROR_NO_PATH,  /* the slope constraints or the band allow no path */
  TH_DTW_ERROR_SIZE,     /* the band table would be too large */
} ThDtwError;

ThDtwPath *th_dtw (const ThDtwOptions *opts, guint n, guint m, ThDtwDistance distance,
                   gpointer user_data, GError **error);
/* With the Euclidean distance of rows of two row-major matrices (DIM columns);
 * WEIGHTS (DIM values, may be NULL) scale each dimension's squared difference. */
ThDtwPath *th_dtw_vectors (const ThDtwOptions *opts, const float *a, guint n, const float *b,
                           guint m, guint dim, const float *weights, GError **error);
void th_dtw_path_free (ThDtwPath *path);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThDtwPath, th_dtw_path_free)

/* For every element i of A, the first and last j the path pairs with it (arrays of
 * n values, allocated by the caller). */
void th_dtw_path_ranges (const ThDtwPath *path, guint n, guint *first_j, guint *last_j);

G_END_DECLS
