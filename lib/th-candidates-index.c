/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-candidates-index.c: units grouped by viseme and context. */
#include "th-candidates-index.h"

#include <string.h>

typedef struct {
  guint8 *keys;
  guint32 *start, *units, *context_of;
  ThContextGroups view;
} Viseme;

struct _ThContextIndex {
  guint width;
  guint n_units;
  Viseme vis[TH_N_VISEMES];
  guint32 *unit_context; /* [n_units] */
};

static guint32
hash_key (const guint8 *key, guint width)
{
  guint32 h = 2166136261u; /* FNV-1a */
  for (guint t = 0; t < width; t++)
    h = (h ^ key[t]) * 16777619u;
  return h;
}

/* Context ids of the N units in UNITS, in order of first appearance, through an
 * open-addressing table (one pass: the index is rebuilt for every search). */
static void
group_viseme (Viseme *v, const ThUnitTable *table, const guint32 *units, guint n, guint n_ctx,
              guint width, guint32 *unit_context)
{
  guint cap = 16, n_contexts = 0;
  g_autofree guint32 *slots = NULL, *count = NULL;
  g_autofree guint8 *keys = g_new (guint8, (gsize) MAX (n, 1) * width);

  while (cap < 2 * n)
    cap *= 2;
  slots = g_new (guint32, cap);
  memset (slots, 0xff, cap * sizeof *slots);
  v->context_of = g_new (guint32, MAX (n, 1));
  for (guint i = 0; i < n; i++) {
    const guint8 *key = th_unit_table_unit (table, units[i])->context + TH_MAX_CONTEXT - n_ctx;
    guint32 h = hash_key (key, width) & (cap - 1);
    while (slots[h] != G_MAXUINT32 && memcmp (keys + (gsize) slots[h] * width, key, width) != 0)
      h = (h + 1) & (cap - 1);
    if (slots[h] == G_MAXUINT32) {
      slots[h] = n_contexts;
      memcpy (keys + (gsize) n_contexts++ * width, key, width);
    }
    v->context_of[i] = slots[h];
    unit_context[units[i]] = slots[h];
  }
  /* counting sort of the units by context, stable: increasing within a group */
  count = g_new0 (guint32, n_contexts + 1);
  for (guint i = 0; i < n; i++)
    count[v->context_of[i] + 1]++;
  v->start = g_new (guint32, n_contexts + 1);
  v->start[0] = 0;
  for (guint c = 0; c < n_contexts; c++)
    v->start[c + 1] = v->start[c] + count[c + 1];
  memcpy (count, v->start, n_contexts * sizeof *count);
  v->units = g_new (guint32, MAX (n, 1));
  for (guint i = 0; i < n; i++)
    v->units[count[v->context_of[i]]++] = units[i];
  v->keys = g_memdup2 (keys, (gsize) MAX (n_contexts, 1) * width);
  v->view = (ThContextGroups) { n_contexts, v->keys, v->start, v->units, v->context_of };
}

ThContextIndex *
th_context_index_new (const ThUnitTable *table, guint n)
{
  ThContextIndex *index;

  g_return_val_if_fail (table != NULL && n <= TH_MAX_CONTEXT, NULL);
  index = g_new0 (ThContextIndex, 1);
  index->width = 2 * n + 1;
  index->n_units = th_unit_table_size (table);
  index->unit_context = g_new (guint32, MAX (index->n_units, 1));
  memset (index->unit_context, 0xff, (gsize) MAX (index->n_units, 1) * sizeof (guint32));
  for (int v = 0; v < TH_N_VISEMES; v++) {
    guint count;
    const guint32 *units = th_unit_table_viseme_units (table, v, &count);
    group_viseme (&index->vis[v], table, units, count, n, index->width, index->unit_context);
  }
  return index;
}

void
th_context_index_free (ThContextIndex *index)
{
  if (!index)
    return;
  for (int v = 0; v < TH_N_VISEMES; v++) {
    g_free (index->vis[v].keys);
    g_free (index->vis[v].start);
    g_free (index->vis[v].units);
    g_free (index->vis[v].context_of);
  }
  g_free (index->unit_context);
  g_free (index);
}

const ThContextGroups *
th_context_index_viseme (const ThContextIndex *index, ThViseme vis)
{
  g_return_val_if_fail (vis < TH_N_VISEMES, NULL);
  return &index->vis[vis].view;
}

guint32
th_context_index_unit_context (const ThContextIndex *index, guint32 u)
{
  return u < index->n_units ? index->unit_context[u] : G_MAXUINT32;
}
