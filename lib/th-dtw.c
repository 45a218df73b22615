/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-dtw.c: banded DTW with step patterns. */
#include "th-dtw.h"

#include <math.h>

G_DEFINE_QUARK (th-dtw-error-quark, th_dtw_error)

#define MAX_CELLS (G_GUINT64_CONSTANT (1) << 28)

void
th_dtw_options_init (ThDtwOptions *o)
{
  g_return_if_fail (o != NULL);
  o->step = TH_DTW_STEP_SYMMETRIC;
  o->band = 0;
  o->band_min = 0;
  o->open_begin = FALSE;
  o->open_end = FALSE;
}

/* A step: from the cell (i - di, j - dj), through the listed cells (offsets from
 * (i, j), the last one (0, 0)), each adding weight * d. */
typedef struct {
  int di, dj;
  int n;
  struct { int di, dj; double w; } cell[3];
} Step;

static const Step steps_symmetric[] = {
  { 1, 1, 1, { { 0, 0, 2 } } },
  { 1, 0, 1, { { 0, 0, 1 } } },
  { 0, 1, 1, { { 0, 0, 1 } } },
};
static const Step steps_p1[] = {
  { 1, 1, 1, { { 0, 0, 2 } } },
  { 1, 2, 2, { { 0, 1, 2 }, { 0, 0, 1 } } },
  { 2, 1, 2, { { 1, 0, 2 }, { 0, 0, 1 } } },
};
static const Step steps_p05[] = {
  { 1, 1, 1, { { 0, 0, 2 } } },
  { 1, 2, 2, { { 0, 1, 2 }, { 0, 0, 1 } } },
  { 2, 1, 2, { { 1, 0, 2 }, { 0, 0, 1 } } },
  { 1, 3, 3, { { 0, 2, 2 }, { 0, 1, 1 }, { 0, 0, 1 } } },
  { 3, 1, 3, { { 2, 0, 2 }, { 1, 0, 1 }, { 0, 0, 1 } } },
};

typedef struct {
  guint n, m;
  guint *lo, *hi;     /* band columns of each row, inclusive */
  guint64 *offset;    /* first cell of each row */
  double *acc;        /* accumulated cost */
  float *local;       /* local distance */
  guint8 *step;       /* step taken into the cell, 255 = start */
  guint *start;       /* column the path into the cell started at */
  ThDtwDistance distance;
  gpointer data;
} Table;

static inline gboolean
in_band (const Table *t, gint64 i, gint64 j)
{
  return i >= 0 && i < t->n && j >= t->lo[i] && j <= t->hi[i];
}

static inline guint64
cell (const Table *t, guint i, guint j)
{
  return t->offset[i] + (j - t->lo[i]);
}

static inline double
local_at (const Table *t, guint i, guint j)
{
  if (in_band (t, i, j))
    return t->local[cell (t, i, j)];
  return t->distance (i, j, t->data);
}

void
th_dtw_path_free (ThDtwPath *p)
{
  if (p == NULL)
    return;
  g_free (p->i);
  g_free (p->j);
  g_free (p);
}

ThDtwPath *
th_dtw (const ThDtwOptions *opts, guint n, guint m, ThDtwDistance distance, gpointer user_data,
        GError **error)
{
  ThDtwOptions defaults;
  const ThDtwOptions *o = opts;
  const Step *steps;
  guint n_steps;
  Table t = { 0 };
  guint64 total = 0;
  double width;
  guint best_j = G_MAXUINT;
  double best = INFINITY;
  ThDtwPath *path = NULL;
  GArray *pi, *pj;

  g_return_val_if_fail (distance != NULL, NULL);
  if (o == NULL) {
    th_dtw_options_init (&defaults);
    o = &defaults;
  }
  if (n == 0 || m == 0) {
    g_set_error (error, TH_DTW_ERROR, TH_DTW_ERROR_EMPTY,
                 "cannot warp an empty sequence (%u and %u elements)", n, m);
    return NULL;
  }
  switch (o->step) {
  case TH_DTW_STEP_P1: steps = steps_p1; n_steps = G_N_ELEMENTS (steps_p1); break;
  case TH_DTW_STEP_P05: steps = steps_p05; n_steps = G_N_ELEMENTS (steps_p05); break;
  case TH_DTW_STEP_SYMMETRIC:
  default: steps = steps_symmetric; n_steps = G_N_ELEMENTS (steps_symmetric); break;
  }

  t.n = n;
  t.m = m;
  t.distance = distance;
  t.data = user_data;
  t.lo = g_new (guint, n);
  t.hi = g_new (guint, n);
  t.offset = g_new (guint64, n);
  width = o->band > 0 ? MAX ((double) o->band_min, ceil (o->band * MAX (n, m))) : INFINITY;
  for (guint i = 0; i < n; i++) {
    double c = n > 1 ? (double) i * (m - 1) / (n - 1) : 0;
    double lo = isfinite (width) ? floor (c - width) : 0;
    double hi = isfinite (width) ? ceil (c + width) : m - 1;
    if (n == 1) {
      lo = 0;
      hi = m - 1;
    }
    t.lo[i] = (guint) CLAMP (lo, 0, m - 1);
    t.hi[i] = (guint) CLAMP (hi, 0, m - 1);
    t.offset[i] = total;
    total += t.hi[i] - t.lo[i] + 1;
  }
  if (total > MAX_CELLS) {
    g_set_error (error, TH_DTW_ERROR, TH_DTW_ERROR_SIZE,
                 "%u x %u elements need %" G_GUINT64_FORMAT " cells: narrow the band",
                 n, m, total);
    goto out;
  }
  t.acc = g_new (double, total);
  t.local = g_new (float, total);
  t.step = g_new (guint8, total);
  t.start = g_new (guint, total);

  for (guint i = 0; i < n; i++) {
    for (guint j = t.lo[i]; j <= t.hi[i]; j++) {
      guint64 c = cell (&t, i, j);
      double d = distance (i, j, user_data);
      double acc = INFINITY;
      guint8 how = 254;
      guint start = 0;

      t.local[c] = (float) d;
      if (i == 0 && (j == 0 || o->open_begin)) {
        acc = 2.0 * d;
        how = 255;
        start = j;
      }
      for (guint s = 0; s < n_steps; s++) {
        const Step *st = &steps[s];
        gint64 oi = (gint64) i - st->di, oj = (gint64) j - st->dj;
        double v;
        if (!in_band (&t, oi, oj))
          continue;
        v = t.acc[cell (&t, oi, oj)];
        if (!isfinite (v))
          continue;
        for (int k = 0; k < st->n; k++)
          v += st->cell[k].w * (st->cell[k].di == 0 && st->cell[k].dj == 0
                                ? d : local_at (&t, i - st->cell[k].di, j - st->cell[k].dj));
        if (v < acc) {
          acc = v;
          how = (guint8) s;
          start = t.start[cell (&t, oi, oj)];
        }
      }
      t.acc[c] = acc;
      t.step[c] = how;
      t.start[c] = start;
    }
  }

  /* the end */
  for (guint j = t.lo[n - 1]; j <= t.hi[n - 1]; j++) {
    guint64 c = cell (&t, n - 1, j);
    double v;
    if (!o->open_end && j != m - 1)
      continue;
    v = t.acc[c] / (double) (n + (j - t.start[c] + 1));
    if (isfinite (v) && v < best) {
      best = v;
      best_j = j;
    }
  }
  if (best_j == G_MAXUINT) {
    g_set_error (error, TH_DTW_ERROR, TH_DTW_ERROR_NO_PATH,
                 "no warping path of %u onto %u elements within the slope and band "
                 "constraints", n, m);
    goto out;
  }

  pi = g_array_new (FALSE, FALSE, sizeof (guint));
  pj = g_array_new (FALSE, FALSE, sizeof (guint));
  {
    guint i = n - 1, j = best_j;
    path = g_new0 (ThDtwPath, 1);
    path->cost = t.acc[cell (&t, i, j)];
    path->normalized = best;
    for (;;) {
      guint8 how = t.step[cell (&t, i, j)];
      const Step *st;
      g_array_append_val (pi, i);
      g_array_append_val (pj, j);
      if (how == 255)
        break;
      g_assert (how < n_steps);
      st = &steps[how];
      /* the cells inside the step, from (i, j) backwards */
      for (int k = st->n - 2; k >= 0; k--) {
        guint ci = i - st->cell[k].di, cj = j - st->cell[k].dj;
        g_array_append_val (pi, ci);
        g_array_append_val (pj, cj);
      }
      i -= st->di;
      j -= st->dj;
    }
  }
  path->len = pi->len;
  path->i = g_new (guint, pi->len);
  path->j = g_new (guint, pi->len);
  for (guint k = 0; k < pi->len; k++) {
    path->i[k] = g_array_index (pi, guint, pi->len - 1 - k);
    path->j[k] = g_array_index (pj, guint, pi->len - 1 - k);
  }
  g_array_unref (pi);
  g_array_unref (pj);

out:
  g_free (t.lo);
  g_free (t.hi);
  g_free (t.offset);
  g_free (t.acc);
  g_free (t.local);
  g_free (t.step);
  g_free (t.start);
  return path;
}

typedef struct {
  const float *a, *b, *w;
  guint dim;
} Vectors;

static double
vector_distance (guint i, guint j, gpointer data)
{
  const Vectors *v = data;
  const float *x = v->a + (gsize) i * v->dim, *y = v->b + (gsize) j * v->dim;
  double s = 0;

  if (v->w)
    for (guint d = 0; d < v->dim; d++)
      s += v->w[d] * (double) (x[d] - y[d]) * (x[d] - y[d]);
  else
    for (guint d = 0; d < v->dim; d++)
      s += (double) (x[d] - y[d]) * (x[d] - y[d]);
  return sqrt (s);
}

ThDtwPath *
th_dtw_vectors (const ThDtwOptions *opts, const float *a, guint n, const float *b, guint m,
                guint dim, const float *weights, GError **error)
{
  Vectors v = { a, b, weights, dim };

  g_return_val_if_fail ((a != NULL || n == 0) && (b != NULL || m == 0) && dim > 0, NULL);
  return th_dtw (opts, n, m, vector_distance, &v, error);
}

void
th_dtw_path_ranges (const ThDtwPath *path, guint n, guint *first_j, guint *last_j)
{
  g_return_if_fail (path != NULL && first_j != NULL && last_j != NULL);

  for (guint i = 0; i < n; i++) {
    first_j[i] = G_MAXUINT;
    last_j[i] = 0;
  }
  for (guint k = 0; k < path->len; k++) {
    guint i = path->i[k];
    if (i >= n)
      continue;
    first_j[i] = MIN (first_j[i], path->j[k]);
    last_j[i] = MAX (last_j[i], path->j[k]);
  }
  /* rows the path skips (cannot happen with these patterns) take their neighbours' */
  for (guint i = 0; i < n; i++)
    if (first_j[i] == G_MAXUINT) {
      first_j[i] = i > 0 ? last_j[i - 1] : 0;
      last_j[i] = first_j[i];
    }
}
