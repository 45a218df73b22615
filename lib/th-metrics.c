/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-metrics.c: TC_avg, VC_avg, SL_avg and cross-correlation. */
#include "th-metrics.h"

#include <math.h>

double
th_metric_tc_avg (const ThPath *path)
{
  return path->n_frames ? path->c1 / path->n_frames : 0.0;
}

double
th_metric_vc_avg (const ThPath *path)
{
  return path->n_frames ? path->c2 / path->n_frames : 0.0;
}

guint
th_metric_segments (const ThUnitTable *table, const guint32 *units, guint n_frames,
                    guint *lengths)
{
  guint n_segments = 0, run = 0;

  for (guint i = 0; i < n_frames; i++) {
    gboolean continues = i > 0 && th_unit_table_successor (table, units[i - 1]) == units[i];
    if (!continues && run > 0) {
      if (lengths)
        lengths[n_segments] = run;
      n_segments++;
      run = 0;
    }
    run++;
  }
  if (run > 0) {
    if (lengths)
      lengths[n_segments] = run;
    n_segments++;
  }
  return n_segments;
}

double
th_metric_sl_avg (const ThUnitTable *table, const guint32 *units, guint n_frames)
{
  guint n_segments = th_metric_segments (table, units, n_frames, NULL);
  return n_segments ? (double) n_frames / n_segments : 0.0;
}

/* Pearson correlation of a[i] and b[i + lag] (stride STRIDE) over the overlap. */
static double
correlation_at (const float *a, const float *b, guint n, guint stride, int lag)
{
  guint start = lag < 0 ? -lag : 0, end = lag > 0 ? n - lag : n;
  double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
  guint m = end - start;

  for (guint i = start; i < end; i++) {
    ma += a[(gsize) i * stride];
    mb += b[(gsize) (i + lag) * stride];
  }
  ma /= m;
  mb /= m;
  for (guint i = start; i < end; i++) {
    double x = a[(gsize) i * stride] - ma, y = b[(gsize) (i + lag) * stride] - mb;
    saa += x * x;
    sbb += y * y;
    sab += x * y;
  }
  if (saa <= 1e-20 || sbb <= 1e-20)
    return 0.0;
  return sab / sqrt (saa * sbb);
}

double
th_ncc_multi (const float *a, const float *b, guint n, guint dims, guint max_lag, int *lag)
{
  double best = -INFINITY;
  int best_lag = 0;

  if (n < 2 || dims == 0) {
    if (lag)
      *lag = 0;
    return 0.0;
  }
  max_lag = MIN (max_lag, n / 2);
  for (int l = -(int) max_lag; l <= (int) max_lag; l++) {
    double sum = 0.0;
    for (guint d = 0; d < dims; d++)
      sum += correlation_at (a + d, b + d, n, dims, l);
    sum /= dims;
    /* prefer the smaller |lag| on ties */
    if (sum > best + 1e-12 || (fabs (sum - best) <= 1e-12 && abs (l) < abs (best_lag))) {
      best = sum;
      best_lag = l;
    }
  }
  if (lag)
    *lag = best_lag;
  return best;
}

double
th_pearson (const double *a, const double *b, guint n)
{
  double ma = 0, mb = 0, sab = 0, saa = 0, sbb = 0;
  if (n == 0)
    return 0.0;
  for (guint i = 0; i < n; i++) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  for (guint i = 0; i < n; i++) {
    double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  return saa > 0 && sbb > 0 ? sab / sqrt (saa * sbb) : 0.0;
}

double
th_ncc (const float *a, const float *b, guint n, guint max_lag, int *lag)
{
  return th_ncc_multi (a, b, n, 1, max_lag, lag);
}
