/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-trajectory.c: the visual-parameter predictor of trajectory-guided selection. */
#include "th-trajectory.h"

#include <math.h>
#include <string.h>

#include "th-search-error.h"

#define N_CELLS 9   /* (s, e) in {0, 1, 2}^2 */
#define N_DIST 2    /* a neighbour 0 or 1 frames from the current frame's phoneme edge */
#define ROUNDS 3

struct _ThTrajectory {
  gint ref_count;
  guint n_params, n_units;
  float *units;                 /* [n_units * n_params] normalised */
  float mean[TH_TRAJECTORY_MAX_PARAMS], sd[TH_TRAJECTORY_MAX_PARAMS];
  /* the fitted terms, row-major with n_params innermost */
  float *base;                  /* [TH_N_PHONEMES][N_CELLS] */
  float *left, *right;          /* [TH_N_VISEMES][TH_N_VISEMES][N_DIST] */
  /* variance compensation: 1 / the spread of the fitted predictions over the units */
  float gv[TH_TRAJECTORY_MAX_PARAMS];
};

/* Where a frame lies in its phoneme, and its neighbours. */
typedef struct {
  guint8 phoneme, viseme, cell;
  gint8 left_vis, right_vis;    /* -1: no neighbour within reach */
  guint8 left_d, right_d;
} Position;

/* W points at the frame itself; W[-2] .. W[2] are read. */
static void
position_at (const guint8 *w, Position *p)
{
  guint8 ph = w[0];
  guint s = 0, e = 0;

  while (s < 2 && w[-(int) s - 1] == ph)
    s++;
  while (e < 2 && w[e + 1] == ph)
    e++;
  p->phoneme = ph;
  p->viseme = th_phoneme_viseme (ph);
  p->cell = s * 3 + e;
  p->left_vis = s < 2 ? (gint8) th_phoneme_viseme (w[-(int) s - 1]) : -1;
  p->right_vis = e < 2 ? (gint8) th_phoneme_viseme (w[e + 1]) : -1;
  p->left_d = s;
  p->right_d = e;
}

static inline gsize
base_index (guint ph, guint cell)
{
  return (gsize) ph * N_CELLS + cell;
}

static inline gsize
context_index (guint vis, guint other, guint d)
{
  return ((gsize) vis * TH_N_VISEMES + other) * N_DIST + d;
}

/* The prediction of position P into OUT. */
static void
predict_raw (const ThTrajectory *t, const Position *p, float *out)
{
  const guint P = t->n_params;
  const float *b = t->base + base_index (p->phoneme, p->cell) * P;

  for (guint k = 0; k < P; k++)
    out[k] = b[k];
  if (p->left_vis >= 0) {
    const float *l = t->left + context_index (p->viseme, p->left_vis, p->left_d) * P;
    for (guint k = 0; k < P; k++)
      out[k] += l[k];
  }
  if (p->right_vis >= 0) {
    const float *r = t->right + context_index (p->viseme, p->right_vis, p->right_d) * P;
    for (guint k = 0; k < P; k++)
      out[k] += r[k];
  }
}

/* Shrunk means of one term: SUM / N per key, towards PARENT with weight SHRINK. */
static void
shrink (const double *sum, const double *n, const float *parent, guint n_keys, guint P, float *out)
{
  for (guint i = 0; i < n_keys; i++)
    for (guint k = 0; k < P; k++)
      out[(gsize) i * P + k] = (float) ((sum[(gsize) i * P + k] + TH_TRAJECTORY_SHRINK
                                         * (parent ? parent[(gsize) i * P + k] : 0.0))
                                        / (n[i] + TH_TRAJECTORY_SHRINK));
}

/* Fits one context term (left or right) to the residual R of every unit. */
static void
fit_context (ThTrajectory *t, const Position *pos, const float *r, gboolean left, float *term)
{
  const guint P = t->n_params, N = t->n_units;
  const guint n_spec = TH_N_VISEMES * TH_N_VISEMES * N_DIST, n_gen = TH_N_VISEMES * N_DIST;
  g_autofree double *sum = g_new0 (double, (gsize) n_spec * P);
  g_autofree double *cnt = g_new0 (double, n_spec);
  g_autofree double *gsum = g_new0 (double, (gsize) n_gen * P);
  g_autofree double *gcnt = g_new0 (double, n_gen);
  g_autofree float *gen = g_new (float, (gsize) n_gen * P);
  g_autofree float *parent = g_new (float, (gsize) n_spec * P);

  for (guint u = 0; u < N; u++) {
    const Position *p = &pos[u];
    gint other = left ? p->left_vis : p->right_vis;
    guint d = left ? p->left_d : p->right_d;
    gsize si, gi;
    if (other < 0)
      continue;
    si = context_index (p->viseme, other, d);
    gi = (gsize) other * N_DIST + d;
    cnt[si]++;
    gcnt[gi]++;
    for (guint k = 0; k < P; k++) {
      sum[si * P + k] += r[(gsize) u * P + k];
      gsum[gi * P + k] += r[(gsize) u * P + k];
    }
  }
  shrink (gsum, gcnt, NULL, n_gen, P, gen);
  for (guint v = 0; v < TH_N_VISEMES; v++)
    memcpy (parent + context_index (v, 0, 0) * P, gen, (gsize) n_gen * P * sizeof (float));
  shrink (sum, cnt, parent, n_spec, P, term);
}

/* The base term: (phoneme, cell) -> phoneme -> viseme -> mean, fitted to R. */
static void
fit_base (ThTrajectory *t, const Position *pos, const float *r)
{
  const guint P = t->n_params, N = t->n_units;
  const guint n_cells = TH_N_PHONEMES * N_CELLS;
  g_autofree double *csum = g_new0 (double, (gsize) n_cells * P);
  g_autofree double *ccnt = g_new0 (double, n_cells);
  g_autofree double *psum = g_new0 (double, (gsize) TH_N_PHONEMES * P);
  g_autofree double *pcnt = g_new0 (double, TH_N_PHONEMES);
  g_autofree double *vsum = g_new0 (double, (gsize) TH_N_VISEMES * P);
  g_autofree double *vcnt = g_new0 (double, TH_N_VISEMES);
  g_autofree float *vis_parent = g_new (float, (gsize) TH_N_VISEMES * P);
  g_autofree float *vis_mean = g_new (float, (gsize) TH_N_VISEMES * P);
  g_autofree float *ph_parent = g_new (float, (gsize) TH_N_PHONEMES * P);
  g_autofree float *ph_mean = g_new (float, (gsize) TH_N_PHONEMES * P);
  g_autofree float *cell_parent = g_new (float, (gsize) n_cells * P);
  double mean[TH_TRAJECTORY_MAX_PARAMS] = { 0 };

  for (guint u = 0; u < N; u++) {
    const Position *p = &pos[u];
    gsize ci = base_index (p->phoneme, p->cell);
    ccnt[ci]++;
    pcnt[p->phoneme]++;
    vcnt[p->viseme]++;
    for (guint k = 0; k < P; k++) {
      double x = r[(gsize) u * P + k];
      csum[ci * P + k] += x;
      psum[(gsize) p->phoneme * P + k] += x;
      vsum[(gsize) p->viseme * P + k] += x;
      mean[k] += x;
    }
  }
  for (guint v = 0; v < TH_N_VISEMES; v++)
    for (guint k = 0; k < P; k++)
      vis_parent[(gsize) v * P + k] = (float) (mean[k] / MAX (N, 1));
  shrink (vsum, vcnt, vis_parent, TH_N_VISEMES, P, vis_mean);
  for (guint ph = 0; ph < TH_N_PHONEMES; ph++)
    memcpy (ph_parent + (gsize) ph * P, vis_mean + (gsize) th_phoneme_viseme (ph) * P,
            P * sizeof (float));
  shrink (psum, pcnt, ph_parent, TH_N_PHONEMES, P, ph_mean);
  for (guint ph = 0; ph < TH_N_PHONEMES; ph++)
    for (guint c = 0; c < N_CELLS; c++)
      memcpy (cell_parent + base_index (ph, c) * P, ph_mean + (gsize) ph * P, P * sizeof (float));
  shrink (csum, ccnt, cell_parent, n_cells, P, t->base);
}

/* R = the normalised parameters minus the terms given (NULL: left out). */
static void
residual (const ThTrajectory *t, const Position *pos, gboolean with_base, gboolean with_left,
          gboolean with_right, float *r)
{
  const guint P = t->n_params;
  for (guint u = 0; u < t->n_units; u++) {
    const Position *p = &pos[u];
    float *ru = r + (gsize) u * P;
    memcpy (ru, t->units + (gsize) u * P, P * sizeof (float));
    for (guint k = 0; k < P; k++) {
      if (with_base)
        ru[k] -= t->base[base_index (p->phoneme, p->cell) * P + k];
      if (with_left && p->left_vis >= 0)
        ru[k] -= t->left[context_index (p->viseme, p->left_vis, p->left_d) * P + k];
      if (with_right && p->right_vis >= 0)
        ru[k] -= t->right[context_index (p->viseme, p->right_vis, p->right_d) * P + k];
    }
  }
}

ThTrajectory *
th_trajectory_new (const ThUnitTable *table, guint n_params, const float *params, GError **error)
{
  ThTrajectory *t;
  const guint N = th_unit_table_size (table);
  g_autofree Position *pos = NULL;
  g_autofree float *r = NULL;

  g_return_val_if_fail (table != NULL && (params != NULL || N == 0), NULL);
  if (n_params == 0 || n_params > TH_TRAJECTORY_MAX_PARAMS || N == 0) {
    g_set_error (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS,
                 "A trajectory model needs 1 .. %u visual parameters of at least one unit (got %u "
                 "parameters of %u units)", TH_TRAJECTORY_MAX_PARAMS, n_params, N);
    return NULL;
  }
  for (gsize i = 0; i < (gsize) N * n_params; i++) {
    if (!isfinite (params[i])) {
      g_set_error (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS,
                   "Visual parameter %u of unit %u is not finite", (guint) (i % n_params),
                   (guint) (i / n_params));
      return NULL;
    }
  }

  t = g_new0 (ThTrajectory, 1);
  t->ref_count = 1;
  t->n_params = n_params;
  t->n_units = N;
  t->units = g_new (float, (gsize) N * n_params);
  t->base = g_new0 (float, (gsize) TH_N_PHONEMES * N_CELLS * n_params);
  t->left = g_new0 (float, (gsize) TH_N_VISEMES * TH_N_VISEMES * N_DIST * n_params);
  t->right = g_new0 (float, (gsize) TH_N_VISEMES * TH_N_VISEMES * N_DIST * n_params);

  /* normalise: zero mean, unit variance (a constant parameter stays 0) */
  for (guint k = 0; k < n_params; k++) {
    double s = 0.0, s2 = 0.0, m, var;
    for (guint u = 0; u < N; u++)
      s += params[(gsize) u * n_params + k];
    m = s / N;
    for (guint u = 0; u < N; u++) {
      double e = params[(gsize) u * n_params + k] - m;
      s2 += e * e;
    }
    var = s2 / N;
    t->mean[k] = (float) m;
    t->sd[k] = var > 1e-12 ? (float) sqrt (var) : 1.f;
    for (guint u = 0; u < N; u++)
      t->units[(gsize) u * n_params + k] =
          (float) ((params[(gsize) u * n_params + k] - m) / t->sd[k]);
  }

  pos = g_new (Position, N);
  for (guint u = 0; u < N; u++)
    position_at (th_unit_table_unit (table, u)->context + TH_MAX_CONTEXT, &pos[u]);

  /* backfitting: each term fitted to what the others leave */
  r = g_new (float, (gsize) N * n_params);
  for (guint round = 0; round < ROUNDS; round++) {
    residual (t, pos, FALSE, TRUE, TRUE, r);
    fit_base (t, pos, r);
    residual (t, pos, TRUE, FALSE, TRUE, r);
    fit_context (t, pos, r, TRUE, t->left);
    residual (t, pos, TRUE, TRUE, FALSE, r);
    fit_context (t, pos, r, FALSE, t->right);
  }
  /* Means regress towards the mean: their spread over the units is below the
   * parameters' (1). Scaled back up, the prediction moves as far as the speaker does
   * (the "global variance" of HMM synthesis); unscaled it guided the search to motion
   * a quarter smoother than the recordings' (docs/unit-selection.md). The fitted
   * terms have zero mean over the units, so the scaling is about 0. */
  {
    double s2[TH_TRAJECTORY_MAX_PARAMS] = { 0 };
    float y[TH_TRAJECTORY_MAX_PARAMS];
    for (guint u = 0; u < N; u++) {
      predict_raw (t, &pos[u], y);
      for (guint k = 0; k < n_params; k++)
        s2[k] += (double) y[k] * y[k];
    }
    for (guint k = 0; k < n_params; k++) {
      double sd = sqrt (s2[k] / N);
      t->gv[k] = sd > 1e-6 ? (float) (1.0 / sd) : 1.f;
    }
  }
  return t;
}

ThTrajectory *
th_trajectory_ref (ThTrajectory *t)
{
  g_return_val_if_fail (t != NULL, NULL);
  g_atomic_int_inc (&t->ref_count);
  return t;
}

void
th_trajectory_unref (ThTrajectory *t)
{
  if (t == NULL || !g_atomic_int_dec_and_test (&t->ref_count))
    return;
  g_free (t->units);
  g_free (t->base);
  g_free (t->left);
  g_free (t->right);
  g_free (t);
}

guint
th_trajectory_n_params (const ThTrajectory *t)
{
  return t->n_params;
}

guint
th_trajectory_n_units (const ThTrajectory *t)
{
  return t->n_units;
}

const float *
th_trajectory_unit (const ThTrajectory *t, guint u)
{
  g_return_val_if_fail (u < t->n_units, NULL);
  return t->units + (gsize) u * t->n_params;
}

void
th_trajectory_predict_window (const ThTrajectory *t, const guint8 *window, float *out)
{
  Position p;

  position_at (window + TH_TRAJECTORY_REACH, &p);
  predict_raw (t, &p, out);
  for (guint k = 0; k < t->n_params; k++)
    out[k] *= t->gv[k];
}

float
th_trajectory_variance_gain (const ThTrajectory *t, guint k)
{
  g_return_val_if_fail (k < t->n_params, 1.f);
  return t->gv[k];
}

void
th_trajectory_predict (const ThTrajectory *t, const guint8 *targets, guint n_frames, float *out)
{
  guint8 window[TH_TRAJECTORY_WINDOW];

  for (guint i = 0; i < n_frames; i++) {
    for (int o = -TH_TRAJECTORY_REACH; o <= TH_TRAJECTORY_REACH; o++) {
      gint64 f = (gint64) i + o;
      window[o + TH_TRAJECTORY_REACH] = f >= 0 && f < n_frames ? targets[f] : TH_PH_SIL;
    }
    th_trajectory_predict_window (t, window, out + (gsize) i * t->n_params);
  }
}

void
th_trajectory_denormalize (const ThTrajectory *t, float *values, guint n)
{
  for (guint i = 0; i < n; i++)
    for (guint k = 0; k < t->n_params; k++)
      values[(gsize) i * t->n_params + k] = values[(gsize) i * t->n_params + k] * t->sd[k] + t->mean[k];
}

float
th_trajectory_distance (const ThTrajectory *t, const float *predicted, guint u)
{
  g_return_val_if_fail (u < t->n_units, 0.f);
  return th_trajectory_distance_to (t->units + (gsize) u * t->n_params, predicted, t->n_params);
}
