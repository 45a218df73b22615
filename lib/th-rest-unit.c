/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-rest-unit.c: the database's mouth at rest. */
#include "th-rest-unit.h"

#include <math.h>
#include <stdlib.h>

#include "th-units.h"

/* frames of silence wanted on either side of a rest candidate */
#define QUIET_SIDE 2

static int
cmp_float (const void *a, const void *b)
{
  float x = *(const float *) a, y = *(const float *) b;
  return (x > y) - (x < y);
}

/* Median of the N finite values of V (reordered); NaN when none. */
static float
median_finite (float *v, guint n)
{
  guint m = 0;
  for (guint i = 0; i < n; i++)
    if (isfinite (v[i]))
      v[m++] = v[i];
  if (m == 0)
    return NAN;
  qsort (v, m, sizeof (float), cmp_float);
  return m % 2 ? v[m / 2] : 0.5f * (v[m / 2 - 1] + v[m / 2]);
}

/* Median and robust spread (1.4826 MAD, at least a small epsilon) of VALUES at
 * the N units IDX; SCRATCH has room for N. */
static void
robust_stats (const float *values, guint stride, const guint *idx, guint n, float *scratch,
              float *median, float *spread)
{
  float med, mad;

  for (guint i = 0; i < n; i++)
    scratch[i] = values[(gsize) idx[i] * stride];
  med = median_finite (scratch, n);
  for (guint i = 0; i < n; i++)
    scratch[i] = fabsf (values[(gsize) idx[i] * stride] - med);
  mad = median_finite (scratch, n);
  *median = med;
  *spread = isfinite (mad) ? MAX (1.4826f * mad, 1e-3f) : NAN;
}

/* Is unit U silence with QUIET_SIDE silence frames of its sequence on each side? */
static gboolean
quiet (const ThDb *db, const ThDbUnit *units, guint n, guint u)
{
  for (gint d = -QUIET_SIDE; d <= QUIET_SIDE; d++) {
    gint v = (gint) u + d;
    if (v < 0 || v >= (gint) n || units[v].sequence != units[u].sequence
        || (gint) units[v].frame - (gint) units[u].frame != d || units[v].phoneme != TH_PH_SIL)
      return FALSE;
  }
  return TRUE;
}

/* The median opening of the quiet frames (what th_db_rest_run and the rest flags
 * call closed), NaN when there is none: OPENING (stride STRIDE) per unit of UNITS
 * (N), SCRATCH room for N. */
static float
quiet_open_limit (const ThDb *db, const ThDbUnit *units, const float *opening, gsize stride,
                  guint n, float *scratch)
{
  guint n_quiet = 0;
  for (guint u = 0; u < n; u++)
    if (quiet (db, units, n, u))
      scratch[n_quiet++] = opening[(gsize) u * stride];
  return median_finite (scratch, n_quiet);
}

guint
th_db_rest_unit (const ThDb *db)
{
  guint n = th_db_n_selectable_units (db), dim = th_db_dim (db), n_cand = 0, n_closed = 0;
  guint best = 0;
  ThDbUnit *units;
  guint *cand;
  float *geometry, *features, *scratch, q25 = NAN, w_med, w_spread, best_score = G_MAXFLOAT;
  float *f_med, *f_spread;

  g_return_val_if_fail (db != NULL, 0);
  if (n == 0)
    n = th_db_n_units (db);
  if (n <= 1)
    return 0;

  units = g_new (ThDbUnit, n);
  geometry = g_new (float, (gsize) n * TH_DB_N_GEOMETRY);
  features = g_new (float, (gsize) n * MAX (dim, 1));
  cand = g_new (guint, n);
  scratch = g_new (float, n);
  f_med = g_new0 (float, MAX (dim, 1));
  f_spread = g_new0 (float, MAX (dim, 1));
  for (guint u = 0; u < n; u++) {
    th_db_get_unit (db, u, &units[u]);
    th_db_unit_geometry (db, u, geometry + (gsize) u * TH_DB_N_GEOMETRY);
    if (dim > 0)
      th_db_unit_features (db, u, features + (gsize) u * dim);
  }

  /* silence away from speech, else any silence, else every unit */
  for (guint u = 0; u < n; u++)
    if (quiet (db, units, n, u))
      cand[n_cand++] = u;
  if (n_cand == 0)
    for (guint u = 0; u < n; u++)
      if (units[u].phoneme == TH_PH_SIL)
        cand[n_cand++] = u;
  if (n_cand == 0)
    for (guint u = 0; u < n; u++)
      cand[n_cand++] = u;

  /* closed: opening at most the lower quartile */
  for (guint i = 0; i < n_cand; i++)
    scratch[i] = geometry[(gsize) cand[i] * TH_DB_N_GEOMETRY + TH_DB_GEOMETRY_OPENING];
  {
    guint m = 0;
    for (guint i = 0; i < n_cand; i++)
      if (isfinite (scratch[i]))
        scratch[m++] = scratch[i];
    if (m > 0) {
      qsort (scratch, m, sizeof (float), cmp_float);
      q25 = scratch[(m - 1) / 4];
    }
  }
  for (guint i = 0; i < n_cand; i++) {
    float o = geometry[(gsize) cand[i] * TH_DB_N_GEOMETRY + TH_DB_GEOMETRY_OPENING];
    if (!isfinite (q25) || (isfinite (o) && o <= q25))
      cand[n_closed++] = cand[i];
  }
  if (n_closed == 0)
    n_closed = n_cand; /* (no finite opening among them) */

  /* the most typical closed mouth */
  robust_stats (geometry + TH_DB_GEOMETRY_WIDTH, TH_DB_N_GEOMETRY, cand, n_closed, scratch,
                &w_med, &w_spread);
  for (guint d = 0; d < dim; d++)
    robust_stats (features + d, dim, cand, n_closed, scratch, &f_med[d], &f_spread[d]);
  for (guint i = 0; i < n_closed; i++) {
    guint u = cand[i];
    float w = geometry[(gsize) u * TH_DB_N_GEOMETRY + TH_DB_GEOMETRY_WIDTH], score = 0.f, fz = 0.f;
    guint nf = 0;
    if (isfinite (w) && isfinite (w_med) && isfinite (w_spread))
      score += ((w - w_med) / w_spread) * ((w - w_med) / w_spread);
    for (guint d = 0; d < dim; d++) {
      float x = features[(gsize) u * dim + d];
      if (!isfinite (x) || !isfinite (f_med[d]) || !isfinite (f_spread[d]))
        continue;
      fz += ((x - f_med[d]) / f_spread[d]) * ((x - f_med[d]) / f_spread[d]);
      nf++;
    }
    if (nf > 0)
      score += fz / nf;
    if (score < best_score) {
      best_score = score;
      best = u;
    }
  }

  g_free (units);
  g_free (geometry);
  g_free (features);
  g_free (cand);
  g_free (scratch);
  g_free (f_med);
  g_free (f_spread);
  return best;
}

guint
th_db_mouth_flags (const ThDb *db, guint8 *flags)
{
  guint n = th_db_n_selectable_units (db), n_quiet = 0, n_flagged = 0;
  ThDbUnit *units;
  float *geometry, *scratch, open_limit, w_med = NAN, w_spread = NAN;
  guint *quiet_idx;

  g_return_val_if_fail (db != NULL && (flags != NULL || n == 0), 0);
  units = g_new (ThDbUnit, MAX (n, 1));
  geometry = g_new (float, (gsize) MAX (n, 1) * TH_DB_N_GEOMETRY);
  scratch = g_new (float, MAX (n, 1));
  quiet_idx = g_new (guint, MAX (n, 1));
  for (guint u = 0; u < n; u++) {
    th_db_get_unit (db, u, &units[u]);
    th_db_unit_geometry (db, u, geometry + (gsize) u * TH_DB_N_GEOMETRY);
    flags[u] = 0;
  }
  for (guint u = 0; u < n; u++)
    if (quiet (db, units, n, u))
      quiet_idx[n_quiet++] = u;
  open_limit = quiet_open_limit (db, units, geometry + TH_DB_GEOMETRY_OPENING, TH_DB_N_GEOMETRY, n,
                                scratch);
  if (n_quiet > 0)
    robust_stats (geometry + TH_DB_GEOMETRY_WIDTH, TH_DB_N_GEOMETRY, quiet_idx, n_quiet, scratch,
                  &w_med, &w_spread);
  /* at least 5% of the width: most quiet frames of a still speaker share one width */
  if (isfinite (w_med))
    w_spread = MAX (w_spread, 0.05f * fabsf (w_med));
  /* closed: the opening range's lower fifth */
  {
    guint m = 0;
    for (guint u = 0; u < n; u++)
      if (isfinite (geometry[(gsize) u * TH_DB_N_GEOMETRY + TH_DB_GEOMETRY_OPENING]))
        scratch[m++] = geometry[(gsize) u * TH_DB_N_GEOMETRY + TH_DB_GEOMETRY_OPENING];
    if (m > 0) {
      float lo, hi, limit;
      qsort (scratch, m, sizeof (float), cmp_float);
      lo = scratch[(gsize) (0.05 * (m - 1))];
      hi = scratch[(gsize) (0.95 * (m - 1))];
      limit = lo + TH_CLOSED_FRACTION * (hi - lo);
      for (guint u = 0; u < n; u++) {
        float o = geometry[(gsize) u * TH_DB_N_GEOMETRY + TH_DB_GEOMETRY_OPENING];
        if (isfinite (o) && o <= limit) {
          flags[u] |= TH_UNIT_CLOSED;
          n_flagged += flags[u] == TH_UNIT_CLOSED;
        }
      }
    }
  }
  for (guint i = 0; i < n_quiet; i++) {
    const float *g = geometry + (gsize) quiet_idx[i] * TH_DB_N_GEOMETRY;
    float o = g[TH_DB_GEOMETRY_OPENING], w = g[TH_DB_GEOMETRY_WIDTH];
    /* a track the file lacks (NaN) does not rule a unit out */
    gboolean closed = !isfinite (open_limit) || !isfinite (o) || o <= open_limit;
    gboolean typical = !isfinite (w_med) || !isfinite (w) || !isfinite (w_spread)
                       || fabsf (w - w_med) <= TH_REST_WIDTH_SPREAD * w_spread;
    if (closed && typical) {
      n_flagged += flags[quiet_idx[i]] == 0;
      flags[quiet_idx[i]] |= TH_UNIT_AT_REST;
    }
  }
  g_free (units);
  g_free (geometry);
  g_free (scratch);
  g_free (quiet_idx);
  return n_flagged;
}

guint
th_db_rest_run (const ThDb *db, guint *first)
{
  guint n = th_db_n_selectable_units (db), best_first = 0, best_n = 0;
  ThDbUnit *units;
  float *opening, *scratch, limit;
  gboolean *ok;

  g_return_val_if_fail (db != NULL && first != NULL, 0);
  units = g_new (ThDbUnit, MAX (n, 1));
  opening = g_new (float, MAX (n, 1));
  scratch = g_new (float, MAX (n, 1));
  ok = g_new0 (gboolean, MAX (n, 1));
  for (guint u = 0; u < n; u++) {
    float g[TH_DB_N_GEOMETRY];
    th_db_get_unit (db, u, &units[u]);
    th_db_unit_geometry (db, u, g);
    opening[u] = g[TH_DB_GEOMETRY_OPENING];
  }
  limit = quiet_open_limit (db, units, opening, 1, n, scratch);
  for (guint u = 0; u < n; u++)
    ok[u] = quiet (db, units, n, u) && (!isfinite (limit) || (isfinite (opening[u]) && opening[u] <= limit));

  /* the longest run of consecutive frames of one sequence */
  for (guint u = 0; u < n;) {
    guint v = u;
    if (!ok[u]) {
      u++;
      continue;
    }
    while (v + 1 < n && ok[v + 1] && units[v + 1].sequence == units[u].sequence
           && units[v + 1].frame == units[v].frame + 1)
      v++;
    if (v - u + 1 > best_n) {
      best_n = v - u + 1;
      best_first = u;
    }
    u = v + 1;
  }
  g_free (units);
  g_free (opening);
  g_free (scratch);
  g_free (ok);

  if (best_n < TH_REST_RUN_MIN) {
    *first = th_db_rest_unit (db);
    return 1;
  }
  /* the middle of a long run: its edges are nearest to speech */
  if (best_n > TH_REST_RUN_MAX) {
    best_first += (best_n - TH_REST_RUN_MAX) / 2;
    best_n = TH_REST_RUN_MAX;
  }
  *first = best_first;
  return best_n;
}

guint
th_rest_run_unit (guint first, guint n, guint64 k)
{
  guint64 period;
  if (n <= 1)
    return first;
  period = 2 * (guint64) (n - 1);
  k %= period;
  return first + (guint) (k < n ? k : period - k);
}
