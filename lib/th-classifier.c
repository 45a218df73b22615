/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-classifier.c: logistic regression, cross-validated by group (th-classifier.h). */
#include "th-classifier.h"

#include <math.h>
#include <string.h>

#define MAX_NEWTON 50

static gboolean
row_ok (const double *row, guint d)
{
  for (guint j = 0; j < d; j++)
    if (!isfinite (row[j]))
      return FALSE;
  return TRUE;
}

/* Solves A x = b (M x M, A symmetric positive definite) by Cholesky; A is overwritten. */
static gboolean
solve_spd (double *a, double *b, guint m)
{
  for (guint j = 0; j < m; j++) {
    double s = a[j * m + j];
    for (guint k = 0; k < j; k++)
      s -= a[j * m + k] * a[j * m + k];
    if (s <= 1e-12)
      return FALSE;
    a[j * m + j] = sqrt (s);
    for (guint i = j + 1; i < m; i++) {
      double t = a[i * m + j];
      for (guint k = 0; k < j; k++)
        t -= a[i * m + k] * a[j * m + k];
      a[i * m + j] = t / a[j * m + j];
    }
  }
  for (guint i = 0; i < m; i++) {
    double t = b[i];
    for (guint k = 0; k < i; k++)
      t -= a[i * m + k] * b[k];
    b[i] = t / a[i * m + i];
  }
  for (gint i = (gint) m - 1; i >= 0; i--) {
    double t = b[i];
    for (guint k = i + 1; k < m; k++)
      t -= a[k * m + i] * b[k];
    b[i] = t / a[i * m + i];
  }
  return TRUE;
}

void
th_logreg_fit (const double *x, const guint8 *labels, guint n, guint d, double lambda,
               double *w, double *mean, double *sd)
{
  guint m = d + 1, used = 0;
  g_autofree double *h = g_new (double, m * m);
  g_autofree double *g = g_new (double, m);
  g_autofree double *z = g_new (double, m);

  memset (w, 0, m * sizeof *w);
  for (guint j = 0; j < d; j++) {
    double s = 0, ss = 0;
    guint k = 0;
    for (guint i = 0; i < n; i++)
      if (row_ok (x + i * d, d)) {
        s += x[i * d + j];
        ss += x[i * d + j] * x[i * d + j];
        k++;
      }
    mean[j] = k ? s / k : 0;
    sd[j] = k > 1 ? sqrt (MAX (ss / k - mean[j] * mean[j], 0)) : 1;
    if (sd[j] < 1e-12)
      sd[j] = 1;
    used = k;
  }
  if (used == 0)
    return;

  /* Newton's method on the penalised log-likelihood */
  for (guint it = 0; it < MAX_NEWTON; it++) {
    double step = 0;
    memset (h, 0, m * m * sizeof *h);
    memset (g, 0, m * sizeof *g);
    for (guint i = 0; i < n; i++) {
      const double *row = x + i * d;
      double t = 0, p, r, v;
      if (!row_ok (row, d))
        continue;
      for (guint j = 0; j < d; j++)
        z[j] = (row[j] - mean[j]) / sd[j];
      z[d] = 1;
      for (guint j = 0; j < m; j++)
        t += w[j] * z[j];
      p = 1 / (1 + exp (-t));
      r = p - labels[i];
      v = MAX (p * (1 - p), 1e-9);
      for (guint j = 0; j < m; j++) {
        g[j] += r * z[j];
        for (guint k = 0; k <= j; k++)
          h[j * m + k] += v * z[j] * z[k];
      }
    }
    for (guint j = 0; j < d; j++) {
      g[j] += lambda * w[j];
      h[j * m + j] += lambda;
    }
    h[d * m + d] += 1e-6;
    for (guint j = 0; j < m; j++)
      for (guint k = j + 1; k < m; k++)
        h[j * m + k] = h[k * m + j];
    if (!solve_spd (h, g, m))
      break;
    for (guint j = 0; j < m; j++) {
      w[j] -= g[j];
      step = MAX (step, fabs (g[j]));
    }
    if (step < 1e-8)
      break;
  }
}

double
th_logreg_predict (const double *row, guint d, const double *w, const double *mean,
                   const double *sd)
{
  double t = w[d];
  if (!row_ok (row, d))
    return NAN;
  for (guint j = 0; j < d; j++)
    t += w[j] * (row[j] - mean[j]) / sd[j];
  return 1 / (1 + exp (-t));
}

void
th_wilson_interval (guint k, guint n, double *lo, double *hi)
{
  const double z = 1.959964;
  double p, z2n, centre, half;
  if (n == 0) {
    *lo = 0;
    *hi = 1;
    return;
  }
  p = (double) k / n;
  z2n = z * z / n;
  centre = (p + z2n / 2) / (1 + z2n);
  half = z * sqrt (p * (1 - p) / n + z2n / (4.0 * n)) / (1 + z2n);
  *lo = MAX (0, centre - half);
  *hi = MIN (1, centre + half);
}

void
th_logreg_cross_validate (const double *x, const guint8 *labels, const guint *groups, guint n,
                          guint d, double lambda, guint folds, double *predictions,
                          ThClassifierResult *res)
{
  g_autofree double *train = g_new (double, (gsize) MAX (n, 1) * d);
  g_autofree guint8 *train_labels = g_new (guint8, MAX (n, 1));
  g_autofree double *w = g_new (double, d + 1);
  g_autofree double *mean = g_new (double, d);
  g_autofree double *sd = g_new (double, d);

  memset (res, 0, sizeof *res);
  folds = MAX (folds, 2);
  for (guint f = 0; f < folds; f++) {
    guint nt = 0;
    for (guint i = 0; i < n; i++)
      if (groups[i] % folds != f) {
        memcpy (train + (gsize) nt * d, x + (gsize) i * d, d * sizeof *x);
        train_labels[nt++] = labels[i];
      }
    th_logreg_fit (train, train_labels, nt, d, lambda, w, mean, sd);
    for (guint i = 0; i < n; i++) {
      double p;
      if (groups[i] % folds != f)
        continue;
      p = th_logreg_predict (x + (gsize) i * d, d, w, mean, sd);
      if (predictions)
        predictions[i] = p;
      if (!isfinite (p))
        continue;
      if (labels[i]) {
        res->n_synth++;
        res->synth_called_synth += p >= 0.5;
      } else {
        res->n_real++;
        res->real_called_real += p < 0.5;
      }
    }
  }
  res->cir = res->n_synth ? (double) res->synth_called_synth / res->n_synth : NAN;
  th_wilson_interval (res->synth_called_synth, res->n_synth, &res->cir_lo, &res->cir_hi);
  res->accuracy = res->n_synth + res->n_real
                  ? (double) (res->synth_called_synth + res->real_called_real)
                        / (res->n_synth + res->n_real)
                  : NAN;
}
