/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-candidates-index.h: the units of each viseme grouped by their recorded
 * context, the 2n+1 phonemes that eq. (1) compares with the targets.
 *
 * Why: units with the same context have the same target cost, and a viseme of
 * thousands of units has only a few hundred contexts (random 100k-unit tables:
 * 140-660 per viseme, about 20 units each), so candidate selection scores each
 * context once and ranks contexts instead of units. */
#pragma once

#include "th-units.h"

G_BEGIN_DECLS

/* The contexts of one viseme. */
typedef struct {
  guint n_contexts;
  const guint8 *keys;    /* [n_contexts * (2n+1)] phonemes of frames -n .. n */
  const guint32 *start;  /* [n_contexts + 1] context c owns units[start[c] .. start[c+1]) */
  const guint32 *units;  /* grouped by context, increasing within a group */
  /* [units of th_unit_table_viseme_units] the context of its i-th unit */
  const guint32 *context_of;
} ThContextGroups;

typedef struct _ThContextIndex ThContextIndex;

/* Groups TABLE's selectable units (th_unit_table_viseme_units) by their
 * contexts of N frames each side (N <= TH_MAX_CONTEXT). */
ThContextIndex *th_context_index_new (const ThUnitTable *table, guint n);
void th_context_index_free (ThContextIndex *index);

const ThContextGroups *th_context_index_viseme (const ThContextIndex *index, ThViseme vis);
/* The context of unit U within its viseme's groups; G_MAXUINT32 for a unit that
 * no viseme offers (th_unit_table_viseme_units). */
guint32 th_context_index_unit_context (const ThContextIndex *index, guint32 u);

G_END_DECLS
