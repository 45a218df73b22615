/* th-candidates.c: candidate lists by viseme, pruned by target cost. */
#include "th-candidates.h"

#include <string.h>

struct _ThCandidateSelector {
  const ThUnitTable *table;
  const ThCostParams *params;
  guint k;
  guint capacity;
  ThCandidate *work;  /* every unit of the largest viseme */
  guint8 *marked;     /* [units] already a candidate of the frame being built */
  float v[TH_CONTEXT_LEN]; /* normalised context weights of eq. (1) */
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
  s->work = g_new (ThCandidate, MAX (most, 1));
  s->marked = g_new0 (guint8, MAX (th_unit_table_size (table), 1));
  th_target_weights (params, s->v);
  return s;
}

void
th_candidate_selector_free (ThCandidateSelector *s)
{
  if (!s)
    return;
  g_free (s->work);
  g_free (s->marked);
  g_free (s);
}

guint
th_candidate_selector_capacity (const ThCandidateSelector *s)
{
  return s->capacity;
}

static inline gboolean
candidate_less (const ThCandidate *x, const ThCandidate *y)
{
  return x->tc < y->tc || (x->tc == y->tc && x->unit < y->unit);
}

static void
swap_candidates (ThCandidate *a, ThCandidate *b)
{
  ThCandidate t = *a;
  *a = *b;
  *b = t;
}

/* Moves the K smallest (by candidate_less, a total order) to the front:
 * quickselect with Lomuto partitions, O(n) on average. */
static void
select_smallest (ThCandidate *c, guint n, guint k)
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

static float
tc_of (ThCandidateSelector *s, const guint8 *targets, guint32 unit)
{
  return th_target_cost_weighted (s->params, s->v, targets, th_unit_table_unit (s->table, unit));
}

guint
th_candidate_selector_select (ThCandidateSelector *s, const guint8 *targets,
                              const ThColumn *prev, ThCandidate *out)
{
  ThViseme vis = th_candidates_viseme (s->table, th_phoneme_viseme (targets[s->params->n]));
  const guint32 *units;
  guint n, added = 0;

  if (vis == TH_N_VISEMES)
    return 0;
  units = th_unit_table_viseme_units (s->table, vis, &n);
  if (s->k == 0 || n <= s->k) {
    /* every unit of the viseme: continuations are among them */
    for (guint i = 0; i < n; i++)
      out[i] = (ThCandidate) { units[i], tc_of (s, targets, units[i]) };
    return n;
  }

  for (guint i = 0; i < n; i++)
    s->work[i] = (ThCandidate) { units[i], tc_of (s, targets, units[i]) };
  select_smallest (s->work, n, s->k);
  n = s->k;
  memcpy (out, s->work, n * sizeof (ThCandidate));
  for (guint i = 0; i < n; i++)
    s->marked[out[i].unit] = 1;

  /* the continuations of the best partial paths */
  for (guint r = 0; prev && r < prev->n_ranked && added < s->k; r++) {
    gint64 next = th_unit_table_successor (s->table, prev->cand[prev->order[r]].unit);
    if (next < 0 || s->marked[next] || th_unit_table_unit (s->table, next)->viseme != vis)
      continue;
    s->marked[next] = 1;
    out[n++] = (ThCandidate) { next, tc_of (s, targets, next) };
    added++;
  }
  for (guint i = 0; i < n; i++)
    s->marked[out[i].unit] = 0;
  return n;
}
