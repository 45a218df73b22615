/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-pareto: non-dominated sorting against brute force, the hypervolume
 * against inclusion-exclusion, the stability criterion, determinism, resuming. */
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-cost.h"
#include "th-pareto.h"

/* Random points with small integer coordinates (many ties and duplicates). */
static double *
random_points (GRand *r, guint n, guint m, int range)
{
  double *p = g_new (double, (gsize) n * m);
  for (guint i = 0; i < n * m; i++)
    p[i] = g_rand_int_range (r, 0, range);
  return p;
}

/* Brute force: peel off the points no remaining point dominates. */
static void
brute_rank (const double *p, guint n, guint m, guint *rank)
{
  g_autofree gboolean *left = g_new (gboolean, n);
  guint remaining = n, front = 0;
  for (guint i = 0; i < n; i++)
    left[i] = TRUE;
  while (remaining > 0) {
    g_autofree gboolean *take = g_new0 (gboolean, n);
    for (guint i = 0; i < n; i++) {
      gboolean dominated = FALSE;
      if (!left[i])
        continue;
      for (guint j = 0; j < n && !dominated; j++) {
        gboolean le = TRUE, lt = FALSE;
        if (!left[j] || j == i)
          continue;
        for (guint k = 0; k < m; k++) {
          le = le && p[j * m + k] <= p[i * m + k];
          lt = lt || p[j * m + k] < p[i * m + k];
        }
        dominated = le && lt;
      }
      take[i] = !dominated;
    }
    for (guint i = 0; i < n; i++)
      if (take[i]) {
        rank[i] = front;
        left[i] = FALSE;
        remaining--;
      }
    front++;
  }
}

START_TEST (test_sort_brute_force)
{
  GRand *r = g_rand_new_with_seed (7);
  for (guint trial = 0; trial < 200; trial++) {
    guint m = 2 + trial % 3, n = 1 + g_rand_int_range (r, 0, 60);
    g_autofree double *p = random_points (r, n, m, trial % 2 ? 5 : 100);
    g_autofree guint *rank = g_new (guint, n);
    g_autofree guint *brute = g_new (guint, n);
    g_autofree guint *nd = g_new (guint, n);
    guint n_nd, n0 = 0;
    th_pareto_rank (p, n, m, rank);
    brute_rank (p, n, m, brute);
    for (guint i = 0; i < n; i++)
      ck_assert_uint_eq (rank[i], brute[i]);
    n_nd = th_pareto_nondominated (p, n, m, nd);
    for (guint i = 0; i < n; i++)
      if (brute[i] == 0) {
        ck_assert_uint_lt (n0, n_nd);
        ck_assert_uint_eq (nd[n0], i);
        n0++;
      }
    ck_assert_uint_eq (n0, n_nd);
  }
  g_rand_free (r);
}
END_TEST

/* The union of the boxes [p, ref] by inclusion-exclusion over all subsets. */
static double
brute_hv (const double *p, guint n, guint m, const double *ref)
{
  double total = 0;
  for (guint mask = 1; mask < (1u << n); mask++) {
    double vol = 1, lo[8];
    int bits = 0;
    for (guint k = 0; k < m; k++)
      lo[k] = -INFINITY;
    for (guint i = 0; i < n; i++)
      if (mask & (1u << i)) {
        bits++;
        for (guint k = 0; k < m; k++)
          lo[k] = MAX (lo[k], p[i * m + k]);
      }
    for (guint k = 0; k < m; k++)
      vol *= MAX (ref[k] - lo[k], 0.0);
    total += bits % 2 ? vol : -vol;
  }
  return total;
}

START_TEST (test_hypervolume_known)
{
  const double ref[4] = { 1, 1, 1, 1 };
  /* one point: a box */
  const double one[4] = { 0.5, 0.25, 0, 0.5 };
  /* 2-D staircase (0,.5) (.5,0) and a dominated (.6,.6): 1 - .25 = .75 */
  const double stair[6] = { 0, 0.5, 0.5, 0, 0.6, 0.6 };
  /* beyond the reference: nothing */
  const double out[2] = { 1.5, 0 };
  ck_assert_double_eq_tol (th_pareto_hypervolume (one, 1, 4, ref), 0.5 * 0.75 * 1 * 0.5, 1e-12);
  ck_assert_double_eq_tol (th_pareto_hypervolume (stair, 3, 2, ref), 0.75, 1e-12);
  ck_assert_double_eq_tol (th_pareto_hypervolume (out, 1, 2, ref), 0.0, 1e-12);
  ck_assert_double_eq_tol (th_pareto_hypervolume (one, 0, 4, ref), 0.0, 1e-12);
}
END_TEST

START_TEST (test_hypervolume_brute_force)
{
  GRand *r = g_rand_new_with_seed (11);
  const double ref[4] = { 1.1, 1.1, 1.1, 1.1 };
  for (guint trial = 0; trial < 300; trial++) {
    guint m = 1 + trial % 4, n = 1 + g_rand_int_range (r, 0, 9);
    g_autofree double *p = g_new (double, n * m);
    double hv, want;
    for (guint i = 0; i < n * m; i++)
      p[i] = trial % 3 ? g_rand_double_range (r, 0, 1.2) : g_rand_int_range (r, 0, 4) / 4.0;
    hv = th_pareto_hypervolume (p, n, m, ref);
    want = brute_hv (p, n, m, ref);
    ck_assert_msg (fabs (hv - want) <= 1e-9, "trial %u (n %u m %u): %g, brute force %g", trial, n,
                   m, hv, want);
  }
  g_rand_free (r);
}
END_TEST

/* A stand-in for unit selection: smooth conflicting objectives of the canonical
 * weights (x = ln wccf', y = ln wccg'; the trajectory weight adds similarity up to
 * wtraj' = 10 and costs TC). */
static void
objectives (const double *w, double *obj)
{
  double x = log (w[2]), y = log (w[3]), z = log1p (w[4] / 10.0);
  obj[0] = 0.01 * exp (0.3 * x + 0.2 * y);           /* TC grows with smoothness */
  obj[1] = 0.2 * exp (-0.4 * x) + 0.01 * y * y;      /* VC falls with wccf */
  obj[2] = 5 + 2 * tanh (0.5 * y);                   /* SL grows with wccg */
  obj[3] = 0.5 - 0.02 * (x - 1) * (x - 1) - 0.03 * (y - 0.5) * (y - 0.5)
           - 0.05 * (z - 0.7) * (z - 0.7);
  obj[0] += 0.002 * z;
}

static void
run_generations (ThPareto *p)
{
  while (!th_pareto_done (p)) {
    guint n;
    g_autofree double *w = th_pareto_propose (p, &n);
    g_autofree double *obj = g_new (double, 4 * (gsize) MAX (n, 1));
    if (n == 0)
      break;
    for (guint i = 0; i < n; i++)
      objectives (w + TH_PARETO_N_WEIGHTS * i, obj + 4 * i);
    ck_assert (th_pareto_complete (p, w, obj, n, NULL));
  }
}

static void
small_options (ThParetoOptions *o, guint32 seed)
{
  th_pareto_options_init (o);
  o->seed = seed;
  o->grid_settings = 4;
  o->children = 8;
  o->max_generations = 8;
  o->tolerance = 0.0; /* run to max_generations unless HV stays exactly the same */
}

static void
assert_same_points (const ThPareto *a, const ThPareto *b)
{
  ck_assert_uint_eq (th_pareto_n_points (a), th_pareto_n_points (b));
  ck_assert_uint_eq (th_pareto_generation (a), th_pareto_generation (b));
  for (guint i = 0; i < th_pareto_n_points (a); i++) {
    const ThParetoPoint *x = th_pareto_point (a, i), *y = th_pareto_point (b, i);
    ck_assert_uint_eq (x->generation, y->generation);
    ck_assert_mem_eq (x->w, y->w, sizeof x->w);
    ck_assert_mem_eq (x->obj, y->obj, sizeof x->obj);
  }
  for (guint g = 0; g < th_pareto_generation (a); g++)
    ck_assert (th_pareto_hypervolume_at (a, g) == th_pareto_hypervolume_at (b, g));
  ck_assert_int_eq (th_pareto_choose (a), th_pareto_choose (b));
}

START_TEST (test_grid)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) p = NULL;
  g_autofree double *w = NULL;
  guint n;

  th_pareto_options_init (&o);
  p = th_pareto_new (&o, NULL);
  w = th_pareto_propose (p, &n);
  /* 10^4 combinations, two degrees of freedom: 442 distinct + the defaults, each
   * with the trajectory weight 0 and then 10 */
  ck_assert_uint_eq (n, 2 * 443);
  ck_assert_double_eq (w[0], 10);
  ck_assert_double_eq (w[1], 1);
  ck_assert_double_eq (w[2], 1);
  ck_assert_double_eq (w[3], 1);
  ck_assert_double_eq (w[4], 0);
  for (guint i = 0; i < n; i++) {
    const double *wi = w + TH_PARETO_N_WEIGHTS * i;
    ck_assert_double_eq (wi[0], 10);
    ck_assert_double_eq (wi[1], 1);
    ck_assert_double_eq (wi[4], i < 443 ? 0.0 : TH_COST_TRAJECTORY_SCALE);
    if (i >= 443) /* the same 443 again */
      ck_assert_mem_eq (wi, w + TH_PARETO_N_WEIGHTS * (i - 443), 4 * sizeof (double));
  }
  {
    double c[5] = { 20, 3, 2, 5, 4 }; /* wcc wccf / wtc = 0.3 -> wccf' = 3 */
    th_pareto_canonical (c);
    ck_assert_double_eq_tol (c[2], 3.0, 1e-12);
    ck_assert_double_eq_tol (c[3], 7.5, 1e-12);
    ck_assert_double_eq_tol (c[4], 2.0, 1e-12);
  }
  /* one trajectory setting: the paper's grid, the term off */
  {
    g_autoptr (ThPareto) q = NULL;
    g_autofree double *v = NULL;
    o.traj_settings = 1;
    q = th_pareto_new (&o, NULL);
    v = th_pareto_propose (q, &n);
    ck_assert_uint_eq (n, 443);
    for (guint i = 0; i < n; i++)
      ck_assert_double_eq (v[TH_PARETO_N_WEIGHTS * i + 4], 0);
  }
}
END_TEST

START_TEST (test_same_seed_same_front)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) a = NULL;
  g_autoptr (ThPareto) b = NULL;
  g_autoptr (ThPareto) c = NULL;
  gboolean differs = FALSE;

  small_options (&o, 5);
  a = th_pareto_new (&o, NULL);
  b = th_pareto_new (&o, NULL);
  run_generations (a);
  run_generations (b);
  assert_same_points (a, b);
  ck_assert_uint_gt (th_pareto_generation (a), 1);
  ck_assert_int_ge (th_pareto_choose (a), 0);

  o.seed = 6;
  c = th_pareto_new (&o, NULL);
  run_generations (c);
  for (guint i = 0; i < MIN (th_pareto_n_points (a), th_pareto_n_points (c)); i++)
    differs = differs || memcmp (th_pareto_point (a, i)->w, th_pareto_point (c, i)->w,
                                 sizeof (double[TH_PARETO_N_WEIGHTS]));
  ck_assert_msg (differs, "another seed breeds other combinations");
}
END_TEST

START_TEST (test_stability)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) p = NULL;
  const double w[TH_PARETO_N_WEIGHTS] = { 10, 1, 1, 1, 0 };
  const double good[4] = { 0.0, 0.0, 10.0, 1.0 }, bad[4] = { 1.0, 1.0, 0.0, 0.0 };
  const double worse[4] = { 2.0, 2.0, -1.0, -1.0 };
  double ws[2 * TH_PARETO_N_WEIGHTS], objs[8];

  th_pareto_options_init (&o);
  o.stable_generations = 2;
  o.tolerance = 0.001;
  o.max_generations = 100;
  p = th_pareto_new (&o, NULL);
  /* generation 0: two points spanning the normalisation; the good one maps to the
   * origin and dominates everything: HV = 1.1^4 */
  memcpy (ws, w, sizeof w);
  memcpy (ws + TH_PARETO_N_WEIGHTS, w, sizeof w);
  memcpy (objs, good, sizeof good);
  memcpy (objs + 4, bad, sizeof bad);
  ck_assert (th_pareto_complete (p, ws, objs, 2, NULL));
  ck_assert_double_eq_tol (th_pareto_hypervolume_at (p, 0), pow (1.1, 4), 1e-12);
  ck_assert (!th_pareto_stable (p));
  /* generations that add only dominated points: HV unchanged */
  memcpy (objs, worse, sizeof worse);
  ck_assert (th_pareto_complete (p, ws, objs, 1, NULL));
  ck_assert (!th_pareto_stable (p)); /* only one generation after 0 */
  ck_assert (th_pareto_complete (p, ws, objs, 1, NULL));
  ck_assert_double_eq (th_pareto_hypervolume_at (p, 2), th_pareto_hypervolume_at (p, 0));
  ck_assert (th_pareto_stable (p));
  ck_assert (th_pareto_done (p));
  {
    guint n;
    g_autofree double *none = th_pareto_propose (p, &n);
    ck_assert_uint_eq (n, 0);
  }
}
END_TEST

START_TEST (test_not_stable_while_improving)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) p = NULL;
  const double w[TH_PARETO_N_WEIGHTS] = { 10, 1, 1, 1, 0 };
  /* minimisation form (1, 0, .5, .5) and (0, 1, .5, .5) */
  const double a[4] = { 1, 0, -0.5, -0.5 }, b[4] = { 0, 1, -0.5, -0.5 };

  th_pareto_options_init (&o);
  o.stable_generations = 2;
  o.max_generations = 100;
  p = th_pareto_new (&o, NULL);
  {
    double ws[2 * TH_PARETO_N_WEIGHTS], objs[8];
    memcpy (ws, w, sizeof w);
    memcpy (ws + TH_PARETO_N_WEIGHTS, w, sizeof w);
    memcpy (objs, a, sizeof a);
    memcpy (objs + 4, b, sizeof b);
    ck_assert (th_pareto_complete (p, ws, objs, 2, NULL));
  }
  for (guint g = 1; g < 6; g++) {
    /* each generation a new point that improves the front by more than 0.1 % */
    double obj[4] = { 0.5 - 0.05 * g, 0.5 - 0.05 * g, -0.5, -0.5 };
    double prev = th_pareto_hypervolume_at (p, g - 1);
    ck_assert (th_pareto_complete (p, w, obj, 1, NULL));
    ck_assert (th_pareto_hypervolume_at (p, g) > prev * 1.001);
    ck_assert (!th_pareto_stable (p));
  }
  /* NaN objectives are refused */
  {
    double obj[4] = { NAN, 0, 0, 0 };
    g_autoptr (GError) e = NULL;
    ck_assert (!th_pareto_complete (p, w, obj, 1, &e));
    ck_assert_error_matches (e, TH_PARETO_ERROR, TH_PARETO_ERROR_INVALID);
  }
}
END_TEST

START_TEST (test_resume)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) whole = NULL;
  g_autoptr (ThPareto) part = NULL;
  g_autoptr (ThPareto) resumed = NULL;
  g_autoptr (GError) e = NULL;
  g_autofree char *dir = g_dir_make_tmp ("test-pareto-XXXXXX", NULL);
  g_autofree char *state = g_build_filename (dir, "state.json", NULL);

  small_options (&o, 3);
  whole = th_pareto_new (&o, NULL);
  run_generations (whole);

  /* interrupted after generation 1 (of 0, 1, ...) */
  o.max_generations = 2;
  part = th_pareto_new (&o, NULL);
  run_generations (part);
  ck_assert_uint_eq (th_pareto_generation (part), 2);
  ck_assert (th_pareto_save (part, "ctx", state, NULL));

  o.max_generations = 8;
  resumed = th_pareto_load (state, &o, "ctx", &e);
  ck_assert_msg (resumed != NULL, "%s", e ? e->message : "");
  ck_assert_uint_eq (th_pareto_generation (resumed), 2);
  run_generations (resumed);
  assert_same_points (whole, resumed);

  /* another context or other options are refused */
  {
    g_autoptr (ThPareto) x = th_pareto_load (state, &o, "other", &e);
    ck_assert (x == NULL);
    ck_assert_error_matches (e, TH_PARETO_ERROR, TH_PARETO_ERROR_MISMATCH);
    g_clear_error (&e);
  }
  {
    ThParetoOptions o2 = o;
    g_autoptr (ThPareto) x = NULL;
    o2.seed = 4;
    x = th_pareto_load (state, &o2, "ctx", &e);
    ck_assert (x == NULL);
    ck_assert_error_matches (e, TH_PARETO_ERROR, TH_PARETO_ERROR_MISMATCH);
    g_clear_error (&e);
  }
  /* a file that is not a state */
  ck_assert (g_file_set_contents (state, "{\"format\": 1}", -1, NULL));
  {
    g_autoptr (ThPareto) x = th_pareto_load (state, &o, "ctx", &e);
    ck_assert (x == NULL);
    ck_assert_error_matches (e, TH_PARETO_ERROR, TH_PARETO_ERROR_STATE);
    g_clear_error (&e);
  }
  g_unlink (state);
  g_rmdir (dir);
}
END_TEST

START_TEST (test_choose)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) p = NULL;
  const double w[15] = { 10, 1, 1, 1, 0, 10, 1, 2, 1, 0, 10, 1, 3, 1, 5 };
  /* point 1 and 2 tie on similarity (within 0.002); 2 has the lower TC */
  const double obj[12] = { 0.01, 0.1, 5, 0.3, 0.03, 0.2, 6, 0.5, 0.02, 0.3, 4, 0.499 };

  th_pareto_options_init (&o);
  p = th_pareto_new (&o, NULL);
  ck_assert_int_eq (th_pareto_choose (p), -1);
  ck_assert (th_pareto_complete (p, w, obj, 3, NULL));
  ck_assert_int_eq (th_pareto_choose (p), 2);
}
END_TEST

/* The motion guard: a point whose motion is further from the speaker's than the
 * defaults' is not chosen, however similar. */
START_TEST (test_motion_guard)
{
  ThParetoOptions o;
  g_autoptr (ThPareto) p = NULL;
  g_autofree char *dir = g_dir_make_tmp ("test-pareto-XXXXXX", NULL);
  g_autofree char *state = g_build_filename (dir, "state.json", NULL);
  const double w[15] = { 10, 1, 1, 1, 0, 10, 1, 1, 1, 20, 10, 1, 1, 1, 2 };
  /* mutually non-dominated: 1 the most similar, then 2 */
  const double obj[12] = { 0.01, 0.3, 5, 0.5, 0.03, 0.1, 6, 0.7, 0.02, 0.2, 4, 0.65 };
  const double motion[3][2] = { { 0.1, 0.5 }, { 0.4, 0.2 }, { 0.05, 0.3 } };

  th_pareto_options_init (&o);
  p = th_pareto_new (&o, NULL);
  ck_assert (th_pareto_complete (p, w, obj, 3, NULL));
  ck_assert_int_eq (th_pareto_choose (p), 1); /* not measured: no guard */
  for (guint i = 0; i < 3; i++)
    th_pareto_set_motion (p, i, motion[i]);
  ck_assert_int_eq (th_pareto_choose (p), 2);
  /* kept in the state */
  ck_assert (th_pareto_save (p, "ctx", state, NULL));
  {
    g_autoptr (ThPareto) q = th_pareto_load (state, &o, "ctx", NULL);
    ck_assert (q != NULL);
    ck_assert_double_eq (th_pareto_point (q, 1)->motion[0], 0.4);
    ck_assert_int_eq (th_pareto_choose (q), 2);
  }
  g_unlink (state);
  g_rmdir (dir);
}
END_TEST

START_TEST (test_bad_options)
{
  ThParetoOptions o;
  g_autoptr (GError) e = NULL;
  th_pareto_options_init (&o);
  o.children = 0;
  ck_assert (th_pareto_new (&o, &e) == NULL);
  ck_assert_error_matches (e, TH_PARETO_ERROR, TH_PARETO_ERROR_INVALID);
}
END_TEST

static Suite *
pareto_suite (void)
{
  Suite *s = suite_create ("pareto");
  TCase *tc = tcase_create ("core");
  tcase_set_timeout (tc, 120);
  tcase_add_test (tc, test_sort_brute_force);
  tcase_add_test (tc, test_hypervolume_known);
  tcase_add_test (tc, test_hypervolume_brute_force);
  tcase_add_test (tc, test_grid);
  tcase_add_test (tc, test_same_seed_same_front);
  tcase_add_test (tc, test_stability);
  tcase_add_test (tc, test_not_stable_while_improving);
  tcase_add_test (tc, test_resume);
  tcase_add_test (tc, test_choose);
  tcase_add_test (tc, test_motion_guard);
  tcase_add_test (tc, test_bad_options);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (pareto_suite)
