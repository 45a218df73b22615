/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of the batch and incremental searches: brute force on random small
 * graphs, incremental against batch, latency, reset and fallbacks. */
#include <math.h>
#include <stdlib.h>

#include "th-check.h"
#include "th-search.h"
#include "th-trajectory.h"
#include "th-units-random.h"

/* A random table of a few short sequences over a few phonemes, so that the
 * candidate lists stay small enough to enumerate. */
static ThUnitTable *
tiny_table (GRand *rand)
{
  static const guint groups[] = { 2, 1 };
  static const ThPhoneme pool[] = { TH_PH_SIL, TH_PH_P, TH_PH_M, TH_PH_AA, TH_PH_IY, TH_PH_F };
  ThUnitTable *t = th_unit_table_new (2, groups);
  guint n_seq = g_rand_int_range (rand, 1, 4);

  for (guint s = 0; s < n_seq; s++) {
    guint len = g_rand_int_range (rand, 2, 6);
    for (guint f = 0; f < len; f++) {
      float x[3] = { g_rand_double (rand), g_rand_double (rand), g_rand_double (rand) };
      ThPhoneme ph = pool[g_rand_int_range (rand, 0, G_N_ELEMENTS (pool))];
      ck_assert (th_unit_table_add (t, s, f, ph, x, NULL));
    }
  }
  ck_assert (th_unit_table_finish (t, NULL));
  return t;
}

static void
random_params (GRand *rand, const ThUnitTable *t, ThCostParams *p)
{
  th_cost_params_init (p);
  p->n = g_rand_int_range (rand, 0, 3);
  p->beta1 = -g_rand_double_range (rand, 0.0, 1.0);
  p->beta2 = g_rand_double_range (rand, 0.0, 1.0);
  p->p = g_rand_int_range (rand, 2, 6);
  p->wtc = g_rand_double_range (rand, 0.0, 2.0);
  p->wcc = g_rand_double_range (rand, 0.0, 2.0);
  p->wccf = g_rand_double_range (rand, 0.0, 2.0);
  /* a zero skip weight removes the search's best shortcut: test it too */
  p->wccg = g_rand_int_range (rand, 0, 4) == 0 ? 0.f : g_rand_double_range (rand, 0.0, 2.0);
  th_cost_params_resolve (p, t);
}

/* The minimal path cost over every combination of the frames' candidates. */
static double
brute_force (const ThUnitTable *t, const ThCostParams *p, const guint8 *targets, guint n,
             guint k)
{
  ThCandidate cand[8][64];
  ThCandidateSelector *sel = th_candidate_selector_new (t, p, k);
  guint count[8], index[8] = { 0 };
  guint8 window[TH_CONTEXT_LEN];
  g_autoptr (ThPath) path = th_path_new (n);
  double best = INFINITY;

  for (guint i = 0; i < n; i++) {
    th_target_window (targets, n, i, p->n, window);
    count[i] = th_candidate_selector_select (sel, window, NULL, NULL, cand[i]);
    ck_assert_uint_gt (count[i], 0);
  }
  th_candidate_selector_free (sel);
  for (;;) {
    guint i;
    for (i = 0; i < n; i++)
      path->units[i] = cand[i][index[i]].unit;
    th_path_score (path, t, p, targets);
    best = MIN (best, path->pc);
    for (i = 0; i < n; i++) {
      if (++index[i] < count[i])
        break;
      index[i] = 0;
    }
    if (i == n)
      return best;
  }
}

START_TEST (test_batch_equals_brute_force)
{
  GRand *rand = g_rand_new_with_seed (1234);

  for (int round = 0; round < 400; round++) {
    g_autoptr (ThUnitTable) t = tiny_table (rand);
    ThCostParams p;
    guint n = g_rand_int_range (rand, 1, 6);
    guint8 targets[8];
    /* K as large as the table is no pruning at all */
    guint k = round % 2 ? 0 : 64;
    g_autoptr (ThPath) path = NULL;
    double expected;

    random_params (rand, t, &p);
    for (guint i = 0; i < n; i++)
      targets[i] = th_unit_table_unit (t, g_rand_int_range (rand, 0, th_unit_table_size (t)))->phoneme;
    expected = brute_force (t, &p, targets, n, k);
    path = th_viterbi_search (t, &p, targets, n, k, NULL);
    ck_assert_ptr_nonnull (path);
    ck_assert_msg (fabs (path->pc - expected) <= 1e-4 * MAX (1.0, expected),
                   "round %d: viterbi %.6f, brute force %.6f", round, path->pc, expected);
  }
  g_rand_free (rand);
}
END_TEST

START_TEST (test_incremental_full_lag_equals_batch)
{
  GRand *rand = g_rand_new_with_seed (99);

  for (int round = 0; round < 200; round++) {
    g_autoptr (ThUnitTable) t = tiny_table (rand);
    ThCostParams p;
    guint n = g_rand_int_range (rand, 1, 8);
    guint8 targets[8];
    guint k = round % 2 ? 0 : 2;
    g_autoptr (ThPath) batch = NULL, inc = NULL;

    random_params (rand, t, &p);
    for (guint i = 0; i < n; i++)
      targets[i] = th_unit_table_unit (t, g_rand_int_range (rand, 0, th_unit_table_size (t)))->phoneme;
    batch = th_viterbi_search (t, &p, targets, n, k, NULL);
    inc = th_search_run (t, &p, targets, n, k, n, NULL);
    ck_assert_double_eq_tol (inc->pc, batch->pc, 1e-6 * MAX (1.0, batch->pc));
    for (guint i = 0; i < n; i++)
      ck_assert_uint_eq (inc->units[i], batch->units[i]);
  }
  g_rand_free (rand);
}
END_TEST

START_TEST (test_incremental_large)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (3000, 5);
  g_autofree guint8 *targets = th_random_targets (400, 6);
  ThCostParams p;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  {
    g_autoptr (ThPath) batch = th_viterbi_search (t, &p, targets, 400, 50, NULL);
    g_autoptr (ThPath) full = th_search_run (t, &p, targets, 400, 50, 400, NULL);
    double previous_gap = INFINITY;
    ck_assert_double_eq_tol (full->pc, batch->pc, 1e-6 * batch->pc);
    for (guint lag = 0; lag <= 16; lag += 8) {
      g_autoptr (ThPath) inc = th_search_run (t, &p, targets, 400, 50, lag, NULL);
      double gap = (inc->pc - batch->pc) / batch->pc;
      /* never better than the optimum, and a longer lookahead does not hurt much */
      ck_assert_msg (gap >= -1e-9, "lag %u beats the optimum: %g", lag, gap);
      ck_assert_msg (gap <= previous_gap + 0.01, "lag %u gap %g after %g", lag, gap, previous_gap);
      previous_gap = gap;
      /* the emitted path is a path of the candidates: the right viseme everywhere */
      for (guint i = 0; i < 400; i++)
        ck_assert_int_eq (th_unit_table_unit (t, inc->units[i])->viseme,
                          th_phoneme_viseme (targets[i]));
    }
    ck_assert_msg (previous_gap < 0.02, "lag 16 is %g above the optimum", previous_gap);
  }
}
END_TEST

START_TEST (test_latency_bound)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (2000, 11);
  g_autofree guint8 *targets = th_random_targets (300, 12);
  ThCostParams p;
  ThDecision d;

  th_cost_params_init (&p);
  for (guint lag = 0; lag <= 12; lag += 4) {
    g_autoptr (ThSearch) s = th_search_new (t, &p, 30, lag, NULL);
    guint64 got = 0;
    ck_assert_uint_eq (th_search_latency_frames (s), lag + TH_COST_DEFAULT_N);
    for (guint i = 0; i < 300; i++) {
      th_search_push (s, targets[i]);
      while (th_search_pop (s, &d))
        ck_assert_uint_eq (d.frame, got++);
      /* frame i - (L + n) is decided once frame i is pushed */
      ck_assert_uint_ge (got + th_search_latency_frames (s), i + 1);
      ck_assert_uint_eq (th_search_pending (s), i + 1 - got);
    }
    th_search_finish (s);
    while (th_search_pop (s, &d))
      ck_assert_uint_eq (d.frame, got++);
    ck_assert_uint_eq (got, 300);
  }
}
END_TEST

START_TEST (test_early_emission)
{
  /* one unit per viseme: every path agrees at once, so even a long lookahead
   * emits each frame as soon as its target context is known */
  static const guint groups[] = { 1 };
  g_autoptr (ThUnitTable) t = th_unit_table_new (1, groups);
  ThCostParams p;
  ThDecision d;
  g_autoptr (ThSearch) s = NULL;
  guint got = 0;

  for (int v = 0; v < TH_N_VISEMES; v++) {
    float x = v;
    ck_assert (th_unit_table_add (t, v, 0, th_viseme_representative (v), &x, NULL));
  }
  ck_assert (th_unit_table_finish (t, NULL));
  th_cost_params_init (&p);
  s = th_search_new (t, &p, 0, 50, NULL);
  for (guint i = 0; i < 40; i++) {
    th_search_push (s, i % 3 ? TH_PH_AA : TH_PH_M);
    while (th_search_pop (s, &d))
      got++;
    ck_assert_uint_eq (got, i + 1 > p.n ? i + 1 - p.n : 0);
  }
}
END_TEST

START_TEST (test_reset_and_utterances)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (1000, 3);
  g_autofree guint8 *targets = th_random_targets (60, 4);
  ThCostParams p;
  ThDecision d;
  g_autoptr (ThSearch) s = NULL;
  guint got = 0;

  th_cost_params_init (&p);
  s = th_search_new (t, &p, 20, 4, NULL);
  for (guint i = 0; i < 30; i++)
    th_search_push (s, targets[i]);
  th_search_reset (s);
  ck_assert (!th_search_pop (s, &d));
  ck_assert_uint_eq (th_search_pending (s), 0);
  /* two utterances in a row: each starts at frame 0 without a predecessor */
  for (int utt = 0; utt < 2; utt++) {
    for (guint i = 0; i < 60; i++)
      th_search_push (s, targets[i]);
    th_search_finish (s);
    got = 0;
    while (th_search_pop (s, &d)) {
      ck_assert_uint_eq (d.frame, got);
      if (got == 0)
        ck_assert (d.vc == 0.f && d.sc == 0.f);
      got++;
    }
    ck_assert_uint_eq (got, 60);
  }
  /* finishing twice, or an empty utterance, decides nothing more */
  th_search_finish (s);
  ck_assert (!th_search_pop (s, &d));
}
END_TEST

START_TEST (test_viseme_fallback)
{
  /* no bilabial in the table: /m/ takes the nearest viseme that has units */
  static const guint groups[] = { 1 };
  g_autoptr (ThUnitTable) t = th_unit_table_new (1, groups);
  const guint8 targets[] = { TH_PH_M, TH_PH_M, TH_PH_AA };
  float x = 0.f;
  ThCostParams p;
  g_autoptr (ThPath) path = NULL;

  ck_assert (th_unit_table_add (t, 0, 0, TH_PH_SIL, &x, NULL));
  ck_assert (th_unit_table_add (t, 0, 1, TH_PH_AA, &x, NULL));
  ck_assert (th_unit_table_add (t, 0, 2, TH_PH_IY, &x, NULL));
  ck_assert (th_unit_table_finish (t, NULL));
  ck_assert_int_eq (th_candidates_viseme (t, TH_VIS_PBM), TH_VIS_SIL);
  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  path = th_viterbi_search (t, &p, targets, 3, 0, NULL);
  ck_assert_ptr_nonnull (path);
  ck_assert_uint_eq (path->units[0], 0);
  ck_assert_uint_eq (path->units[2], 1);
}
END_TEST

START_TEST (test_errors)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (100, 1);
  const guint8 targets[] = { TH_PH_AA };
  GError *error = NULL;
  ThCostParams p;
  g_autoptr (ThPath) empty = NULL;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  p.wtc = -1.f;
  ck_assert_ptr_null (th_viterbi_search (t, &p, targets, 1, 0, &error));
  ck_assert_error_matches (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS);
  g_clear_error (&error);
  ck_assert_ptr_null (th_search_new (t, &p, 0, 4, &error));
  g_clear_error (&error);
  p.wtc = 1.f;
  empty = th_viterbi_search (t, &p, targets, 0, 0, &error);
  ck_assert_ptr_nonnull (empty);
  ck_assert_uint_eq (empty->n_frames, 0);
}
END_TEST

/* ---- the fast paths against plain references ------------------------------ */

/* Sequences of speech-like phoneme runs with random features in GROUPS. */
static ThUnitTable *
grouped_table (GRand *rand, guint n_units, guint n_groups, const guint *groups)
{
  ThUnitTable *t = th_unit_table_new (n_groups, groups);
  guint dim = 0, u = 0;
  float x[64];

  for (guint g = 0; g < n_groups; g++)
    dim += groups[g];
  ck_assert_uint_le (dim, G_N_ELEMENTS (x));
  for (guint seq = 0; u < n_units; seq++) {
    guint len = g_rand_int_range (rand, 20, 80);
    ThPhoneme ph = TH_PH_SIL;
    for (guint f = 0; f < len && u < n_units; f++, u++) {
      if (g_rand_int_range (rand, 0, 3) == 0)
        ph = g_rand_int_range (rand, 0, TH_N_PHONEMES);
      for (guint d = 0; d < dim; d++)
        x[d] = g_rand_double_range (rand, -1.0, 1.0);
      ck_assert (th_unit_table_add (t, seq, f, ph, x, NULL));
    }
  }
  ck_assert (th_unit_table_finish (t, NULL));
  return t;
}

static int
candidate_cmp (gconstpointer a, gconstpointer b)
{
  const ThCandidate *x = a, *y = b;
  if (x->tc != y->tc)
    return x->tc < y->tc ? -1 : 1;
  return (x->unit > y->unit) - (x->unit < y->unit);
}

/* The selector's K best are those of th_target_cost over every unit of the
 * viseme, with the same target costs to the bit. */
START_TEST (test_selector_matches_reference)
{
  static const guint groups[] = { 16, 4, 4 };
  g_autoptr (GRand) rand = g_rand_new_with_seed (11);
  g_autoptr (ThUnitTable) t = grouped_table (rand, 4000, 3, groups);
  const guint k = 40;
  ThCostParams p;
  ThCandidateSelector *sel;
  g_autofree ThCandidate *out = NULL, *ref = NULL;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  sel = th_candidate_selector_new (t, &p, k);
  out = g_new (ThCandidate, th_candidate_selector_capacity (sel));
  ref = g_new (ThCandidate, th_unit_table_size (t));
  for (guint round = 0; round < 200; round++) {
    guint8 window[TH_CONTEXT_LEN];
    const guint32 *units;
    guint n, m;
    ThViseme vis;

    for (guint i = 0; i < 2 * p.n + 1; i++)
      window[i] = g_rand_int_range (rand, 0, TH_N_PHONEMES);
    vis = th_candidates_viseme (t, th_phoneme_viseme (window[p.n]));
    units = th_unit_table_viseme_units (t, vis, &n);
    for (guint i = 0; i < n; i++)
      ref[i] = (ThCandidate) { units[i], th_target_cost (&p, window, th_unit_table_unit (t, units[i])), 0.f };
    qsort (ref, n, sizeof *ref, candidate_cmp);
    m = th_candidate_selector_select (sel, window, NULL, NULL, out);
    ck_assert_uint_eq (m, MIN (n, k));
    qsort (out, m, sizeof *out, candidate_cmp);
    for (guint i = 0; i < m; i++) {
      ck_assert_uint_eq (out[i].unit, ref[i].unit);
      ck_assert (out[i].tc == ref[i].tc);
    }
  }
  th_candidate_selector_free (sel);
}
END_TEST

static int
unit_order_cmp (gconstpointer a, gconstpointer b)
{
  const ThCandidate *x = a, *y = b;
  return (x->unit > y->unit) - (x->unit < y->unit);
}

/* The selection by contexts (th-candidates-index.h) on a random speech-like
 * table, where hundreds of units share a context and so tie at the pruning
 * threshold: the same K units as the K smallest by (th_target_cost, unit) over
 * the whole viseme, and the same continuations as
 * th_candidates_add_continuations from the same previous column. */
START_TEST (test_selector_contexts_match_reference)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (20000, 5);
  g_autofree guint8 *targets = th_random_targets (80, 6);
  ThCostParams p;
  ThCandidateSelector *sel;
  ThStepScratch *scratch;
  ThColumn cols[2];
  g_autofree ThCandidate *ref = NULL;
  g_autofree ThContinuation *work = NULL;
  g_autofree guint8 *marked = NULL;
  float v[TH_CONTEXT_LEN];
  const guint k = 50;
  guint max, ties = 0;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  th_target_weights (&p, v);
  sel = th_candidate_selector_new (t, &p, k);
  max = th_candidate_selector_capacity (sel);
  scratch = th_step_scratch_new (t, max);
  ref = g_new (ThCandidate, th_unit_table_size (t));
  work = g_new (ThContinuation, max);
  marked = g_new0 (guint8, th_unit_table_size (t));
  for (guint c = 0; c < 2; c++) {
    cols[c].cand = g_new (ThCandidate, max);
    cols[c].acc = g_new (double, max);
    cols[c].back = g_new (gint32, max);
    cols[c].order = g_new (guint32, max);
    cols[c].heap = g_new (guint32, max);
  }
  for (guint i = 0; i < 80; i++) {
    ThColumn *cur = &cols[i % 2], *prev = i > 0 ? &cols[(i + 1) % 2] : NULL;
    guint8 window[TH_CONTEXT_LEN];
    const guint32 *units;
    guint n, m;
    ThViseme vis;

    th_target_window (targets, 80, i, p.n, window);
    vis = th_candidates_viseme (t, th_phoneme_viseme (window[p.n]));
    units = th_unit_table_viseme_units (t, vis, &n);
    for (guint j = 0; j < n; j++)
      ref[j] = (ThCandidate) { units[j], th_target_cost (&p, window, th_unit_table_unit (t, units[j])), 0.f };
    qsort (ref, n, sizeof *ref, candidate_cmp);
    ck_assert_uint_gt (n, k);
    if (ref[k].tc == ref[k - 1].tc)
      ties++;
    m = k;
    for (guint j = 0; j < m; j++)
      marked[ref[j].unit] = 1;
    if (prev)
      m = th_candidates_add_continuations (t, &p, v, window, NULL, vis, prev, k, marked, work, ref, m);
    for (guint j = 0; j < m; j++)
      marked[ref[j].unit] = 0;

    cur->n = th_candidate_selector_select (sel, window, NULL, prev, cur->cand);
    ck_assert_uint_eq (cur->n, m);
    /* the step needs them in the selector's order: compare sorted copies */
    {
      g_autofree ThCandidate *got = g_memdup2 (cur->cand, m * sizeof *got);
      qsort (got, m, sizeof *got, unit_order_cmp);
      qsort (ref, m, sizeof *ref, unit_order_cmp);
      for (guint j = 0; j < m; j++) {
        ck_assert_uint_eq (got[j].unit, ref[j].unit);
        ck_assert (got[j].tc == ref[j].tc);
      }
    }
    th_viterbi_step (t, &p, prev, cur, scratch);
  }
  /* the case this is about: the K-th and the next unit cost the same */
  ck_assert_uint_gt (ties, 20);
  for (guint c = 0; c < 2; c++) {
    g_free (cols[c].cand);
    g_free (cols[c].acc);
    g_free (cols[c].back);
    g_free (cols[c].order);
    g_free (cols[c].heap);
  }
  th_step_scratch_free (scratch);
  th_candidate_selector_free (sel);
}
END_TEST

typedef struct {
  float key;
  ThCandidate c;
} KeyedCandidate;

static int
keyed_cmp (gconstpointer a, gconstpointer b)
{
  const KeyedCandidate *x = a, *y = b;
  if (x->key != y->key)
    return x->key < y->key ? -1 : 1;
  return (x->c.unit > y->c.unit) - (x->c.unit < y->c.unit);
}

/* With the trajectory term on, the K best by wtc TC + wtraj TJ over the viseme
 * (target costs through the context index, distances per unit), the same units
 * and costs as scoring every unit with th_target_cost and th_trajectory_distance_to. */
START_TEST (test_selector_trajectory_matches_reference)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (8000, 7);
  g_autofree guint8 *targets = th_random_targets (60, 8);
  const ThTrajectory *traj = th_unit_table_trajectory (t);
  g_autofree KeyedCandidate *ref = NULL;
  g_autofree ThCandidate *out = NULL;
  ThCandidateSelector *sel;
  ThCostParams p;
  const guint k = 40;

  ck_assert (traj != NULL);
  th_cost_params_init (&p);
  p.wtraj = 5.f;
  th_cost_params_resolve (&p, t);
  sel = th_candidate_selector_new (t, &p, k);
  ck_assert (th_candidate_selector_trajectory (sel) == traj);
  out = g_new (ThCandidate, th_candidate_selector_capacity (sel));
  ref = g_new (KeyedCandidate, th_unit_table_size (t));
  for (guint i = 0; i < 60; i++) {
    guint8 window[TH_CONTEXT_LEN], tw[TH_TRAJECTORY_WINDOW];
    float predicted[TH_TRAJECTORY_MAX_PARAMS];
    const guint32 *units;
    guint n, m;

    th_target_window (targets, 60, i, p.n, window);
    th_target_window (targets, 60, i, TH_TRAJECTORY_REACH, tw);
    th_trajectory_predict_window (traj, tw, predicted);
    units = th_unit_table_viseme_units (t, th_candidates_viseme (t, th_phoneme_viseme (window[p.n])), &n);
    for (guint j = 0; j < n; j++) {
      ThCandidate c = { units[j], th_target_cost (&p, window, th_unit_table_unit (t, units[j])),
                        th_trajectory_distance_to (th_trajectory_unit (traj, units[j]), predicted,
                                                   th_trajectory_n_params (traj)) };
      ref[j] = (KeyedCandidate) { p.wtc * c.tc + p.wtraj * c.tj, c };
    }
    qsort (ref, n, sizeof *ref, keyed_cmp);
    m = th_candidate_selector_select (sel, window, predicted, NULL, out);
    ck_assert_uint_eq (m, MIN (n, k));
    qsort (out, m, sizeof *out, unit_order_cmp);
    {
      g_autofree ThCandidate *want = g_new (ThCandidate, m);
      for (guint j = 0; j < m; j++)
        want[j] = ref[j].c;
      qsort (want, m, sizeof *want, unit_order_cmp);
      for (guint j = 0; j < m; j++) {
        ck_assert_uint_eq (out[j].unit, want[j].unit);
        ck_assert (out[j].tc == want[j].tc);
        ck_assert (out[j].tj == want[j].tj);
      }
    }
  }
  th_candidate_selector_free (sel);
}
END_TEST

/* th_viterbi_step against every transition scored with th_visual_cost and
 * th_skip_cost, for group layouts of whole vectors, with remainders (GRID's
 * 20, 3, 1) and of more than four groups. */
START_TEST (test_step_matches_reference)
{
  static const guint layouts[3][5] = { { 16, 4, 4 }, { 20, 3, 1 }, { 8, 5, 4, 3, 2 } };
  static const guint n_groups[3] = { 3, 3, 5 };
  g_autoptr (GRand) rand = g_rand_new_with_seed (12);

  for (guint l = 0; l < 3; l++) {
    g_autoptr (ThUnitTable) t = grouped_table (rand, 3000, n_groups[l], layouts[l]);
    g_autofree guint8 *targets = th_random_targets (60, 100 + l);
    ThCandidateSelector *sel;
    ThStepScratch *scratch;
    ThColumn cols[2];
    ThCostParams p;
    guint max, checked = 0;

    th_cost_params_init (&p);
    th_cost_params_resolve (&p, t);
    sel = th_candidate_selector_new (t, &p, 30);
    max = th_candidate_selector_capacity (sel);
    scratch = th_step_scratch_new (t, max);
    for (guint c = 0; c < 2; c++) {
      cols[c].cand = g_new (ThCandidate, max);
      cols[c].acc = g_new (double, max);
      cols[c].back = g_new (gint32, max);
      cols[c].order = g_new (guint32, max);
      cols[c].heap = g_new (guint32, max);
    }
    for (guint i = 0; i < 60; i++) {
      ThColumn *cur = &cols[i % 2], *prev = i > 0 ? &cols[(i + 1) % 2] : NULL;
      guint8 window[TH_CONTEXT_LEN];

      th_target_window (targets, 60, i, p.n, window);
      cur->n = th_candidate_selector_select (sel, window, NULL, prev, cur->cand);
      th_viterbi_step (t, &p, prev, cur, scratch);
      for (guint j = 0; prev && j < cur->n; j++) {
        guint32 u = cur->cand[j].unit;
        double best = INFINITY, second = INFINITY, ref;
        gint32 best_i = -1;
        for (guint k = 0; k < prev->n; k++) {
          guint32 pu = prev->cand[k].unit;
          double c;
          if (!isfinite (prev->acc[k]))
            continue;
          c = prev->acc[k]
              + (double) p.wcc * ((double) p.wccf * th_visual_cost (&p, t, th_unit_table_features (t, u),
                                                                    th_unit_table_join_features (t, pu))
                                  + (double) p.wccg * th_skip_cost (&p, th_unit_table_unit (t, u),
                                                                    th_unit_table_unit (t, pu)));
          if (c < best) {
            second = best;
            best = c;
            best_i = k;
          } else if (c < second) {
            second = c;
          }
        }
        ref = (double) p.wtc * cur->cand[j].tc + best;
        ck_assert_msg (fabs (cur->acc[j] - ref) <= 1e-5 * MAX (1.0, fabs (ref)),
                       "layout %u frame %u: acc %.9f, reference %.9f", l, i, cur->acc[j], ref);
        if (second - best > 1e-4 * MAX (1.0, fabs (best)))
          ck_assert_int_eq (cur->back[j], best_i);
        checked++;
      }
    }
    ck_assert_uint_gt (checked, 1000);
    for (guint c = 0; c < 2; c++) {
      g_free (cols[c].cand);
      g_free (cols[c].acc);
      g_free (cols[c].back);
      g_free (cols[c].order);
      g_free (cols[c].heap);
    }
    th_step_scratch_free (scratch);
    th_candidate_selector_free (sel);
  }
}
END_TEST

/* Forced decisions take the unit the surviving paths favour together: on these
 * 20 utterances the gap to batch at L = 8 is 3.67%; the best path's unit (the
 * rule before) gives 4.16%. (With the paper's visual cost, before joins were
 * measured against the recorded continuation, 2.29% and 2.71%: consecutive
 * frames no longer add to the path cost, so the same misses weigh more.) */
START_TEST (test_forced_decisions_quality)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (10000, 1);
  ThCostParams p;
  double gap = 0.0;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  for (guint u = 0; u < 20; u++) {
    guint len = 50 + (u * 37) % 200;
    g_autofree guint8 *utt = th_random_targets (len, 1000 + u);
    g_autoptr (ThPath) batch = th_viterbi_search (t, &p, utt, len, 200, NULL);
    g_autoptr (ThPath) inc = th_search_run (t, &p, utt, len, 200, 8, NULL);
    ck_assert (inc->pc >= batch->pc - 1e-6 * batch->pc);
    gap += (inc->pc - batch->pc) / batch->pc / 20;
  }
  ck_assert_msg (gap < 0.039, "mean gap %.3f%%", 100 * gap);
}
END_TEST

/* Pruning quality on a fixed random table (20 000 units, 300 frames): K = 200
 * stays within 0.26% of the unpruned optimum and K = 50 within 5.1%. A
 * selection that kept worse units (a cap of 10 per context gave 1.3% at 10k
 * units instead of 0.11%) fails here. */
START_TEST (test_pruning_quality)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (20000, 3);
  g_autofree guint8 *targets = th_random_targets (300, 4);
  ThCostParams p;

  th_cost_params_init (&p);
  th_cost_params_resolve (&p, t);
  {
    g_autoptr (ThPath) all = th_viterbi_search (t, &p, targets, 300, 0, NULL);
    g_autoptr (ThPath) k200 = th_viterbi_search (t, &p, targets, 300, 200, NULL);
    g_autoptr (ThPath) k50 = th_viterbi_search (t, &p, targets, 300, 50, NULL);
    double gap200 = (k200->pc - all->pc) / all->pc, gap50 = (k50->pc - all->pc) / all->pc;
    ck_assert (gap200 >= -1e-9 && gap50 >= -1e-9);
    ck_assert_msg (gap200 < 0.0035, "K = 200: gap %.4f%%", 100 * gap200);
    ck_assert_msg (gap50 < 0.06, "K = 50: gap %.4f%%", 100 * gap50);
  }
}
END_TEST

static Suite *
viterbi_suite (void)
{
  Suite *s = suite_create ("viterbi");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 120);
  tcase_add_test (tc, test_batch_equals_brute_force);
  tcase_add_test (tc, test_incremental_full_lag_equals_batch);
  tcase_add_test (tc, test_incremental_large);
  tcase_add_test (tc, test_latency_bound);
  tcase_add_test (tc, test_early_emission);
  tcase_add_test (tc, test_reset_and_utterances);
  tcase_add_test (tc, test_viseme_fallback);
  tcase_add_test (tc, test_errors);
  tcase_add_test (tc, test_selector_matches_reference);
  tcase_add_test (tc, test_selector_contexts_match_reference);
  tcase_add_test (tc, test_selector_trajectory_matches_reference);
  tcase_add_test (tc, test_step_matches_reference);
  tcase_add_test (tc, test_forced_decisions_quality);
  tcase_add_test (tc, test_pruning_quality);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (viterbi_suite)
