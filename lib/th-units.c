/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units.c: the unit table. */
#include "th-units.h"
#include "th-units-private.h"
#include "th-trajectory.h"

#include <math.h>
#include <string.h>

G_DEFINE_QUARK (th-units-error-quark, th_units_error)


ThUnitTable *
th_unit_table_new (guint n_groups, const guint *group_sizes)
{
  ThUnitTable *t;

  g_return_val_if_fail (n_groups <= TH_MAX_FEATURE_GROUPS, NULL);
  g_return_val_if_fail (n_groups == 0 || group_sizes != NULL, NULL);

  t = g_new0 (ThUnitTable, 1);
  t->ref_count = 1;
  t->n_groups = n_groups;
  for (guint g = 0; g < n_groups; g++)
    t->group_offset[g + 1] = t->group_offset[g] + group_sizes[g];
  t->dim = t->group_offset[n_groups];
  t->units = g_array_new (FALSE, FALSE, sizeof (ThUnit));
  t->features = g_array_new (FALSE, FALSE, sizeof (float));
  for (int v = 0; v < TH_N_VISEMES; v++)
    t->by_viseme[v] = g_array_new (FALSE, FALSE, sizeof (guint32));
  return t;
}

ThUnitTable *
th_unit_table_ref (ThUnitTable *table)
{
  g_return_val_if_fail (table != NULL, NULL);
  g_atomic_int_inc (&table->ref_count);
  return table;
}

void
th_unit_table_unref (ThUnitTable *table)
{
  if (table == NULL || !g_atomic_int_dec_and_test (&table->ref_count))
    return;
  g_array_unref (table->units);
  g_array_unref (table->features);
  for (int v = 0; v < TH_N_VISEMES; v++)
    g_array_unref (table->by_viseme[v]);
  if (table->trajectory)
    th_trajectory_unref (table->trajectory);
  g_free (table->mouth_flags);
  g_free (table);
}

gboolean
th_unit_table_add (ThUnitTable *table, guint32 sequence, guint32 frame,
                   ThPhoneme phoneme, const float *features, GError **error)
{
  ThUnit unit = { 0 };

  g_return_val_if_fail (table != NULL && !table->finished, FALSE);
  g_return_val_if_fail (features != NULL || table->dim == 0, FALSE);

  if (phoneme >= TH_N_PHONEMES) {
    g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_INVALID,
                 "Unit %u: phoneme %d out of range", table->units->len, phoneme);
    return FALSE;
  }
  if (table->units->len > 0) {
    const ThUnit *last = &g_array_index (table->units, ThUnit, table->units->len - 1);
    if (sequence < last->sequence || (sequence == last->sequence && frame <= last->frame)) {
      g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_INVALID,
                   "Unit %u (sequence %u, frame %u) is not after (sequence %u, frame %u)",
                   table->units->len, sequence, frame, last->sequence, last->frame);
      return FALSE;
    }
  }
  for (guint d = 0; d < table->dim; d++) {
    if (!isfinite (features[d])) {
      g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_INVALID,
                   "Unit %u: feature %u is not finite", table->units->len, d);
      return FALSE;
    }
  }
  unit.sequence = sequence;
  unit.frame = frame;
  unit.phoneme = phoneme;
  unit.viseme = th_phoneme_viseme (phoneme);
  g_array_append_val (table->units, unit);
  g_array_append_vals (table->features, features, table->dim);
  return TRUE;
}

gboolean
th_unit_table_finish (ThUnitTable *table, GError **error)
{
  ThUnit *units;
  guint n;

  g_return_val_if_fail (table != NULL && !table->finished, FALSE);

  n = table->units->len;
  if (n == 0) {
    g_set_error_literal (error, TH_UNITS_ERROR, TH_UNITS_ERROR_EMPTY, "The unit table is empty");
    return FALSE;
  }
  units = (ThUnit *) table->units->data;
  /* context from the neighbouring recorded frames: units are in recording order */
  for (guint u = 0; u < n; u++) {
    for (int t = -TH_MAX_CONTEXT; t <= TH_MAX_CONTEXT; t++) {
      gint64 v = (gint64) u + t;
      guint8 ph = TH_PH_SIL;
      if (v >= 0 && v < n && units[v].sequence == units[u].sequence)
        ph = units[v].phoneme;
      units[u].context[t + TH_MAX_CONTEXT] = ph;
    }
    g_array_append_val (table->by_viseme[units[u].viseme], u);
  }
  table->finished = TRUE;
  return TRUE;
}

guint
th_unit_table_size (const ThUnitTable *table)
{
  return table->units->len;
}

guint
th_unit_table_dim (const ThUnitTable *table)
{
  return table->dim;
}

guint
th_unit_table_n_groups (const ThUnitTable *table)
{
  return table->n_groups;
}

guint
th_unit_table_group_offset (const ThUnitTable *table, guint g)
{
  g_return_val_if_fail (g < table->n_groups, 0);
  return table->group_offset[g];
}

guint
th_unit_table_group_size (const ThUnitTable *table, guint g)
{
  g_return_val_if_fail (g < table->n_groups, 0);
  return table->group_offset[g + 1] - table->group_offset[g];
}

const ThUnit *
th_unit_table_unit (const ThUnitTable *table, guint u)
{
  g_return_val_if_fail (u < table->units->len, NULL);
  return &g_array_index (table->units, ThUnit, u);
}

const float *
th_unit_table_features (const ThUnitTable *table, guint u)
{
  g_return_val_if_fail (u < table->units->len, NULL);
  return &g_array_index (table->features, float, (gsize) u * table->dim);
}

const guint32 *
th_unit_table_viseme_units (const ThUnitTable *table, ThViseme vis, guint *n_units)
{
  g_return_val_if_fail (table->finished, NULL);
  g_return_val_if_fail (vis < TH_N_VISEMES, NULL);
  *n_units = table->by_viseme[vis]->len;
  return (const guint32 *) table->by_viseme[vis]->data;
}

gint64
th_unit_table_successor (const ThUnitTable *table, guint u)
{
  return th_unit_table_successor_fast (table, u);
}

const float *
th_unit_table_join_features (const ThUnitTable *table, guint u)
{
  g_return_val_if_fail (table && u < table->units->len, NULL);
  return th_unit_table_join_features_fast (table, u);
}

void
th_unit_table_discrimination_weights (const ThUnitTable *table, float *k)
{
  guint n = table->units->len, dim = table->dim;
  g_autofree double *mean = g_new0 (double, dim);
  g_autofree double *vis_mean = g_new0 (double, (gsize) TH_N_VISEMES * dim);
  g_autofree double *vis_within = g_new0 (double, (gsize) TH_N_VISEMES * dim);
  guint vis_count[TH_N_VISEMES] = { 0 };
  double ratio_sum = 0.0;
  double ratio[TH_MAX_FEATURE_GROUPS], total[TH_MAX_FEATURE_GROUPS];

  for (guint u = 0; u < n; u++) {
    const ThUnit *unit = th_unit_table_unit (table, u);
    const float *x = th_unit_table_features (table, u);
    vis_count[unit->viseme]++;
    for (guint d = 0; d < dim; d++) {
      mean[d] += x[d];
      vis_mean[unit->viseme * dim + d] += x[d];
    }
  }
  for (guint d = 0; d < dim; d++)
    mean[d] /= MAX (n, 1);
  for (int v = 0; v < TH_N_VISEMES; v++)
    for (guint d = 0; d < dim; d++)
      vis_mean[v * dim + d] /= MAX (vis_count[v], 1);
  for (guint u = 0; u < n; u++) {
    const ThUnit *unit = th_unit_table_unit (table, u);
    const float *x = th_unit_table_features (table, u);
    for (guint d = 0; d < dim; d++) {
      double e = x[d] - vis_mean[unit->viseme * dim + d];
      vis_within[unit->viseme * dim + d] += e * e;
    }
  }

  for (guint g = 0; g < table->n_groups; g++) {
    double between = 0.0, within = 0.0;
    for (guint d = table->group_offset[g]; d < table->group_offset[g + 1]; d++) {
      for (int v = 0; v < TH_N_VISEMES; v++) {
        double e = vis_mean[v * dim + d] - mean[d];
        between += vis_count[v] * e * e;
        within += vis_within[v * dim + d];
      }
    }
    between /= MAX (n, 1);
    within /= MAX (n, 1);
    total[g] = between + within;
    /* Fisher ratio; a constant group discriminates nothing */
    ratio[g] = within > 1e-12 ? between / within : (between > 1e-12 ? 1e3 : 0.0);
    ratio_sum += ratio[g];
  }
  /* Dividing by the group's spread makes the typical ||dU^g|| of every group
   * about sqrt(2), so k_g alone says how much the group counts; the sum
   * normalisation keeps f of random pairs near sqrt(2), the scale of TC. */
  for (guint g = 0; g < table->n_groups; g++) {
    if (ratio_sum <= 0.0 || total[g] <= 1e-12)
      k[g] = ratio_sum <= 0.0 && total[g] > 1e-12 ? 1.0 / table->n_groups / sqrt (total[g]) : 0.0f;
    else
      k[g] = ratio[g] / ratio_sum / sqrt (total[g]);
  }
}

void
th_unit_table_set_trajectory (ThUnitTable *table, ThTrajectory *trajectory)
{
  g_return_if_fail (table != NULL && table->finished && table->trajectory == NULL);
  g_return_if_fail (trajectory == NULL || th_trajectory_n_units (trajectory) == table->units->len);
  table->trajectory = trajectory ? th_trajectory_ref (trajectory) : NULL;
}

const ThTrajectory *
th_unit_table_trajectory (const ThUnitTable *table)
{
  return table->trajectory;
}

void
th_unit_table_set_mouth_flags (ThUnitTable *table, const guint8 *flags)
{
  gboolean any = FALSE;

  g_return_if_fail (table != NULL && table->finished && table->mouth_flags == NULL);
  for (guint u = 0; flags && u < table->units->len && !any; u++)
    any = flags[u] != 0;
  if (any)
    table->mouth_flags = g_memdup2 (flags, table->units->len);
}

const guint8 *
th_unit_table_mouth_flags (const ThUnitTable *table)
{
  return table->mouth_flags;
}
