/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units-private.h: the unit table's layout, for the search's inner loops in
 * lib/ only (the public API keeps the table opaque). */
#pragma once

#include "th-units.h"

struct _ThUnitTable {
  gint ref_count;
  guint n_groups;
  guint group_offset[TH_MAX_FEATURE_GROUPS + 1];
  guint dim;
  GArray *units;      /* ThUnit */
  GArray *features;   /* float, dim per unit */
  gboolean finished;
  GArray *by_viseme[TH_N_VISEMES]; /* guint32 unit indices */
  ThTrajectory *trajectory;  /* the visual-parameter predictor, or NULL */
  guint8 *mouth_flags;       /* per unit: TH_UNIT_AT_REST | TH_UNIT_CLOSED, or NULL */
};

/* Unchecked accessors: U must be a valid index. */
static inline const ThUnit *
th_unit_table_unit_fast (const ThUnitTable *table, guint u)
{
  return &((const ThUnit *) table->units->data)[u];
}

static inline const float *
th_unit_table_features_fast (const ThUnitTable *table, guint u)
{
  return &((const float *) table->features->data)[(gsize) u * table->dim];
}

/* th_unit_table_successor: the unit recorded right after U, or -1. */
static inline gint64
th_unit_table_successor_fast (const ThUnitTable *table, guint u)
{
  const ThUnit *units = (const ThUnit *) table->units->data;
  if (u + 1 < table->units->len && units[u + 1].sequence == units[u].sequence
      && units[u + 1].frame == units[u].frame + 1)
    return u + 1;
  return -1;
}

/* The features a join from U is measured against (th_unit_table_join_features):
 * those of the frame recorded after U, or U's own at the end of its recording. */
static inline const float *
th_unit_table_join_features_fast (const ThUnitTable *table, guint u)
{
  gint64 next = th_unit_table_successor_fast (table, u);
  return th_unit_table_features_fast (table, next >= 0 ? (guint) next : u);
}
