/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-viterbi.c: the column step and the batch search. */
#include "th-viterbi.h"
#include "th-units-private.h"
#include "th-trajectory.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

G_DEFINE_QUARK (th-search-error-quark, th_search_error)

ThPath *
th_path_new (guint n_frames)
{
  ThPath *path = g_new0 (ThPath, 1);
  path->n_frames = n_frames;
  path->units = g_new0 (guint32, MAX (n_frames, 1));
  path->tc = g_new0 (float, MAX (n_frames, 1));
  path->vc = g_new0 (float, MAX (n_frames, 1));
  path->sc = g_new0 (float, MAX (n_frames, 1));
  path->tj = g_new0 (float, MAX (n_frames, 1));
  return path;
}

void
th_path_free (ThPath *path)
{
  if (!path)
    return;
  g_free (path->units);
  g_free (path->tc);
  g_free (path->vc);
  g_free (path->sc);
  g_free (path->tj);
  g_free (path);
}

void
th_target_window (const guint8 *targets, guint64 n_frames, guint64 i, guint n, guint8 *window)
{
  for (gint64 t = -(gint64) n; t <= (gint64) n; t++) {
    gint64 f = (gint64) i + t;
    window[t + n] = f >= 0 && (guint64) f < n_frames ? targets[f] : TH_PH_SIL;
  }
}

void
th_path_score (ThPath *path, const ThUnitTable *table, const ThCostParams *params,
               const guint8 *targets)
{
  const ThTrajectory *traj = th_unit_table_trajectory (table);
  g_autofree float *predicted = NULL;
  guint8 window[TH_CONTEXT_LEN];

  if (traj) {
    predicted = g_new (float, (gsize) MAX (path->n_frames, 1) * th_trajectory_n_params (traj));
    th_trajectory_predict (traj, targets, path->n_frames, predicted);
  }
  path->c1 = path->c2 = path->c3 = path->c4 = 0.0;
  for (guint i = 0; i < path->n_frames; i++) {
    path->tj[i] = traj ? th_trajectory_distance (
                             traj, predicted + (gsize) i * th_trajectory_n_params (traj), path->units[i])
                       : 0.f;
    th_target_window (targets, path->n_frames, i, params->n, window);
    path->tc[i] = th_target_cost (params, window, th_unit_table_unit (table, path->units[i]));
    if (i > 0) {
      path->vc[i] = th_visual_cost (params, table, th_unit_table_features (table, path->units[i]),
                                    th_unit_table_join_features (table, path->units[i - 1]));
      path->sc[i] = th_skip_cost (params, th_unit_table_unit (table, path->units[i]),
                                  th_unit_table_unit (table, path->units[i - 1]));
    } else {
      path->vc[i] = path->sc[i] = 0.f;
    }
    path->c1 += path->tc[i];
    path->c2 += path->vc[i];
    path->c3 += path->sc[i];
    path->c4 += path->tj[i];
  }
  path->pc = params->wtc * path->c1 + params->wcc * params->wccf * path->c2
             + params->wcc * params->wccg * path->c3;
  if (params->wtraj > 0.f)
    path->pc += params->wtraj * path->c4;
}

/* ---- the step ------------------------------------------------------------ */

/* bits of padding on each side of the step's unit bitmap, so that a window of
 * near predecessors never reads outside it */
#define TH_STEP_PAD 64
/* ranks of the previous column whose features the step packs (th_viterbi_step
 * rarely tries more far predecessors than these: about three on average) */
#define TH_STEP_PACKED 16
/* candidates ahead whose data the step asks the cache for */
#define TH_STEP_PREFETCH 4

struct _ThStepScratch {
  gint32 *position;   /* [units] index of a unit in the previous column, or -1 */
  /* bit u + TH_STEP_PAD: unit u is a finite candidate of the previous column. One
   * load tells a candidate which of its near predecessors to try (usually none). */
  guint8 *in_prev;
  guint max;
  /* the table's feature layout, copied here so the hot loop inlines it */
  guint n_groups;
  guint group_offset[TH_MAX_FEATURE_GROUPS + 1];
  /* where the previous column's candidates were recorded, packed for the step's
   * skip costs (their ThUnit lie scattered over the table) */
  guint32 *prev_sequence; /* [max] */
  guint32 *prev_frame;    /* [max] */
  const float **prev_join; /* [max]: what a join from each is measured against
                            * (th_unit_table_join_features) */
  /* The features of the previous column's TH_STEP_PACKED best, transposed in
   * blocks of four (block b, dimension d: ranks 4b .. 4b+3 side by side): the far
   * predecessors are tried in rank order, and one block gives the visual costs
   * of four of them in the instructions of about two. */
  guint dim;
  float *packed;          /* [TH_STEP_PACKED * dim] */
  guint32 packed_index[TH_STEP_PACKED]; /* index in the column of rank r */
  guint n_packed;
};

ThStepScratch *
th_step_scratch_new (const ThUnitTable *table, guint max_candidates)
{
  ThStepScratch *s = g_new0 (ThStepScratch, 1);
  guint n_units = th_unit_table_size (table);
  s->max = MAX (max_candidates, 1);
  s->position = g_new (gint32, MAX (n_units, 1));
  for (guint u = 0; u < n_units; u++)
    s->position[u] = -1;
  s->in_prev = g_new0 (guint8, ((gsize) n_units + 2 * TH_STEP_PAD) / 8 + 8);
  s->n_groups = th_unit_table_n_groups (table);
  for (guint g = 0; g < s->n_groups; g++)
    s->group_offset[g] = th_unit_table_group_offset (table, g);
  s->group_offset[s->n_groups] = th_unit_table_dim (table);
  s->dim = th_unit_table_dim (table);
  s->packed = g_new0 (float, (gsize) TH_STEP_PACKED * MAX (s->dim, 1));
  s->prev_sequence = g_new (guint32, s->max);
  s->prev_frame = g_new (guint32, s->max);
  s->prev_join = g_new (const float *, s->max);
  return s;
}

void
th_step_scratch_free (ThStepScratch *scratch)
{
  if (!scratch)
    return;
  g_free (scratch->position);
  g_free (scratch->in_prev);
  g_free (scratch->packed);
  g_free (scratch->prev_sequence);
  g_free (scratch->prev_frame);
  g_free (scratch->prev_join);
  g_free (scratch);
}

typedef float v4sf __attribute__ ((vector_size (16)));

/* Eq. (3) with the layout in the scratch: the same sums as th_visual_cost, four
 * dimensions at a time (SSE2, part of every x86-64; other targets get the same
 * code through GCC's generic vectors). */
static inline float
visual_cost (const ThStepScratch *s, const float *k, const float *a, const float *b)
{
  float f = 0.f;
  for (guint g = 0; g < s->n_groups; g++) {
    guint d = s->group_offset[g], end = s->group_offset[g + 1];
    v4sf acc4 = { 0.f, 0.f, 0.f, 0.f };
    float d2;
    for (; d + 4 <= end; d += 4) {
      v4sf x, y, e;
      __builtin_memcpy (&x, a + d, sizeof x);
      __builtin_memcpy (&y, b + d, sizeof y);
      e = x - y;
      acc4 += e * e;
    }
    d2 = acc4[0] + acc4[1] + acc4[2] + acc4[3];
    for (; d < end; d++) {
      float e = a[d] - b[d];
      d2 += e * e;
    }
    f += k[g] * sqrtf (d2);
  }
  return f;
}

static inline v4sf
sqrt4 (v4sf x)
{
#if defined(__SSE__)
  return __builtin_ia32_sqrtps (x);
#else
  return (v4sf) { sqrtf (x[0]), sqrtf (x[1]), sqrtf (x[2]), sqrtf (x[3]) };
#endif
}

/* visual_cost of A against the four feature vectors of a packed block B: the
 * same operations in the same order per lane, so the same values to the bit. */
static inline v4sf
visual_cost_block (const ThStepScratch *s, const float *k, const float *a, const float *b)
{
  v4sf f = { 0.f, 0.f, 0.f, 0.f };
  for (guint g = 0; g < s->n_groups; g++) {
    guint d = s->group_offset[g], end = s->group_offset[g + 1];
    v4sf acc[4] = { { 0.f } }, d2;
    for (; d + 4 <= end; d += 4) {
      for (guint l = 0; l < 4; l++) {
        v4sf y, e;
        __builtin_memcpy (&y, b + (gsize) (d + l) * 4, sizeof y);
        e = a[d + l] - y;
        acc[l] += e * e;
      }
    }
    d2 = acc[0] + acc[1] + acc[2] + acc[3];
    for (; d < end; d++) {
      v4sf y, e;
      __builtin_memcpy (&y, b + (gsize) d * 4, sizeof y);
      e = a[d] - y;
      d2 += e * e;
    }
    f += k[g] * sqrt4 (d2);
  }
  return f;
}

/* Eq. (4) of unit UNIT after index I of the previous column (see th_skip_cost). */
static inline float
skip_weight (const ThCostParams *params, const ThStepScratch *s, const float *skip_w, guint32 i,
             const ThUnit *unit)
{
  gint64 step;
  if (s->prev_sequence[i] != unit->sequence)
    return skip_w[params->p];
  step = (gint64) unit->frame - (gint64) s->prev_frame[i];
  return step == 1 ? 0.f : skip_w[step == 0 ? 1 : step == -1 ? 2 : MIN ((guint64) ABS (step), params->p)];
}

/* Cost of reaching unit U (features FU) from index I of PREV, or INFINITY as soon
 * as it is clear that it cannot beat BEST (the skip cost is cheaper to get than
 * the visual cost, so it goes first). */
static inline double
transition (const ThUnitTable *table, const ThCostParams *params, const ThStepScratch *s,
            const float *skip_w, const ThColumn *prev, guint32 i, const ThUnit *unit,
            const float *fu, double best)
{
  double c = prev->acc[i] + (double) params->wcc * params->wccg * skip_weight (params, s, skip_w, i, unit);

  if (c >= best)
    return INFINITY;
  return c + (double) params->wcc * params->wccf
                 * visual_cost (s, params->k, fu, s->prev_join[i]);
}

void
th_viterbi_step (const ThUnitTable *table, const ThCostParams *params,
                 const ThColumn *prev, ThColumn *cur, ThStepScratch *s)
{
  const guint n_units = th_unit_table_size (table);
  const int near = (int) params->p - 1;
  /* a predecessor from another sentence, or p or more frames away, pays w_p */
  const double far_skip = (double) params->wcc * params->wccg * expf (params->beta2 * params->p);
  float skip_w[TH_MAX_SKIP + 1];

  g_assert (params->p <= TH_MAX_SKIP);
  for (guint i = 0; i <= params->p; i++)
    skip_w[i] = expf (params->beta2 * i);

  if (prev == NULL || prev->n_ranked == 0) {
    for (guint j = 0; j < cur->n; j++) {
      cur->acc[j] = (double) params->wtc * cur->cand[j].tc + (double) params->wtraj * cur->cand[j].tj;
      cur->back[j] = -1;
    }
    th_column_rank (cur);
    return;
  }

  for (guint i = 0; i < prev->n; i++) {
    guint32 pu = prev->cand[i].unit;
    const ThUnit *pred = th_unit_table_unit_fast (table, pu);
    s->position[pu] = i;
    s->prev_sequence[i] = pred->sequence;
    s->prev_frame[i] = pred->frame;
    s->prev_join[i] = th_unit_table_join_features_fast (table, pu);
    if (isfinite (prev->acc[i]))
      s->in_prev[(pu + TH_STEP_PAD) >> 3] |= 1u << ((pu + TH_STEP_PAD) & 7);
  }
  s->n_packed = MIN (prev->n_ranked, TH_STEP_PACKED);
  for (guint r = 0; r < s->n_packed; r++) {
    guint32 i = th_column_ranked (prev, r);
    const float *pf = s->prev_join[i];
    float *block = s->packed + (gsize) (r / 4) * s->dim * 4 + r % 4;
    s->packed_index[r] = i;
    for (guint d = 0; d < s->dim; d++)
      block[(gsize) d * 4] = pf[d];
  }

  for (guint j = 0; j < cur->n; j++) {
    guint32 u = cur->cand[j].unit;
    const float *fu = th_unit_table_features_fast (table, u);
    const ThUnit *unit = th_unit_table_unit_fast (table, u);
    double best = INFINITY;
    gint32 best_i = -1;

    /* a few candidates ahead: their features (with those of the unit recorded
     * before, the usual near predecessor) and records lie scattered over the
     * table, and at 100k units the table is far larger than the caches */
    if (j + TH_STEP_PREFETCH < cur->n) {
      guint32 a = cur->cand[j + TH_STEP_PREFETCH].unit;
      const float *fa = th_unit_table_features_fast (table, a);
      __builtin_prefetch (th_unit_table_unit_fast (table, a));
      __builtin_prefetch (fa);
      __builtin_prefetch (fa + s->dim - 1);
      if (a > 0)
        __builtin_prefetch (fa - s->dim);
    }

    /* Near predecessors (same sentence, fewer than p frames apart) exactly: units
     * are stored in recording order, so they are u-near .. u+near. The recorded
     * predecessor u-1 (skip cost 0) goes first: it usually wins, and then bounds
     * the rest. */
    if (2 * near + 1 <= 56) {
      /* the window u-near .. u+near of the bitmap: bit b is d = b - near */
      guint64 lo = (guint64) u + TH_STEP_PAD - near, window;
      memcpy (&window, s->in_prev + (lo >> 3), sizeof window);
      window = (GUINT64_FROM_LE (window) >> (lo & 7)) & ((G_GUINT64_CONSTANT (1) << (2 * near + 1)) - 1);
      if (window & (G_GUINT64_CONSTANT (1) << (near - 1))) {
        guint32 i = s->position[u - 1];
        best = transition (table, params, s, skip_w, prev, i, unit, fu, best);
        best_i = i;
        window &= ~(G_GUINT64_CONSTANT (1) << (near - 1));
      }
      while (window) {
        guint32 i = s->position[u + __builtin_ctzll (window) - near];
        double c = transition (table, params, s, skip_w, prev, i, unit, fu, best);
        window &= window - 1;
        if (c < best) {
          best = c;
          best_i = i;
        }
      }
    } else {
      for (int k = 0; k <= 2 * near; k++) {
        int d = k == 0 ? -1 : k - 1 - near + (k - 1 - near >= -1);
        gint64 pu = (gint64) u + d;
        gint32 i;
        double c;
        if (pu < 0 || pu >= n_units || (i = s->position[pu]) < 0 || !isfinite (prev->acc[i]))
          continue;
        c = transition (table, params, s, skip_w, prev, i, unit, fu, best);
        if (c < best) {
          best = c;
          best_i = i;
        }
      }
    }
    /* Far ones in order of their acc, until even w_p alone cannot beat the best:
     * the packed ranks four at a time, then the rest one by one. Every unit that
     * is not near is at least p frames away (frame numbers grow at least as fast
     * as the index) or in another sentence. */
    {
      guint r = 0;
      for (; r < s->n_packed; r += 4) {
        v4sf f4;
        if (prev->acc[s->packed_index[r]] + far_skip >= best)
          goto tried;
        f4 = visual_cost_block (s, params->k, fu, s->packed + (gsize) (r / 4) * s->dim * 4);
        for (guint l = 0; l < 4 && r + l < s->n_packed; l++) {
          guint32 i = s->packed_index[r + l];
          double c;
          if (prev->acc[i] + far_skip >= best)
            goto tried;
          if (ABS ((gint64) prev->cand[i].unit - (gint64) u) <= near)
            continue;
          c = prev->acc[i] + (double) params->wcc * params->wccg * skip_weight (params, s, skip_w, i, unit);
          if (c >= best)
            continue;
          c += (double) params->wcc * params->wccf * f4[l];
          if (c < best) {
            best = c;
            best_i = i;
          }
        }
      }
      for (; r < prev->n_ranked; r++) {
        guint32 i = th_column_ranked (prev, r);
        double c;
        if (prev->acc[i] + far_skip >= best)
          break;
        if (ABS ((gint64) prev->cand[i].unit - (gint64) u) <= near)
          continue;
        c = transition (table, params, s, skip_w, prev, i, unit, fu, best);
        if (c < best) {
          best = c;
          best_i = i;
        }
      }
    }
  tried:
    cur->acc[j] = (double) params->wtc * cur->cand[j].tc
                  + (double) params->wtraj * cur->cand[j].tj + best;
    cur->back[j] = best_i;
  }

  for (guint i = 0; i < prev->n; i++) {
    guint32 pu = prev->cand[i].unit;
    s->position[pu] = -1;
    s->in_prev[(pu + TH_STEP_PAD) >> 3] = 0;
  }
  th_column_rank (cur);
}

/* ---- batch --------------------------------------------------------------- */

ThPath *
th_viterbi_search (const ThUnitTable *table, const ThCostParams *params,
                   const guint8 *targets, guint n_frames, guint k, GError **error)
{
  ThCandidateSelector *selector;
  g_autofree ThColumn *cols = NULL;
  g_autofree ThCandidate *cand = NULL;
  g_autofree double *acc = NULL;
  g_autofree gint32 *back = NULL;
  g_autofree guint32 *order = NULL;
  g_autofree guint32 *heap = NULL;
  g_autofree guint32 *units = NULL;
  g_autofree float *predicted = NULL;
  const ThTrajectory *traj;
  ThStepScratch *scratch;
  guint8 window[TH_CONTEXT_LEN];
  ThPath *path;
  gint32 j = -1;
  guint max;

  g_return_val_if_fail (table != NULL && params != NULL, NULL);
  g_return_val_if_fail (targets != NULL || n_frames == 0, NULL);

  if (!th_cost_params_validate (params, table, error))
    return NULL;
  selector = th_candidate_selector_new (table, params, k);
  max = th_candidate_selector_capacity (selector);
  if (max == 0) {
    th_candidate_selector_free (selector);
    g_set_error_literal (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_NO_UNITS,
                         "The unit table has no units to choose from");
    return NULL;
  }
  path = th_path_new (n_frames);
  if (n_frames == 0) {
    th_candidate_selector_free (selector);
    return path;
  }

  traj = th_candidate_selector_trajectory (selector);
  if (traj) {
    predicted = g_new (float, (gsize) n_frames * th_trajectory_n_params (traj));
    th_trajectory_predict (traj, targets, n_frames, predicted);
  }

  /* The traceback needs only each frame's units and back pointers; the step
   * reads the previous column alone, so the rest (candidates, acc, ranking) lives
   * in two columns used in turn: the working set stays in the cache and a long
   * utterance touches 8 bytes per candidate and frame, not 32. */
  cols = g_new0 (ThColumn, 2);
  cand = g_new (ThCandidate, (gsize) 2 * max);
  acc = g_new (double, (gsize) 2 * max);
  order = g_new (guint32, (gsize) 2 * max);
  heap = g_new (guint32, (gsize) 2 * max);
  back = g_new (gint32, (gsize) n_frames * max);
  units = g_new (guint32, (gsize) n_frames * max);
  for (guint c = 0; c < 2; c++) {
    cols[c].cand = cand + (gsize) c * max;
    cols[c].acc = acc + (gsize) c * max;
    cols[c].order = order + (gsize) c * max;
    cols[c].heap = heap + (gsize) c * max;
  }
  scratch = th_step_scratch_new (table, max);
  for (guint i = 0; i < n_frames; i++) {
    ThColumn *col = &cols[i % 2];
    const ThColumn *prev = i > 0 ? &cols[(i + 1) % 2] : NULL;
    col->back = back + (gsize) i * max;
    th_target_window (targets, n_frames, i, params->n, window);
    col->n = th_candidate_selector_select (
        selector, window, traj ? predicted + (gsize) i * th_trajectory_n_params (traj) : NULL, prev,
        col->cand);
    th_viterbi_step (table, params, prev, col, scratch);
    for (guint c = 0; c < col->n; c++)
      units[(gsize) i * max + c] = col->cand[c].unit;
  }
  th_step_scratch_free (scratch);
  th_candidate_selector_free (selector);

  /* traceback from the best end */
  j = th_column_ranked (&cols[(n_frames - 1) % 2], 0);
  for (guint i = n_frames; i-- > 0;) {
    path->units[i] = units[(gsize) i * max + j];
    j = back[(gsize) i * max + j];
  }
  th_path_score (path, table, params, targets);
  return path;
}
