/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-pareto.c: non-dominated sorting, hypervolume, and the optimizer of
 * th-pareto.h. */
#include "th-pareto.h"
#include "th-cost.h"

#include <glib/gstdio.h>
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

G_DEFINE_QUARK (th-pareto-error-quark, th_pareto_error)

#define STATE_FORMAT "th-train-state"
#define STATE_VERSION 2 /* 2: five weights (wtraj) */
#define MAX_HV_DIMS 8
#define CHILD_DISTANCE 0.01
#define GRID_KEY 1e-6
#define MAX_ATTEMPTS 50
#define SIGMA_DECAY 0.8
#define SIGMA_MIN 0.05

/* ---- generic ------------------------------------------------------------- */

gboolean
th_pareto_dominates (const double *a, const double *b, guint m)
{
  gboolean better = FALSE;
  for (guint k = 0; k < m; k++) {
    if (a[k] > b[k])
      return FALSE;
    if (a[k] < b[k])
      better = TRUE;
  }
  return better;
}

guint
th_pareto_rank (const double *points, guint n, guint m, guint *rank)
{
  g_autofree guint *count = g_new0 (guint, MAX (n, 1));
  g_autofree guint *current = g_new (guint, MAX (n, 1));
  g_autofree guint *next = g_new (guint, MAX (n, 1));
  guint n_cur = 0, fronts = 0;

  /* count[i]: how many points dominate i */
  for (guint i = 0; i < n; i++)
    for (guint j = 0; j < n; j++)
      if (j != i && th_pareto_dominates (points + (gsize) j * m, points + (gsize) i * m, m))
        count[i]++;
  for (guint i = 0; i < n; i++)
    if (count[i] == 0)
      current[n_cur++] = i;
  while (n_cur > 0) {
    guint n_next = 0;
    for (guint c = 0; c < n_cur; c++)
      rank[current[c]] = fronts;
    for (guint c = 0; c < n_cur; c++) {
      const double *p = points + (gsize) current[c] * m;
      for (guint q = 0; q < n; q++)
        if (count[q] > 0 && th_pareto_dominates (p, points + (gsize) q * m, m) && --count[q] == 0)
          next[n_next++] = q;
    }
    memcpy (current, next, n_next * sizeof (guint));
    n_cur = n_next;
    fronts++;
  }
  return fronts;
}

guint
th_pareto_nondominated (const double *points, guint n, guint m, guint *indices)
{
  guint out = 0;
  for (guint i = 0; i < n; i++) {
    gboolean dominated = FALSE;
    for (guint j = 0; j < n && !dominated; j++)
      dominated = j != i && th_pareto_dominates (points + (gsize) j * m, points + (gsize) i * m, m);
    if (!dominated)
      indices[out++] = i;
  }
  return out;
}

static int hv_sort_dim;

static int
compare_dim (const void *a, const void *b)
{
  const double x = ((const double *) a)[hv_sort_dim], y = ((const double *) b)[hv_sort_dim];
  return x < y ? -1 : x > y;
}

/* Sorts N points of M coordinates (row-major) by coordinate DIM; ties keep no
 * particular order, which the volume does not depend on. Not thread-safe through
 * hv_sort_dim: qsort_r is not portable, so a mutex guards it. */
static GMutex hv_lock;

static void
sort_by (double *pts, guint n, guint m, int dim)
{
  hv_sort_dim = dim;
  qsort (pts, n, m * sizeof (double), compare_dim);
}

/* 3-D: slices along z, the 2-D front of each slice kept as a staircase. PTS sorted
 * by z (coordinate 2), stride M. */
static double
hv3 (const double *pts, guint n, guint m, const double *ref)
{
  g_autofree double *stair = g_new (double, 2 * (gsize) MAX (n, 1));
  guint ns = 0;
  double volume = 0.0;

  for (guint i = 0; i < n; i++) {
    const double *p = pts + (gsize) i * m;
    double height = (i + 1 < n ? pts[(gsize) (i + 1) * m + 2] : ref[2]) - p[2];
    guint pos = 0, end;
    /* insert (x, y) into the staircase (x ascending, y strictly descending) */
    while (pos < ns && stair[2 * pos] <= p[0])
      pos++;
    if (!(pos > 0 && stair[2 * (pos - 1) + 1] <= p[1])) {
      end = pos;
      while (end < ns && stair[2 * end + 1] >= p[1])
        end++;
      /* drop pos .. end-1 (dominated by p), insert p at pos */
      memmove (stair + 2 * (pos + 1), stair + 2 * end, 2 * (ns - end) * sizeof (double));
      ns = ns - (end - pos) + 1;
      stair[2 * pos] = p[0];
      stair[2 * pos + 1] = p[1];
    }
    if (height > 0) {
      double area = 0.0, best_y = ref[1];
      for (guint s = 0; s < ns; s++) {
        area += (ref[0] - stair[2 * s]) * (best_y - stair[2 * s + 1]);
        best_y = stair[2 * s + 1];
      }
      volume += area * height;
    }
  }
  return volume;
}

/* PTS: N points, stride STRIDE, the first M coordinates used; all below REF. */
static double
hv_rec (const double *pts, guint n, guint stride, guint m, const double *ref)
{
  g_autofree double *copy = NULL;
  double volume = 0.0;

  if (n == 0)
    return 0.0;
  if (m == 1) {
    double lo = pts[0];
    for (guint i = 1; i < n; i++)
      lo = MIN (lo, pts[(gsize) i * stride]);
    return ref[0] - lo;
  }
  copy = g_new (double, (gsize) n * m);
  for (guint i = 0; i < n; i++)
    memcpy (copy + (gsize) i * m, pts + (gsize) i * stride, m * sizeof (double));
  if (m == 2) {
    double best_y = ref[1];
    sort_by (copy, n, m, 0);
    for (guint i = 0; i < n; i++) {
      double y = copy[(gsize) i * m + 1];
      if (y < best_y) {
        volume += (ref[0] - copy[(gsize) i * m]) * (best_y - y);
        best_y = y;
      }
    }
    return volume;
  }
  sort_by (copy, n, m, m - 1);
  if (m == 3)
    return hv3 (copy, n, m, ref);
  for (guint i = 0; i < n; i++) {
    double height = (i + 1 < n ? copy[(gsize) (i + 1) * m + m - 1] : ref[m - 1])
                    - copy[(gsize) i * m + m - 1];
    if (height > 0)
      volume += height * hv_rec (copy, i + 1, m, m - 1, ref);
  }
  return volume;
}

double
th_pareto_hypervolume (const double *points, guint n, guint m, const double *ref)
{
  g_autofree double *inside = NULL;
  g_autofree guint *front = NULL;
  g_autofree double *kept = NULL;
  guint n_in = 0, n_front;
  double volume;

  g_return_val_if_fail (m >= 1 && m <= MAX_HV_DIMS, 0.0);
  inside = g_new (double, (gsize) MAX (n, 1) * m);
  for (guint i = 0; i < n; i++) {
    gboolean below = TRUE;
    for (guint k = 0; k < m && below; k++)
      below = points[(gsize) i * m + k] < ref[k];
    if (below)
      memcpy (inside + (gsize) n_in++ * m, points + (gsize) i * m, m * sizeof (double));
  }
  /* the dominated points add nothing: drop them first */
  front = g_new (guint, MAX (n_in, 1));
  n_front = th_pareto_nondominated (inside, n_in, m, front);
  kept = g_new (double, (gsize) MAX (n_front, 1) * m);
  for (guint i = 0; i < n_front; i++)
    memcpy (kept + (gsize) i * m, inside + (gsize) front[i] * m, m * sizeof (double));
  g_mutex_lock (&hv_lock);
  volume = hv_rec (kept, n_front, m, m, ref);
  g_mutex_unlock (&hv_lock);
  return volume;
}

void
th_pareto_min_form (const double obj[TH_PARETO_N_OBJ], double out[TH_PARETO_N_OBJ])
{
  out[TH_PARETO_TC] = obj[TH_PARETO_TC];
  out[TH_PARETO_VC] = obj[TH_PARETO_VC];
  out[TH_PARETO_SL] = -obj[TH_PARETO_SL];
  out[TH_PARETO_SIM] = -obj[TH_PARETO_SIM];
}

/* ---- the optimizer ------------------------------------------------------- */

struct _ThPareto {
  ThParetoOptions options;
  GArray *points;      /* ThParetoPoint */
  GArray *hv;          /* double per completed generation */
  double lo[TH_PARETO_N_OBJ], hi[TH_PARETO_N_OBJ]; /* generation 0's range (min form) */
  guint generation;
};

void
th_pareto_options_init (ThParetoOptions *o)
{
  memset (o, 0, sizeof *o);
  o->seed = 1;
  o->grid_settings = 10;
  o->grid_span = 4.0;
  o->traj_settings = 2;
  o->children = 32;
  o->sigma = 0.5;
  o->crossover = 0.5;
  o->stable_generations = 3;
  o->tolerance = 0.002;
  o->max_generations = 25;
  o->choice_tolerance = 0.002;
}

static gboolean
options_valid (const ThParetoOptions *o, GError **error)
{
  const char *bad = NULL;
  if (o->grid_settings < 1 || o->grid_settings > 100)
    bad = "grid settings must lie in 1 .. 100";
  else if (!(o->grid_span >= 1.0 && o->grid_span <= 1e3))
    bad = "the grid span must lie in 1 .. 1000";
  else if (o->traj_settings < 1 || o->traj_settings > 100)
    bad = "trajectory weight settings must lie in 1 .. 100";
  else if (o->children < 1 || o->children > 10000)
    bad = "children per generation must lie in 1 .. 10000";
  else if (!(o->sigma >= 0.0 && o->sigma <= 10.0))
    bad = "sigma must lie in 0 .. 10";
  else if (!(o->crossover >= 0.0 && o->crossover <= 1.0))
    bad = "the crossover probability must lie in 0 .. 1";
  else if (o->stable_generations < 1)
    bad = "stable generations must be >= 1";
  else if (!(o->tolerance >= 0.0 && o->tolerance < 1.0))
    bad = "the tolerance must lie in 0 .. 1";
  else if (o->max_generations < 1)
    bad = "max generations must be >= 1";
  else if (!(o->choice_tolerance >= 0.0 && o->choice_tolerance < 1.0))
    bad = "the choice tolerance must lie in 0 .. 1";
  if (bad) {
    g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_INVALID, "Invalid training options: %s", bad);
    return FALSE;
  }
  return TRUE;
}

ThPareto *
th_pareto_new (const ThParetoOptions *options, GError **error)
{
  ThParetoOptions defaults;
  ThPareto *p;

  if (!options) {
    th_pareto_options_init (&defaults);
    options = &defaults;
  }
  if (!options_valid (options, error))
    return NULL;
  p = g_new0 (ThPareto, 1);
  p->options = *options;
  p->points = g_array_new (FALSE, FALSE, sizeof (ThParetoPoint));
  p->hv = g_array_new (FALSE, FALSE, sizeof (double));
  return p;
}

void
th_pareto_free (ThPareto *p)
{
  if (!p)
    return;
  g_array_unref (p->points);
  g_array_unref (p->hv);
  g_free (p);
}

const ThParetoOptions *
th_pareto_options (const ThPareto *p)
{
  return &p->options;
}

void
th_pareto_set_max_generations (ThPareto *p, guint max_generations)
{
  p->options.max_generations = MAX (max_generations, 1);
}

void
th_pareto_canonical (double w[TH_PARETO_N_WEIGHTS])
{
  double wtc = w[0], wcc = w[1];
  w[2] = TH_COST_DEFAULT_WTC * wcc * w[2] / wtc;
  w[3] = TH_COST_DEFAULT_WTC * wcc * w[3] / wtc;
  w[4] = TH_COST_DEFAULT_WTC * w[4] / wtc;
  w[0] = TH_COST_DEFAULT_WTC;
  w[1] = 1.0;
}

guint
th_pareto_generation (const ThPareto *p)
{
  return p->generation;
}

gboolean
th_pareto_stable (const ThPareto *p)
{
  guint g = p->generation, G = p->options.stable_generations;
  double now, before;
  if (g < G + 1) /* HV_g needs g + 1 completed generations: g = generation - 1 >= G */
    return FALSE;
  now = g_array_index (p->hv, double, g - 1);
  before = g_array_index (p->hv, double, g - 1 - G);
  return now <= before * (1.0 + p->options.tolerance);
}

gboolean
th_pareto_done (const ThPareto *p)
{
  return p->generation >= p->options.max_generations || th_pareto_stable (p);
}

double
th_pareto_hypervolume_at (const ThPareto *p, guint g)
{
  g_return_val_if_fail (g < p->hv->len, 0.0);
  return g_array_index (p->hv, double, g);
}

guint
th_pareto_n_points (const ThPareto *p)
{
  return p->points->len;
}

const ThParetoPoint *
th_pareto_point (const ThPareto *p, guint i)
{
  g_return_val_if_fail (i < p->points->len, NULL);
  return &g_array_index (p->points, ThParetoPoint, i);
}

static double *
min_form_all (const ThPareto *p)
{
  double *m = g_new (double, (gsize) MAX (p->points->len, 1) * TH_PARETO_N_OBJ);
  for (guint i = 0; i < p->points->len; i++)
    th_pareto_min_form (g_array_index (p->points, ThParetoPoint, i).obj, m + (gsize) i * TH_PARETO_N_OBJ);
  return m;
}

guint *
th_pareto_front (const ThPareto *p, guint *n)
{
  g_autofree double *m = min_form_all (p);
  guint *idx = g_new (guint, MAX (p->points->len, 1));
  *n = th_pareto_nondominated (m, p->points->len, TH_PARETO_N_OBJ, idx);
  return idx;
}

static double
front_hypervolume (const ThPareto *p)
{
  g_autofree double *m = min_form_all (p);
  const double ref[TH_PARETO_N_OBJ] = { 1.1, 1.1, 1.1, 1.1 };
  for (guint i = 0; i < p->points->len; i++)
    for (guint k = 0; k < TH_PARETO_N_OBJ; k++) {
      double range = p->hi[k] > p->lo[k] ? p->hi[k] - p->lo[k] : 1.0;
      m[(gsize) i * TH_PARETO_N_OBJ + k] = (m[(gsize) i * TH_PARETO_N_OBJ + k] - p->lo[k]) / range;
    }
  return th_pareto_hypervolume (m, p->points->len, TH_PARETO_N_OBJ, ref);
}

#define N_X 3 /* coordinates of the search space */

/* ln wccf', ln wccg', ln (1 + wtraj' / scale) of canonical weights */
static void
plane (const double *w, double x[N_X])
{
  x[0] = log (w[2]);
  x[1] = log (w[3]);
  x[2] = log1p (w[4] / TH_COST_TRAJECTORY_SCALE);
}

static double *
grid (const ThPareto *p, guint *n_out)
{
  const guint s = p->options.grid_settings;
  const double span = p->options.grid_span;
  g_autoptr (GHashTable) seen = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
  GArray *out = g_array_new (FALSE, FALSE, sizeof (double));
  const guint st = p->options.traj_settings;
  double mult[100], traj[100];
  double defaults[TH_PARETO_N_WEIGHTS] = { TH_COST_DEFAULT_WTC, TH_COST_DEFAULT_WEIGHT,
                                           TH_COST_DEFAULT_WEIGHT, TH_COST_DEFAULT_WEIGHT,
                                           TH_COST_DEFAULT_WTRAJ };

  for (guint k = 0; k < s; k++)
    mult[k] = s == 1 ? 1.0 : pow (span, -1.0 + 2.0 * k / (s - 1));
  /* canonical trajectory weights: 0, then the scale's multiples */
  traj[0] = 0.0;
  for (guint k = 1; k < st; k++)
    traj[k] = TH_COST_TRAJECTORY_SCALE * (st == 2 ? 1.0 : pow (span, -1.0 + 2.0 * (k - 1) / (st - 2)));
  /* the defaults first, then the grid in lexicographic order, each with every
   * trajectory weight (wtraj 0 first) */
  for (guint t = 0; t < st; t++) {
    for (gint64 c = -1; c < (gint64) s * s * s * s; c++) {
      double w[TH_PARETO_N_WEIGHTS];
      double x[N_X];
      char *key;
      if (c < 0) {
        memcpy (w, defaults, sizeof w);
      } else {
        w[0] = defaults[0] * mult[c / (s * s * s)];
        w[1] = defaults[1] * mult[c / (s * s) % s];
        w[2] = defaults[2] * mult[c / s % s];
        w[3] = defaults[3] * mult[c % s];
      }
      th_pareto_canonical (w);
      w[4] = traj[t]; /* canonical already */
      plane (w, x);
      key = g_strdup_printf ("%.0f,%.0f,%.0f", round (x[0] / GRID_KEY), round (x[1] / GRID_KEY),
                             round (x[2] / GRID_KEY));
      if (g_hash_table_contains (seen, key)) {
        g_free (key);
        continue;
      }
      g_hash_table_add (seen, key);
      g_array_append_vals (out, w, TH_PARETO_N_WEIGHTS);
    }
  }
  *n_out = out->len / TH_PARETO_N_WEIGHTS;
  return (double *) g_array_free (out, FALSE);
}

static double
gaussian (GRand *r)
{
  double u1 = 1.0 - g_rand_double (r), u2 = g_rand_double (r);
  return sqrt (-2.0 * log (u1)) * cos (2.0 * G_PI * u2);
}

static gboolean
too_close (const double *x, const double *others, guint n)
{
  for (guint i = 0; i < n; i++) {
    gboolean close = TRUE;
    for (guint d = 0; d < N_X && close; d++)
      close = fabs (x[d] - others[N_X * i + d]) < CHILD_DISTANCE;
    if (close)
      return TRUE;
  }
  return FALSE;
}

static double *
breed (const ThPareto *p, guint *n_out)
{
  const ThParetoOptions *o = &p->options;
  const guint g = p->generation;
  const guint32 seed[3] = { o->seed, g, 0x7e41a7u };
  GRand *rng = g_rand_new_with_seed_array (seed, 3);
  double sigma = MAX (o->sigma * pow (SIGMA_DECAY, g - 1.0), SIGMA_MIN);
  double limit = log (pow (o->grid_span, 3.0) * 4.0);
  guint n_front, n_known = p->points->len;
  g_autofree guint *front = th_pareto_front (p, &n_front);
  g_autofree double *known = g_new (double, N_X * ((gsize) n_known + o->children));
  GArray *out = g_array_new (FALSE, FALSE, sizeof (double));
  /* the trajectory coordinate only moves when the grid tried the term */
  const guint n_x = o->traj_settings > 1 ? N_X : 2;

  for (guint i = 0; i < n_known; i++)
    plane (g_array_index (p->points, ThParetoPoint, i).w, known + N_X * i);
  for (guint c = 0; c < o->children && n_front > 0; c++) {
    for (guint attempt = 0; attempt < MAX_ATTEMPTS; attempt++) {
      double x1[N_X], x2[N_X], x[N_X], w[TH_PARETO_N_WEIGHTS];
      guint a = g_rand_int_range (rng, 0, n_front);
      plane (th_pareto_point (p, front[a])->w, x1);
      if (n_front >= 2 && g_rand_double (rng) < o->crossover) {
        guint b = g_rand_int_range (rng, 0, n_front - 1);
        if (b >= a)
          b++;
        plane (th_pareto_point (p, front[b])->w, x2);
        for (guint d = 0; d < n_x; d++)
          x[d] = x1[d] + g_rand_double_range (rng, -0.25, 1.25) * (x2[d] - x1[d]);
      } else {
        memcpy (x, x1, sizeof x);
      }
      for (guint d = 0; d < n_x; d++) {
        /* one draw per coordinate (CLAMP evaluates its argument more than once) */
        double v = x[d] + sigma * gaussian (rng);
        x[d] = CLAMP (v, d == 2 ? 0.0 : -limit, limit);
      }
      if (n_x == 2)
        x[2] = 0.0;
      if (too_close (x, known, n_known))
        continue;
      memcpy (known + N_X * n_known, x, sizeof x);
      n_known++;
      w[0] = TH_COST_DEFAULT_WTC;
      w[1] = 1.0;
      w[2] = exp (x[0]);
      w[3] = exp (x[1]);
      w[4] = TH_COST_TRAJECTORY_SCALE * expm1 (x[2]);
      g_array_append_vals (out, w, TH_PARETO_N_WEIGHTS);
      break;
    }
  }
  g_rand_free (rng);
  *n_out = out->len / TH_PARETO_N_WEIGHTS;
  return (double *) g_array_free (out, FALSE);
}

double *
th_pareto_propose (ThPareto *p, guint *n)
{
  *n = 0;
  if (th_pareto_done (p))
    return NULL;
  return p->generation == 0 ? grid (p, n) : breed (p, n);
}

static void
finish_generation (ThPareto *p)
{
  double hv;
  if (p->generation == 0) {
    for (guint k = 0; k < TH_PARETO_N_OBJ; k++) {
      p->lo[k] = INFINITY;
      p->hi[k] = -INFINITY;
    }
    for (guint i = 0; i < p->points->len; i++) {
      double m[TH_PARETO_N_OBJ];
      th_pareto_min_form (g_array_index (p->points, ThParetoPoint, i).obj, m);
      for (guint k = 0; k < TH_PARETO_N_OBJ; k++) {
        p->lo[k] = MIN (p->lo[k], m[k]);
        p->hi[k] = MAX (p->hi[k], m[k]);
      }
    }
    if (p->points->len == 0)
      for (guint k = 0; k < TH_PARETO_N_OBJ; k++)
        p->lo[k] = p->hi[k] = 0.0;
  }
  hv = front_hypervolume (p);
  g_array_append_val (p->hv, hv);
  p->generation++;
}

gboolean
th_pareto_complete (ThPareto *p, const double *w, const double *obj, guint n, GError **error)
{
  const guint W = TH_PARETO_N_WEIGHTS;
  for (guint i = 0; i < n; i++)
    for (guint k = 0; k < W; k++)
      if ((k < 4 && !isfinite (obj[4 * i + k])) || !isfinite (w[W * i + k])
          || !(k == 4 ? w[W * i + k] >= 0 : w[W * i + k] > 0)) {
        g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_INVALID,
                     "Result %u of generation %u is not finite (weights or objectives)", i,
                     p->generation);
        return FALSE;
      }
  for (guint i = 0; i < n; i++) {
    ThParetoPoint pt;
    pt.motion[0] = pt.motion[1] = NAN;
    memcpy (pt.w, w + W * i, sizeof pt.w);
    memcpy (pt.obj, obj + 4 * i, sizeof pt.obj);
    pt.generation = p->generation;
    g_array_append_val (p->points, pt);
  }
  finish_generation (p);
  return TRUE;
}

void
th_pareto_set_motion (ThPareto *p, guint i, const double motion[2])
{
  g_return_if_fail (i < p->points->len);
  memcpy (g_array_index (p->points, ThParetoPoint, i).motion, motion, 2 * sizeof (double));
}

/* The motion guard: point I moves at least as much like the speaker as point 0. */
static gboolean
passes_guard (const ThPareto *p, guint i)
{
  const ThParetoPoint *d = th_pareto_point (p, 0), *pt = th_pareto_point (p, i);
  for (guint k = 0; k < 2; k++)
    if (!(pt->motion[k] <= d->motion[k] + 1e-12))
      return FALSE;
  return TRUE;
}

/* The choice rule over the points CAND[0 .. n), those failing the guard left out
 * when GUARD. */
static gint
choose_among (const ThPareto *p, const guint *cand, guint n, gboolean guard)
{
  double best_sim = -INFINITY;
  gint best = -1;

  for (guint i = 0; i < n; i++)
    if (!guard || passes_guard (p, cand[i]))
      best_sim = MAX (best_sim, th_pareto_point (p, cand[i])->obj[TH_PARETO_SIM]);
  for (guint i = 0; i < n; i++) {
    const ThParetoPoint *pt = th_pareto_point (p, cand[i]);
    if ((guard && !passes_guard (p, cand[i]))
        || pt->obj[TH_PARETO_SIM] < best_sim - p->options.choice_tolerance)
      continue;
    if (best < 0 || pt->obj[TH_PARETO_TC] < th_pareto_point (p, best)->obj[TH_PARETO_TC])
      best = cand[i];
  }
  return best;
}

gint
th_pareto_choose (const ThPareto *p)
{
  guint n;
  g_autofree guint *front = th_pareto_front (p, &n);
  gboolean guard = p->points->len > 0 && isfinite (th_pareto_point (p, 0)->motion[0])
                   && isfinite (th_pareto_point (p, 0)->motion[1]);
  gint best = choose_among (p, front, n, guard);

  if (best < 0 && guard) {
    /* no front member moves like the speaker: the best point that does */
    g_autofree guint *all = g_new (guint, p->points->len);
    for (guint i = 0; i < p->points->len; i++)
      all[i] = i;
    best = choose_among (p, all, p->points->len, TRUE);
  }
  return best;
}

/* ---- state ----------------------------------------------------------------- */

static void
add_double_array (JsonBuilder *b, const char *name, const double *v, guint n)
{
  json_builder_set_member_name (b, name);
  json_builder_begin_array (b);
  for (guint i = 0; i < n; i++)
    json_builder_add_double_value (b, v[i]);
  json_builder_end_array (b);
}

gboolean
th_pareto_save (const ThPareto *p, const char *context, const char *path, GError **error)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;
  g_autofree char *text = NULL;
  const ThParetoOptions *o = &p->options;

  json_builder_begin_object (b);
  json_builder_set_member_name (b, "format");
  json_builder_add_string_value (b, STATE_FORMAT);
  json_builder_set_member_name (b, "version");
  json_builder_add_int_value (b, STATE_VERSION);
  json_builder_set_member_name (b, "context");
  json_builder_add_string_value (b, context ? context : "");
  json_builder_set_member_name (b, "options");
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "seed");
  json_builder_add_int_value (b, o->seed);
  json_builder_set_member_name (b, "grid_settings");
  json_builder_add_int_value (b, o->grid_settings);
  json_builder_set_member_name (b, "grid_span");
  json_builder_add_double_value (b, o->grid_span);
  json_builder_set_member_name (b, "traj_settings");
  json_builder_add_int_value (b, o->traj_settings);
  json_builder_set_member_name (b, "children");
  json_builder_add_int_value (b, o->children);
  json_builder_set_member_name (b, "sigma");
  json_builder_add_double_value (b, o->sigma);
  json_builder_set_member_name (b, "crossover");
  json_builder_add_double_value (b, o->crossover);
  json_builder_set_member_name (b, "stable_generations");
  json_builder_add_int_value (b, o->stable_generations);
  json_builder_set_member_name (b, "tolerance");
  json_builder_add_double_value (b, o->tolerance);
  json_builder_set_member_name (b, "max_generations");
  json_builder_add_int_value (b, o->max_generations);
  json_builder_set_member_name (b, "choice_tolerance");
  json_builder_add_double_value (b, o->choice_tolerance);
  json_builder_end_object (b);
  json_builder_set_member_name (b, "generations");
  json_builder_add_int_value (b, p->generation);
  add_double_array (b, "hypervolume", (const double *) p->hv->data, p->hv->len);
  json_builder_set_member_name (b, "points");
  json_builder_begin_array (b);
  for (guint i = 0; i < p->points->len; i++) {
    const ThParetoPoint *pt = &g_array_index (p->points, ThParetoPoint, i);
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "generation");
    json_builder_add_int_value (b, pt->generation);
    add_double_array (b, "weights", pt->w, TH_PARETO_N_WEIGHTS);
    add_double_array (b, "objectives", pt->obj, 4);
    if (isfinite (pt->motion[0]) && isfinite (pt->motion[1]))
      add_double_array (b, "motion", pt->motion, 2);
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_end_object (b);

  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, FALSE);
  text = json_generator_to_data (gen, NULL);
  /* g_file_set_contents writes a temporary file and renames it over PATH */
  return g_file_set_contents (path, text, -1, error);
}

static gboolean
read_doubles (JsonObject *o, const char *name, double *out, guint n)
{
  JsonArray *a;
  if (!json_object_has_member (o, name) || !JSON_NODE_HOLDS_ARRAY (json_object_get_member (o, name)))
    return FALSE;
  a = json_object_get_array_member (o, name);
  if (json_array_get_length (a) != n)
    return FALSE;
  for (guint i = 0; i < n; i++) {
    JsonNode *node = json_array_get_element (a, i);
    if (!JSON_NODE_HOLDS_VALUE (node))
      return FALSE;
    out[i] = json_node_get_double (node);
  }
  return TRUE;
}

static gboolean
same (double a, double b)
{
  return a == b || fabs (a - b) <= 1e-12 * MAX (fabs (a), fabs (b));
}

ThPareto *
th_pareto_load (const char *path, const ThParetoOptions *options, const char *context,
                GError **error)
{
  g_autoptr (JsonParser) parser = json_parser_new ();
  g_autoptr (ThPareto) p = NULL;
  g_autoptr (GError) local = NULL;
  ThParetoOptions want, got;
  JsonObject *root, *o;
  JsonArray *points;
  guint generations;

  if (options)
    want = *options;
  else
    th_pareto_options_init (&want);
  if (!json_parser_load_from_file (parser, path, &local)) {
    g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_STATE, "Cannot read the state %s: %s",
                 path, local->message);
    return NULL;
  }
  if (!JSON_NODE_HOLDS_OBJECT (json_parser_get_root (parser))
      || !(root = json_node_get_object (json_parser_get_root (parser)))
      || g_strcmp0 (json_object_get_string_member_with_default (root, "format", ""), STATE_FORMAT) != 0
      || json_object_get_int_member_with_default (root, "version", 0) != STATE_VERSION
      || !json_object_has_member (root, "options")
      || !JSON_NODE_HOLDS_OBJECT (json_object_get_member (root, "options"))
      || !json_object_has_member (root, "points")
      || !JSON_NODE_HOLDS_ARRAY (json_object_get_member (root, "points"))) {
    g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_STATE,
                 "%s is not a th-train state (format %s version %d)", path, STATE_FORMAT, STATE_VERSION);
    return NULL;
  }
  if (g_strcmp0 (json_object_get_string_member_with_default (root, "context", ""),
                 context ? context : "") != 0) {
    g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_MISMATCH,
                 "The state %s was made on other data: it says \"%s\", this run is \"%s\"", path,
                 json_object_get_string_member_with_default (root, "context", ""),
                 context ? context : "");
    return NULL;
  }
  o = json_object_get_object_member (root, "options");
  got = want;
  got.seed = json_object_get_int_member_with_default (o, "seed", 0);
  got.grid_settings = json_object_get_int_member_with_default (o, "grid_settings", 0);
  got.grid_span = json_object_get_double_member_with_default (o, "grid_span", 0);
  got.traj_settings = json_object_get_int_member_with_default (o, "traj_settings", 0);
  got.children = json_object_get_int_member_with_default (o, "children", 0);
  got.sigma = json_object_get_double_member_with_default (o, "sigma", -1);
  got.crossover = json_object_get_double_member_with_default (o, "crossover", -1);
  got.stable_generations = json_object_get_int_member_with_default (o, "stable_generations", 0);
  got.tolerance = json_object_get_double_member_with_default (o, "tolerance", -1);
  got.choice_tolerance = json_object_get_double_member_with_default (o, "choice_tolerance", -1);
  if (got.seed != want.seed || got.grid_settings != want.grid_settings
      || !same (got.grid_span, want.grid_span) || got.traj_settings != want.traj_settings
      || got.children != want.children
      || !same (got.sigma, want.sigma) || !same (got.crossover, want.crossover)
      || got.stable_generations != want.stable_generations || !same (got.tolerance, want.tolerance)
      || !same (got.choice_tolerance, want.choice_tolerance)) {
    g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_MISMATCH,
                 "The state %s was made with other training options (seed %u, grid %u x span %g, "
                 "%u trajectory weights, %u children, sigma %g, crossover %g, G %u, tolerance %g) "
                 "than this run (seed %u, grid %u x span %g, %u trajectory weights, %u children, "
                 "sigma %g, crossover %g, G %u, tolerance %g)",
                 path, got.seed, got.grid_settings, got.grid_span, got.traj_settings, got.children,
                 got.sigma, got.crossover, got.stable_generations, got.tolerance, want.seed,
                 want.grid_settings, want.grid_span, want.traj_settings, want.children, want.sigma,
                 want.crossover, want.stable_generations, want.tolerance);
    return NULL;
  }
  p = th_pareto_new (&want, error);
  if (!p)
    return NULL;
  generations = json_object_get_int_member_with_default (root, "generations", 0);
  points = json_object_get_array_member (root, "points");
  /* replay generation by generation: the HV history is recomputed, not trusted */
  {
    guint n = json_array_get_length (points), i = 0;
    g_autofree double *w = g_new (double, TH_PARETO_N_WEIGHTS * (gsize) MAX (n, 1));
    g_autofree double *obj = g_new (double, 4 * (gsize) MAX (n, 1));
    for (guint g = 0; g < generations; g++) {
      guint start = i;
      for (; i < n; i++) {
        JsonNode *node = json_array_get_element (points, i);
        JsonObject *po;
        if (!JSON_NODE_HOLDS_OBJECT (node)) {
          g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_STATE, "%s: point %u is not an object", path, i);
          return NULL;
        }
        po = json_node_get_object (node);
        if ((guint) json_object_get_int_member_with_default (po, "generation", -1) != g)
          break;
        if (!read_doubles (po, "weights", w + TH_PARETO_N_WEIGHTS * (i - start), TH_PARETO_N_WEIGHTS)
            || !read_doubles (po, "objectives", obj + 4 * (i - start), 4)) {
          g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_STATE,
                       "%s: point %u lacks its %u weights or 4 objectives", path, i,
                       TH_PARETO_N_WEIGHTS);
          return NULL;
        }
      }
      if (!th_pareto_complete (p, w, obj, i - start, error))
        return NULL;
      for (guint j = start; j < i; j++) {
        double m[2];
        JsonObject *po = json_node_get_object (json_array_get_element (points, j));
        if (read_doubles (po, "motion", m, 2))
          th_pareto_set_motion (p, j, m);
      }
    }
    if (i != n) {
      g_set_error (error, TH_PARETO_ERROR, TH_PARETO_ERROR_STATE,
                   "%s: point %u belongs to no completed generation", path, i);
      return NULL;
    }
  }
  return g_steal_pointer (&p);
}
