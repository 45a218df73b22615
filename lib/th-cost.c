/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-cost.c: eqs. (1)-(4) of the paper. */
#include "th-cost.h"

#include <math.h>

#include "th-search-error.h"

void
th_cost_params_init (ThCostParams *params)
{
  *params = (ThCostParams) {
    .n = TH_COST_DEFAULT_N,
    .beta1 = TH_COST_DEFAULT_BETA1,
    .beta2 = TH_COST_DEFAULT_BETA2,
    .p = TH_COST_DEFAULT_P,
    .wtc = TH_COST_DEFAULT_WTC,
    .wcc = TH_COST_DEFAULT_WEIGHT,
    .wccf = TH_COST_DEFAULT_WEIGHT,
    .wccg = TH_COST_DEFAULT_WEIGHT,
    .wtraj = TH_COST_DEFAULT_WTRAJ,
    .n_groups = 0,
  };
}

void
th_cost_params_resolve (ThCostParams *params, const ThUnitTable *table)
{
  if (params->n_groups == 0 || params->n_groups != th_unit_table_n_groups (table)) {
    params->n_groups = th_unit_table_n_groups (table);
    th_unit_table_discrimination_weights (table, params->k);
  }
}

gboolean
th_cost_params_validate (const ThCostParams *params, const ThUnitTable *table,
                         GError **error)
{
  const char *bad = NULL;

  if (params->n > TH_MAX_CONTEXT)
    bad = "context length n exceeds TH_MAX_CONTEXT (8)";
  else if (!(params->beta1 <= 0.f) || !isfinite (params->beta1))
    bad = "beta1 must be a finite value <= 0";
  else if (!(params->beta2 >= 0.f) || !isfinite (params->beta2) || params->beta2 * params->p > 60.f)
    bad = "beta2 must be finite, >= 0, and beta2 * p at most 60";
  else if (params->p < 2 || params->p > TH_MAX_SKIP)
    bad = "p must lie in 2 .. 64";
  else if (!(params->wtc >= 0.f && params->wcc >= 0.f && params->wccf >= 0.f && params->wccg >= 0.f)
           || !isfinite (params->wtc + params->wcc + params->wccf + params->wccg))
    bad = "the weights wtc, wcc, wccf, wccg must be finite and >= 0";
  else if (!(params->wtraj >= 0.f) || !isfinite (params->wtraj))
    bad = "the trajectory weight wtraj must be finite and >= 0";
  else if (table && params->wtraj > 0.f && th_unit_table_trajectory (table) == NULL)
    bad = "the trajectory weight wtraj is > 0 but the unit table has no trajectory predictor "
          "(set wtraj to 0, or use a speaker database)";
  else if (table && params->n_groups != th_unit_table_n_groups (table))
    bad = "the number of feature weights k differs from the table's feature groups";
  if (bad) {
    g_set_error (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS, "Invalid cost parameters: %s", bad);
    return FALSE;
  }
  for (guint g = 0; g < params->n_groups; g++) {
    if (!(params->k[g] >= 0.f) || !isfinite (params->k[g])) {
      g_set_error (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_PARAMS,
                   "Invalid cost parameters: k[%u] must be finite and >= 0", g);
      return FALSE;
    }
  }
  return TRUE;
}

void
th_target_weights (const ThCostParams *params, float *v)
{
  int n = params->n;
  float wsum = 0.f;

  for (int t = -n; t <= n; t++)
    wsum += v[t + n] = expf (params->beta1 * abs (t));
  for (int t = -n; t <= n; t++)
    v[t + n] /= wsum;
}

float
th_target_cost (const ThCostParams *params, const guint8 *targets, const ThUnit *unit)
{
  float v[TH_CONTEXT_LEN];
  th_target_weights (params, v);
  return th_target_cost_weighted (params, v, targets, unit);
}

float
th_visual_cost (const ThCostParams *params, const ThUnitTable *table,
                const float *u1, const float *u2)
{
  float f = 0.f;
  guint n_groups = th_unit_table_n_groups (table);

  for (guint g = 0; g < n_groups; g++) {
    guint off = th_unit_table_group_offset (table, g);
    guint size = th_unit_table_group_size (table, g);
    float d2 = 0.f;
    for (guint d = off; d < off + size; d++) {
      float e = u1[d] - u2[d];
      d2 += e * e;
    }
    f += params->k[g] * sqrtf (d2);
  }
  return f;
}

float
th_skip_cost (const ThCostParams *params, const ThUnit *u1, const ThUnit *u2)
{
  gint64 step;
  guint i;

  if (u1->sequence != u2->sequence)
    return expf (params->beta2 * params->p);
  step = (gint64) u1->frame - (gint64) u2->frame;
  if (step == 1)
    return 0.f;
  /* i as in eq. (4): repeating a frame is w_1, a jump of k frames w_k (a step
   * back of one is charged as w_2, see th-cost.h) */
  if (step == 0)
    i = 1;
  else if (step == -1)
    i = 2;
  else
    i = (guint) MIN ((guint64) ABS (step), (guint64) params->p);
  return expf (params->beta2 * i);
}

float
th_concat_cost (const ThCostParams *params, const ThUnitTable *table, guint u1, guint u2)
{
  return params->wccf * th_visual_cost (params, table, th_unit_table_features (table, u1),
                                        th_unit_table_join_features (table, u2))
         + params->wccg * th_skip_cost (params, th_unit_table_unit (table, u1),
                                        th_unit_table_unit (table, u2));
}
