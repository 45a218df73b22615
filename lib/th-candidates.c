/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-candidates.c: candidate lists by viseme, pruned by target cost. */
#include "th-candidates.h"
#include "th-candidates-index.h"
#include "th-trajectory.h"

#include <math.h>
#include <string.h>

/* A candidate with the cost it is ranked by. */
typedef struct {
  float key;
  ThCandidate c;
} Scored;

struct _ThCandidateSelector {
  const ThUnitTable *table;
  const ThCostParams *params;
  const ThTrajectory *traj; /* NULL: the trajectory term is off */
  float key_tc, key_tj;     /* the ranking cost key_tc * TC + key_tj * TJ */
  guint k;
  guint capacity;
  Scored *work;       /* every unit of the largest viseme */
  ThContinuation *continuations; /* [capacity] */
  guint8 *marked;     /* [units] already a candidate of the frame being built */
  float v[TH_CONTEXT_LEN]; /* normalised context weights of eq. (1) */
  /* A unit's target cost is that of its context: the frame scores each context
   * of the viseme once (th-candidates-index.h). Without the trajectory term the
   * K best are found among contexts too. */
  guint width;
  ThContextIndex *index;
  float *context_tc;  /* [contexts of the largest viseme] the frame's eq. (1) per context */
  guint32 *ids;       /* [same] contexts being ranked */
  guint32 *tied;      /* [units of the largest viseme] units at the pruning threshold */
  /* the frame's v_t * M[target_t][q], rows of TH_N_PHONEMES (th_target_cost_weighted's
   * products, so the sums are the same to the bit) */
  float *weighted;    /* [width * TH_N_PHONEMES] */
  gboolean no_mouth_rule; /* th_candidate_selector_set_mouth_rule (FALSE) */
};

ThViseme
th_candidates_viseme (const ThUnitTable *table, ThViseme vis)
{
  ThPhoneme want = th_viseme_representative (vis);
  ThViseme best = TH_N_VISEMES;
  float best_d = G_MAXFLOAT;
  guint n;

  th_unit_table_viseme_units (table, vis, &n);
  if (n > 0)
    return vis;
  for (int v = 0; v < TH_N_VISEMES; v++) {
    float d;
    th_unit_table_viseme_units (table, v, &n);
    if (n == 0)
      continue;
    d = th_phoneme_distance (want, th_viseme_representative (v));
    if (d < best_d) {
      best_d = d;
      best = v;
    }
  }
  return best;
}

ThCandidateSelector *
th_candidate_selector_new (const ThUnitTable *table, const ThCostParams *params, guint k)
{
  ThCandidateSelector *s = g_new0 (ThCandidateSelector, 1);
  guint most = 0, n;

  for (int v = 0; v < TH_N_VISEMES; v++) {
    th_unit_table_viseme_units (table, v, &n);
    most = MAX (most, n);
  }
  s->table = table;
  s->params = params;
  s->k = k >= most ? 0 : k;
  s->capacity = s->k == 0 ? most : MIN (2 * s->k, most);
  s->work = g_new (Scored, MAX (most, 1));
  s->traj = th_cost_trajectory (params, table);
  /* without the trajectory term the ranking is by TC alone, whatever wtc is */
  s->key_tc = s->traj ? params->wtc : 1.f;
  s->key_tj = s->traj ? params->wtraj : 0.f;
  s->continuations = g_new (ThContinuation, MAX (s->capacity, 1));
  s->marked = g_new0 (guint8, MAX (th_unit_table_size (table), 1));
  th_target_weights (params, s->v);
  s->width = 2 * params->n + 1;
  s->weighted = g_new (float, s->width * TH_N_PHONEMES);
  {
    guint most_contexts = 0;
    s->index = th_context_index_new (table, params->n);
    for (int v = 0; v < TH_N_VISEMES; v++)
      most_contexts = MAX (most_contexts, th_context_index_viseme (s->index, v)->n_contexts);
    s->context_tc = g_new (float, MAX (most_contexts, 1));
    s->ids = g_new (guint32, MAX (most_contexts, 1));
    s->tied = g_new (guint32, MAX (most, 1));
  }
  return s;
}

void
th_candidate_selector_free (ThCandidateSelector *s)
{
  if (!s)
    return;
  g_free (s->work);
  g_free (s->continuations);
  g_free (s->marked);
  g_free (s->weighted);
  th_context_index_free (s->index);
  g_free (s->context_tc);
  g_free (s->ids);
  g_free (s->tied);
  g_free (s);
}

guint
th_candidate_selector_capacity (const ThCandidateSelector *s)
{
  return s->capacity;
}

const ThTrajectory *
th_candidate_selector_trajectory (const ThCandidateSelector *s)
{
  return s->traj;
}

static inline gboolean
candidate_less (const Scored *x, const Scored *y)
{
  return x->key < y->key || (x->key == y->key && x->c.unit < y->c.unit);
}

static void
swap_candidates (Scored *a, Scored *b)
{
  Scored t = *a;
  *a = *b;
  *b = t;
}

/* Moves the K smallest (by candidate_less, a total order) to the front:
 * quickselect with Lomuto partitions, O(n) on average. */
static void
select_smallest (Scored *c, guint n, guint k)
{
  guint lo = 0, hi = n;

  while (hi - lo > 1) {
    guint store = lo;
    swap_candidates (&c[lo + (hi - lo) / 2], &c[hi - 1]);
    for (guint i = lo; i + 1 < hi; i++)
      if (candidate_less (&c[i], &c[hi - 1]))
        swap_candidates (&c[i], &c[store++]);
    swap_candidates (&c[store], &c[hi - 1]);
    if (store == k)
      return;
    if (store < k)
      lo = store + 1;
    else
      hi = store;
  }
}

/* Unit U with target cost TC and, with the trajectory term on, its distance to
 * PREDICTED. */
static inline ThCandidate
score (ThCandidateSelector *s, float tc, const float *predicted, guint32 unit)
{
  ThCandidate c = { unit, tc, 0.f };
  if (s->traj)
    c.tj = th_trajectory_distance_to (th_trajectory_unit (s->traj, unit), predicted,
                                      th_trajectory_n_params (s->traj));
  return c;
}

static inline gboolean
continuation_less (const ThContinuation *x, const ThContinuation *y)
{
  return x->acc < y->acc || (x->acc == y->acc && x->index < y->index);
}

static void
sift_continuation (ThContinuation *c, guint i, guint n)
{
  for (;;) {
    guint l = 2 * i + 1, top = i;
    ThContinuation t;
    if (l < n && continuation_less (&c[top], &c[l]))
      top = l;
    if (l + 1 < n && continuation_less (&c[top], &c[l + 1]))
      top = l + 1;
    if (top == i)
      return;
    t = c[i];
    c[i] = c[top];
    c[top] = t;
    i = top;
  }
}

static void
sort_continuations (ThContinuation *c, guint n)
{
  if (n <= 32) {
    /* insertion sort: a few dozen entries */
    for (guint i = 1; i < n; i++) {
      ThContinuation x = c[i];
      guint j = i;
      while (j > 0 && continuation_less (&x, &c[j - 1])) {
        c[j] = c[j - 1];
        j--;
      }
      c[j] = x;
    }
    return;
  }
  /* heapsort: at K = 400 there are hundreds, and insertion sort took half the
   * selector's time */
  for (guint i = n / 2; i-- > 0;)
    sift_continuation (c, i, n);
  for (guint end = n; end-- > 1;) {
    ThContinuation t = c[0];
    c[0] = c[end];
    c[end] = t;
    sift_continuation (c, 0, end);
  }
}

/* Eq. (1) of context C of G from the frame's weighted rows:
 * th_target_cost_weighted's sum in its order, so the same to the bit. */
static inline float
context_cost (const ThCandidateSelector *s, const ThContextGroups *g, guint c)
{
  const guint8 *ctx = g->keys + (gsize) c * s->width;
  float sum = 0.f;

  for (guint t = 0; t < s->width; t++)
    sum += s->weighted[t * TH_N_PHONEMES + ctx[t]];
  return sum;
}

static int
unit_cmp (gconstpointer a, gconstpointer b)
{
  guint32 x = *(const guint32 *) a, y = *(const guint32 *) b;
  return (x > y) - (x < y);
}

/* Appends the units of context C (all with target cost TC) to OUT at N. */
static guint
take_context (ThCandidateSelector *s, const ThContextGroups *g, guint c, ThCandidate *out, guint n)
{
  for (guint32 i = g->start[c]; i < g->start[c + 1]; i++) {
    out[n++] = (ThCandidate) { g->units[i], s->context_tc[c], 0.f };
    s->marked[g->units[i]] = 1;
  }
  return n;
}

/* The K smallest units of G by (target cost, unit), the order of candidate_less,
 * into OUT: a quickselect over contexts, each counting as many units as it has.
 * Contexts cheaper than the K-th unit's cost come whole; of those at that cost,
 * the lowest unit numbers. Returns K. */
static guint
select_by_context (ThCandidateSelector *s, const ThContextGroups *g, guint k, ThCandidate *out)
{
  guint32 *ids = s->ids;
  const float *tc = s->context_tc;
  guint lo = 0, hi = g->n_contexts, need = k, n = 0;

  for (guint c = 0; c < g->n_contexts; c++)
    ids[c] = c;
  while (need > 0) {
    float pivot;
    guint lt = lo, gt = hi, i = lo, below = 0, at = 0;
    g_assert (lo < hi);
    pivot = tc[ids[lo + (hi - lo) / 2]];
    /* three-way partition: [lo, lt) cheaper, [lt, gt) at pivot, [gt, hi) dearer */
    while (i < gt) {
      guint32 c = ids[i];
      if (tc[c] < pivot) {
        ids[i++] = ids[lt];
        ids[lt++] = c;
      } else if (tc[c] > pivot) {
        ids[i] = ids[--gt];
        ids[gt] = c;
      } else {
        i++;
      }
    }
    for (guint j = lo; j < lt; j++)
      below += g->start[ids[j] + 1] - g->start[ids[j]];
    if (need <= below) {
      hi = lt;
      continue;
    }
    for (guint j = lo; j < lt; j++)
      n = take_context (s, g, ids[j], out, n);
    need -= below;
    for (guint j = lt; j < gt; j++)
      at += g->start[ids[j] + 1] - g->start[ids[j]];
    if (need >= at) {
      for (guint j = lt; j < gt; j++)
        n = take_context (s, g, ids[j], out, n);
      need -= at;
      lo = gt;
      continue;
    }
    /* the threshold: the lowest unit numbers of the contexts at the pivot */
    {
      guint m = 0;
      for (guint j = lt; j < gt; j++)
        for (guint32 u = g->start[ids[j]]; u < g->start[ids[j] + 1]; u++)
          s->tied[m++] = g->units[u];
      if (gt - lt > 1)
        qsort (s->tied, m, sizeof *s->tied, unit_cmp);
      for (guint j = 0; j < need; j++) {
        out[n++] = (ThCandidate) { s->tied[j], pivot, 0.f };
        s->marked[s->tied[j]] = 1;
      }
      need = 0;
    }
  }
  return n;
}

/* Continuations (th_candidates_add_continuations) with their target costs read
 * from the frame's per-context costs. */
static guint
add_continuations_indexed (ThCandidateSelector *s, const guint8 *targets, const float *predicted,
                           ThViseme vis, const ThColumn *prev, ThCandidate *out, guint n)
{
  ThContinuation *work = s->continuations;
  guint m = 0;

  for (guint i = 0; i < prev->n; i++) {
    gint64 next;
    if (!isfinite (prev->acc[i]))
      continue;
    next = th_unit_table_successor (s->table, prev->cand[i].unit);
    if (next < 0 || s->marked[next] || th_unit_table_unit (s->table, next)->viseme != vis)
      continue;
    work[m++] = (ThContinuation) { prev->acc[i], i, (guint32) next };
  }
  sort_continuations (work, m);
  m = MIN (m, s->k);
  for (guint c = 0; c < m; c++) {
    guint32 u = work[c].next, ctx = th_context_index_unit_context (s->index, u);
    s->marked[u] = 1;
    out[n++] = score (s,
                      ctx != G_MAXUINT32 ? s->context_tc[ctx]
                                         : th_target_cost_weighted (s->params, s->v, targets,
                                                                    th_unit_table_unit (s->table, u)),
                      predicted, u);
  }
  return n;
}

static guint
select_viseme (ThCandidateSelector *s, const guint8 *targets, const float *predicted,
               const ThColumn *prev, ThCandidate *out)
{
  ThViseme vis = th_candidates_viseme (s->table, th_phoneme_viseme (targets[s->params->n]));
  const float *m = th_phoneme_distance_matrix ();
  const ThContextGroups *g;
  const guint32 *units;
  guint n;

  g_return_val_if_fail (predicted != NULL || s->traj == NULL, 0);
  if (vis == TH_N_VISEMES)
    return 0;
  units = th_unit_table_viseme_units (s->table, vis, &n);
  g = th_context_index_viseme (s->index, vis);
  for (guint t = 0; t < s->width; t++)
    for (guint q = 0; q < TH_N_PHONEMES; q++)
      s->weighted[t * TH_N_PHONEMES + q] = s->v[t] * m[targets[t] * TH_N_PHONEMES + q];
  for (guint c = 0; c < g->n_contexts; c++)
    s->context_tc[c] = context_cost (s, g, c);
  if (s->k == 0 || n <= s->k) {
    /* every unit of the viseme: continuations are among them */
    for (guint i = 0; i < n; i++)
      out[i] = score (s, s->context_tc[g->context_of[i]], predicted, units[i]);
    return n;
  }
  if (!s->traj) {
    n = select_by_context (s, g, s->k, out);
  } else {
    /* the ranking cost wtc TC + wtraj TJ differs unit by unit */
    for (guint i = 0; i < n; i++) {
      Scored *w = &s->work[i];
      w->c = score (s, s->context_tc[g->context_of[i]], predicted, units[i]);
      w->key = s->key_tc * w->c.tc + s->key_tj * w->c.tj;
    }
    select_smallest (s->work, n, s->k);
    n = s->k;
    for (guint i = 0; i < n; i++) {
      out[i] = s->work[i].c;
      s->marked[out[i].unit] = 1;
    }
  }
  if (prev)
    n = add_continuations_indexed (s, targets, s->traj ? predicted : NULL, vis, prev, out, n);
  for (guint i = 0; i < n; i++)
    s->marked[out[i].unit] = 0;
  return n;
}

/* Unit U as a candidate of a frame: eq. (1) against TARGETS with the weights V and,
 * with TRAJ, its distance to PREDICTED. */
static ThCandidate
scored_unit (const ThUnitTable *table, const ThCostParams *params, const float *v,
             const guint8 *targets, const ThTrajectory *traj, const float *predicted, guint32 u)
{
  return (ThCandidate) {
    u, th_target_cost_weighted (params, v, targets, th_unit_table_unit (table, u)),
    traj ? th_trajectory_distance_to (th_trajectory_unit (traj, u), predicted,
                                      th_trajectory_n_params (traj))
         : 0.f };
}

/* Is the frame's whole target window silence? */
static gboolean
deep_silence (const ThCostParams *params, const guint8 *targets)
{
  for (guint t = 0; t < 2 * params->n + 1; t++)
    if (targets[t] != TH_PH_SIL)
      return FALSE;
  return TRUE;
}

/* Keeps the candidates of OUT (N) whose mouth flags have FLAG. Where none has
 * and FILL: every unit with it (by index; a rest unit's context is silence, so
 * their target costs are alike) up to ROOM; else all N stay. */
static guint
keep_flagged (const ThUnitTable *table, const ThCostParams *params, const float *v,
              const guint8 *targets, const float *predicted, const guint8 *flags, guint8 flag,
              gboolean fill, guint room, ThCandidate *out, guint n)
{
  const ThTrajectory *traj = predicted ? th_unit_table_trajectory (table) : NULL;
  guint m = 0, n_units = th_unit_table_size (table);

  for (guint i = 0; i < n; i++)
    if (flags[out[i].unit] & flag)
      out[m++] = out[i];
  if (m > 0)
    return m;
  if (!fill)
    return n;
  for (guint u = 0; u < n_units && m < room; u++)
    if (flags[u] & flag)
      out[m++] = scored_unit (table, params, v, targets, traj, predicted, u);
  return m;
}

guint
th_candidates_keep_mouth (const ThUnitTable *table, const ThCostParams *params, const float *v,
                          const guint8 *targets, const float *predicted, guint room,
                          ThCandidate *out, guint n)
{
  const guint8 *flags = th_unit_table_mouth_flags (table);
  ThPhoneme target = targets[params->n];

  if (!flags || n == 0)
    return n;
  /* a silence away from speech shows a mouth at rest, never a breath or the
   * last word's lips recorded in some silence; a /p b m/ closes the lips */
  if (deep_silence (params, targets))
    return keep_flagged (table, params, v, targets, predicted, flags, TH_UNIT_AT_REST, TRUE, room,
                         out, n);
  if (target == TH_PH_P || target == TH_PH_B || target == TH_PH_M)
    return keep_flagged (table, params, v, targets, predicted, flags, TH_UNIT_CLOSED, FALSE, room,
                         out, n);
  return n;
}

void
th_candidate_selector_set_mouth_rule (ThCandidateSelector *s, gboolean apply)
{
  g_return_if_fail (s != NULL);
  s->no_mouth_rule = !apply;
}

guint
th_candidate_selector_select (ThCandidateSelector *s, const guint8 *targets,
                              const float *predicted, const ThColumn *prev, ThCandidate *out)
{
  guint n;

  g_return_val_if_fail (predicted != NULL || s->traj == NULL, 0);
  n = select_viseme (s, targets, predicted, prev, out);
  if (s->no_mouth_rule)
    return n;
  return th_candidates_keep_mouth (s->table, s->params, s->v, targets, s->traj ? predicted : NULL,
                                   s->capacity, out, n);
}

/* ---- continuations and ranking ------------------------------------------- */

guint
th_candidates_add_continuations (const ThUnitTable *table, const ThCostParams *params,
                                 const float *v, const guint8 *targets, const float *predicted,
                                 ThViseme vis, const ThColumn *prev, guint k, guint8 *marked,
                                 ThContinuation *work, ThCandidate *out, guint n)
{
  const ThTrajectory *traj = predicted ? th_unit_table_trajectory (table) : NULL;
  guint m = 0;

  /* No two candidates share a successor, so the set is that of the first K
   * qualifying ones in rank order: collect, then sort only those. */
  for (guint i = 0; i < prev->n; i++) {
    gint64 next;
    if (!isfinite (prev->acc[i]))
      continue;
    next = th_unit_table_successor (table, prev->cand[i].unit);
    if (next < 0 || marked[next] || th_unit_table_unit (table, next)->viseme != vis)
      continue;
    work[m++] = (ThContinuation) { prev->acc[i], i, (guint32) next };
  }
  sort_continuations (work, m);
  m = MIN (m, k);
  for (guint c = 0; c < m; c++) {
    guint32 u = work[c].next;
    marked[u] = 1;
    out[n++] = scored_unit (table, params, v, targets, traj, predicted, u);
  }
  return n;
}

static inline gboolean
index_less (const ThColumn *col, guint32 a, guint32 b)
{
  return col->acc[a] < col->acc[b] || (col->acc[a] == col->acc[b] && a < b);
}

static void
sift_down (ThColumn *col, guint i)
{
  guint32 *h = col->heap;
  for (;;) {
    guint l = 2 * i + 1, best = i;
    if (l < col->heap_n && index_less (col, h[l], h[best]))
      best = l;
    if (l + 1 < col->heap_n && index_less (col, h[l + 1], h[best]))
      best = l + 1;
    if (best == i)
      return;
    {
      guint32 t = h[i];
      h[i] = h[best];
      h[best] = t;
    }
    i = best;
  }
}

void
th_column_rank (ThColumn *col)
{
  guint m = 0;

  for (guint i = 0; i < col->n; i++)
    if (isfinite (col->acc[i]))
      col->heap[m++] = i;
  col->n_ranked = col->heap_n = m;
  col->n_sorted = 0;
  for (guint i = m / 2; i-- > 0;)
    sift_down (col, i);
}

void
th_column_extend (ThColumn *col, guint want)
{
  while (col->n_sorted < want && col->heap_n > 0) {
    col->order[col->n_sorted++] = col->heap[0];
    col->heap[0] = col->heap[--col->heap_n];
    sift_down (col, 0);
  }
}

void
th_column_fix (ThColumn *col, guint32 j)
{
  for (guint i = 0; i < col->n; i++)
    if (i != j)
      col->acc[i] = INFINITY;
  col->order[0] = j;
  col->n_ranked = col->n_sorted = 1;
  col->heap_n = 0;
}
