/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-search.c: incremental Viterbi with fixed lag and early emission. */
#include "th-search.h"
#include "th-trajectory.h"

#include <math.h>
#include <string.h>

/* forced_choice's temperature, in units of the skip-cost weight wcc * wccg
 * (measured: 0.2 .. 0.3 best on random tables and GRID, 1 too soft) */
#define TH_SEARCH_DECISION_TEMPERATURE 0.25

struct _ThSearch {
  ThUnitTable *table;
  ThCostParams params;
  guint k, lag, max;
  /* frames beyond a frame its scoring reads: n, or the predictor's reach when the
   * trajectory term is on */
  guint reach;
  const ThTrajectory *traj;
  ThStepScratch *scratch;
  ThCandidateSelector *selector;
  gint32 *ancestors, *next; /* [max] convergence tracing */
  guint8 *seen;             /* [max] */
  double *vote;             /* [max] forced_choice */

  /* the utterance */
  GByteArray *targets;      /* target phonemes from frame target_base on */
  guint64 target_base;
  guint64 pushed;           /* targets pushed */
  guint64 scored;           /* columns computed */
  guint64 decided;          /* frames decided */
  gboolean finishing;
  GPtrArray *columns;       /* ThColumn * for frames column_base .. scored-1 */
  guint64 column_base;
  GPtrArray *pool;          /* spare columns */
  gint64 last_unit;         /* decided unit of frame decided-1, -1 at the start */

  GArray *decisions;        /* ThDecision not yet popped, from decisions_head */
  guint decisions_head;
};

static ThColumn *
column_new (guint max)
{
  ThColumn *c = g_new0 (ThColumn, 1);
  c->cand = g_new (ThCandidate, max);
  c->acc = g_new (double, max);
  c->back = g_new (gint32, max);
  c->order = g_new (guint32, max);
  c->heap = g_new (guint32, max);
  return c;
}

static void
column_free (gpointer p)
{
  ThColumn *c = p;
  g_free (c->cand);
  g_free (c->acc);
  g_free (c->back);
  g_free (c->order);
  g_free (c->heap);
  g_free (c);
}

static ThColumn *
column_at (ThSearch *s, guint64 frame)
{
  g_assert (frame >= s->column_base && frame - s->column_base < s->columns->len);
  return g_ptr_array_index (s->columns, frame - s->column_base);
}

ThSearch *
th_search_new (const ThUnitTable *table, const ThCostParams *params, guint k, guint lag,
               GError **error)
{
  ThSearch *s;
  ThCostParams resolved = *params;

  g_return_val_if_fail (table != NULL && params != NULL, NULL);

  th_cost_params_resolve (&resolved, table);
  if (!th_cost_params_validate (&resolved, table, error))
    return NULL;
  s = g_new0 (ThSearch, 1);
  s->table = th_unit_table_ref ((ThUnitTable *) table);
  s->params = resolved;
  s->k = k;
  s->lag = lag;
  s->selector = th_candidate_selector_new (s->table, &s->params, k);
  s->max = th_candidate_selector_capacity (s->selector);
  s->traj = th_candidate_selector_trajectory (s->selector);
  s->reach = s->traj ? MAX (s->params.n, TH_TRAJECTORY_REACH) : s->params.n;
  if (s->max == 0) {
    g_set_error_literal (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_NO_UNITS,
                         "The unit table has no units to choose from");
    th_candidate_selector_free (s->selector);
    th_unit_table_unref (s->table);
    g_free (s);
    return NULL;
  }
  s->scratch = th_step_scratch_new (table, s->max);
  s->ancestors = g_new (gint32, s->max);
  s->next = g_new (gint32, s->max);
  s->seen = g_new0 (guint8, s->max);
  s->vote = g_new (double, s->max);
  s->targets = g_byte_array_new ();
  s->columns = g_ptr_array_new_with_free_func (column_free);
  s->pool = g_ptr_array_new_with_free_func (column_free);
  s->decisions = g_array_new (FALSE, FALSE, sizeof (ThDecision));
  s->last_unit = -1;
  return s;
}

void
th_search_free (ThSearch *s)
{
  if (!s)
    return;
  th_unit_table_unref (s->table);
  th_step_scratch_free (s->scratch);
  th_candidate_selector_free (s->selector);
  g_free (s->ancestors);
  g_free (s->next);
  g_free (s->seen);
  g_free (s->vote);
  g_byte_array_unref (s->targets);
  g_ptr_array_unref (s->columns);
  g_ptr_array_unref (s->pool);
  g_array_unref (s->decisions);
  g_free (s);
}

static void
recycle_columns_before (ThSearch *s, guint64 frame)
{
  while (s->column_base < frame && s->columns->len > 0) {
    g_ptr_array_add (s->pool, g_ptr_array_steal_index (s->columns, 0));
    s->column_base++;
  }
}

/* Forgets the utterance but keeps the decisions not yet popped. */
static void
start_utterance (ThSearch *s)
{
  recycle_columns_before (s, G_MAXUINT64);
  g_byte_array_set_size (s->targets, 0);
  s->target_base = s->pushed = s->scored = s->decided = 0;
  s->column_base = 0;
  s->finishing = FALSE;
  s->last_unit = -1;
}

void
th_search_reset (ThSearch *s)
{
  g_return_if_fail (s != NULL);
  start_utterance (s);
  g_array_set_size (s->decisions, 0);
  s->decisions_head = 0;
}

guint
th_search_latency_frames (const ThSearch *s)
{
  return s->lag + s->reach;
}

guint64
th_search_pending (const ThSearch *s)
{
  return s->pushed - s->decided;
}

static guint8
target_at (ThSearch *s, gint64 frame)
{
  if (frame < 0 || (guint64) frame >= s->pushed)
    return TH_PH_SIL;
  g_assert ((guint64) frame >= s->target_base);
  return s->targets->data[frame - s->target_base];
}

/* Frame F of the utterance becomes decision index J of its column. */
static void
decide (ThSearch *s, guint64 f, gint32 j)
{
  ThColumn *col = column_at (s, f);
  ThDecision d = { .frame = f, .unit = col->cand[j].unit, .tc = col->cand[j].tc };

  if (s->last_unit >= 0) {
    d.vc = th_visual_cost (&s->params, s->table, th_unit_table_features (s->table, d.unit),
                           th_unit_table_join_features (s->table, s->last_unit));
    d.sc = th_skip_cost (&s->params, th_unit_table_unit (s->table, d.unit),
                         th_unit_table_unit (s->table, s->last_unit));
  }
  g_array_append_val (s->decisions, d);
  s->last_unit = d.unit;
  s->decided = f + 1;

  /* fixed from now on: the only way through frame f */
  th_column_fix (col, j);
  recycle_columns_before (s, f);
}

/* Index in the column of frame TO on the best path ending at index J of FROM. */
static gint32
trace (ThSearch *s, guint64 from, gint32 j, guint64 to)
{
  for (guint64 f = from; f > to; f--)
    j = column_at (s, f)->back[j];
  return j;
}

static gint32
best_index (const ThColumn *col)
{
  return col->n_ranked > 0 ? (gint32) th_column_ranked (col, 0) : 0;
}

/* The latest undecided frame on which every surviving path ending at frame LAST
 * agrees, with the index there in *INDEX; -1 when they agree on none. */
static gint64
converged_frame (ThSearch *s, guint64 last, gint32 *index)
{
  ThColumn *col = column_at (s, last);
  guint m = 0;

  for (guint i = 0; i < col->n; i++)
    if (isfinite (col->acc[i]))
      s->ancestors[m++] = i;
  for (guint64 f = last; m > 0; f--) {
    if (m == 1) {
      *index = s->ancestors[0];
      return f;
    }
    if (f == s->decided)
      break;
    /* step back one column, without duplicates */
    {
      ThColumn *c = column_at (s, f);
      guint m2 = 0;
      for (guint a = 0; a < m; a++) {
        gint32 b = c->back[s->ancestors[a]];
        if (!s->seen[b]) {
          s->seen[b] = 1;
          s->next[m2++] = b;
        }
      }
      for (guint a = 0; a < m2; a++)
        s->seen[s->next[a]] = 0;
      memcpy (s->ancestors, s->next, m2 * sizeof (gint32));
      m = m2;
    }
  }
  return -1;
}

static void
score_next (ThSearch *s)
{
  guint64 f = s->scored;
  guint8 window[TH_CONTEXT_LEN];
  ThColumn *col = s->pool->len > 0 ? g_ptr_array_steal_index_fast (s->pool, s->pool->len - 1)
                                   : column_new (s->max);
  ThColumn *prev;
  float predicted[TH_TRAJECTORY_MAX_PARAMS];

  for (gint64 t = -(gint64) s->params.n; t <= (gint64) s->params.n; t++)
    window[t + s->params.n] = target_at (s, (gint64) f + t);
  if (s->traj) {
    guint8 tw[TH_TRAJECTORY_WINDOW];
    for (gint64 t = -TH_TRAJECTORY_REACH; t <= TH_TRAJECTORY_REACH; t++)
      tw[t + TH_TRAJECTORY_REACH] = target_at (s, (gint64) f + t);
    th_trajectory_predict_window (s->traj, tw, predicted);
  }
  if (s->columns->len == 0)
    s->column_base = f;
  prev = f > s->column_base ? column_at (s, f - 1) : NULL;
  col->n = th_candidate_selector_select (s->selector, window, s->traj ? predicted : NULL, prev,
                                         col->cand);
  g_ptr_array_add (s->columns, col);
  th_viterbi_step (s->table, &s->params, prev, col, s->scratch);
  s->scored = f + 1;
}

/* The index at frame F for a forced decision at LAST. Not the unit under the
 * single best partial path: the one that the surviving partial paths favour
 * together, each weighted by exp (-(acc - best) / T) (the most probable unit of
 * the frame rather than of the best path). Where the best path leads by a hair,
 * a unit that many nearly as good paths share is the safer commitment: it costs
 * fewer jumps later (th-bench: the gap to batch at L = 8 falls from 2.7% to
 * about 2.3% on random tables, from 6.0% to 4.7% on GRID). T is a quarter of the
 * skip-cost scale wcc * wccg; T = 0 is the best path's unit. */
static gint32
forced_choice (ThSearch *s, guint64 last, guint64 f)
{
  ThColumn *col = column_at (s, last), *cf = column_at (s, f);
  double temp = TH_SEARCH_DECISION_TEMPERATURE * s->params.wcc * s->params.wccg, best;
  gint32 choice = -1;

  if (col->n_ranked == 0 || !(temp > 0.0))
    return trace (s, last, best_index (col), f);
  best = col->acc[th_column_ranked (col, 0)];
  for (guint i = 0; i < cf->n; i++)
    s->vote[i] = 0.0;
  for (guint i = 0; i < col->n; i++)
    if (isfinite (col->acc[i]))
      s->vote[trace (s, last, i, f)] += exp (-(col->acc[i] - best) / temp);
  /* ties (and underflow to 0 far behind the best) go to the lower index */
  for (guint i = 0; i < cf->n; i++)
    if (s->vote[i] > 0.0 && (choice < 0 || s->vote[i] > s->vote[choice]))
      choice = i;
  return choice >= 0 ? choice : trace (s, last, best_index (col), f);
}

/* Decides what the lag allows after frame LAST has been scored. */
static void
decide_ready (ThSearch *s, guint64 last)
{
  gint32 j;
  gint64 agreed = converged_frame (s, last, &j);

  if (agreed >= 0) {
    guint64 upto = agreed;
    for (guint64 f = s->decided; f <= upto; f++)
      decide (s, f, trace (s, upto, j, f));
  }
  while (s->decided <= last && last - s->decided >= s->lag) {
    guint64 f = s->decided;
    gint32 jf = forced_choice (s, last, f);
    gint32 agree_j;
    decide (s, f, jf);
    /* Paths that avoided the decided unit are gone: recompute the columns after
     * it, unless every survivor agrees on a later frame (and so went through it,
     * as the best path did). */
    if (f < last && converged_frame (s, last, &agree_j) < 0)
      for (guint64 g = f + 1; g <= last; g++)
        th_viterbi_step (s->table, &s->params, column_at (s, g - 1), column_at (s, g), s->scratch);
  }
}

static void
trim_targets (ThSearch *s)
{
  guint64 keep_from = s->scored > s->reach + 1 ? s->scored - s->reach - 1 : 0;
  if (keep_from > s->target_base + 4096) {
    g_byte_array_remove_range (s->targets, 0, keep_from - s->target_base);
    s->target_base = keep_from;
  }
}

void
th_search_push (ThSearch *s, ThPhoneme target)
{
  guint8 t = target < TH_N_PHONEMES ? target : TH_PH_SIL;

  g_return_if_fail (s != NULL);
  if (s->finishing)
    start_utterance (s);
  g_byte_array_append (s->targets, &t, 1);
  s->pushed++;
  /* frame f's target window reaches f + reach */
  while (s->scored + s->reach < s->pushed) {
    score_next (s);
    decide_ready (s, s->scored - 1);
  }
  trim_targets (s);
}

void
th_search_finish (ThSearch *s)
{
  g_return_if_fail (s != NULL);
  if (s->finishing)
    return;
  s->finishing = TRUE;
  while (s->scored < s->pushed)
    score_next (s);
  if (s->decided < s->scored) {
    guint64 last = s->scored - 1, upto = last;
    gint32 j = best_index (column_at (s, last));
    for (guint64 f = s->decided; f <= upto; f++)
      decide (s, f, trace (s, last, j, f));
  }
}

gboolean
th_search_pop (ThSearch *s, ThDecision *decision)
{
  g_return_val_if_fail (s != NULL && decision != NULL, FALSE);
  if (s->decisions_head >= s->decisions->len)
    return FALSE;
  *decision = g_array_index (s->decisions, ThDecision, s->decisions_head++);
  if (s->decisions_head == s->decisions->len) {
    g_array_set_size (s->decisions, 0);
    s->decisions_head = 0;
  }
  return TRUE;
}

ThPath *
th_search_run (const ThUnitTable *table, const ThCostParams *params, const guint8 *targets,
               guint n_frames, guint k, guint lag, GError **error)
{
  g_autoptr (ThSearch) s = th_search_new (table, params, k, lag, error);
  ThPath *path;
  ThDecision d;
  guint got = 0;

  if (!s)
    return NULL;
  path = th_path_new (n_frames);
  for (guint i = 0; i < n_frames; i++) {
    th_search_push (s, targets[i]);
    while (th_search_pop (s, &d))
      path->units[got++] = d.unit;
  }
  th_search_finish (s);
  while (th_search_pop (s, &d))
    path->units[got++] = d.unit;
  g_assert (got == n_frames);
  th_path_score (path, table, &s->params, targets);
  return path;
}
