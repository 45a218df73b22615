/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-features.c: the analysed clips merged in order, the texture PCA over
 * all of them and the feature weights k_d (th-analysis-build.h). */
#include "th-analysis-build-private.h"

#include <string.h>

#include "th-units.h"

void
th_analysis_build_merge (ThAnalysisBuild *b, guint held_out_n)
{
  ThAnalysisClip *r;

  g_return_if_fail (b != NULL && b->ref_index < b->n_clips);
  r = &b->clips[b->ref_index];
  b->n_ok = 0;
  b->n_units = 0;
  /* one database has one frame rate: the reference's */
  for (guint i = 0; i < b->n_clips; i++) {
    ThAnalysisClip *c = &b->clips[i];
    if (c->ok && r->ok && (c->fps_n * r->fps_d != r->fps_n * c->fps_d)) {
      c->ok = FALSE;
      c->error = g_strdup_printf ("frame rate %d/%d, not the reference's %d/%d", c->fps_n,
                                  c->fps_d, r->fps_n, r->fps_d);
    }
    if (c->ok) {
      b->n_ok++;
      b->n_units += c->n_frames;
    }
  }
  /* held out evenly over the clips that worked, so they sample the whole session */
  if (held_out_n > 0)
    for (guint i = 0, j = 0; i < b->n_clips; i++)
      if (b->clips[i].ok) {
        b->clips[i].held_out = (guint) (((guint64) (j + 1) * held_out_n) / b->n_ok) !=
                               (guint) (((guint64) j * held_out_n) / b->n_ok);
        j++;
      }
}

gboolean
th_analysis_build_features (ThAnalysisBuild *b, guint jobs, GError **error)
{
  g_autofree float *tex = NULL;
  g_autoptr (ThUnitTable) table = NULL;
  gsize u = 0;

  g_return_val_if_fail (b != NULL && b->n_ok > 0, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);
  /* after another merge: computed anew */
  g_clear_pointer (&b->pca, th_pca_free);
  g_clear_pointer (&b->features, g_free);
  g_clear_pointer (&b->unit_offset, g_free);
  tex = g_new (float, (gsize) b->n_units * b->texture_dim);
  b->unit_offset = g_new0 (gsize, b->n_clips);
  for (guint i = 0; i < b->n_clips; i++) {
    ThAnalysisClip *c = &b->clips[i];
    if (!c->ok)
      continue;
    b->unit_offset[i] = u;
    memcpy (tex + u * b->texture_dim, c->texture, sizeof (float) * b->texture_dim * c->n_frames);
    u += c->n_frames;
  }
  /* held-out frames too: the texture space is the speaker's, not the selectable units' */
  b->pca = th_pca_fit (tex, b->n_units, b->texture_dim, b->opts.variance, 0, jobs, error);
  if (b->pca == NULL) {
    g_prefix_error (error, "PCA: ");
    return FALSE;
  }
  b->groups[0] = b->pca->n_components;
  b->groups[1] = 3; /* opening, width, inner area */
  b->groups[2] = 1; /* teeth area */
  b->dim = b->groups[0] + b->groups[1] + b->groups[2];
  b->features = g_new (float, (gsize) b->n_units * b->dim);
  for (gsize v = 0; v < b->n_units; v++)
    th_pca_project (b->pca, tex + v * b->texture_dim, b->features + v * b->dim);
  for (guint i = 0; i < b->n_clips; i++) {
    ThAnalysisClip *c = &b->clips[i];
    if (!c->ok)
      continue;
    for (guint f = 0; f < c->n_frames; f++) {
      float *x = b->features + (b->unit_offset[i] + f) * b->dim + b->groups[0];
      const float *g = c->geometry + TH_ANALYSIS_N_GEOMETRY * f;
      x[0] = g[TH_DB_GEOMETRY_OPENING];
      x[1] = g[TH_DB_GEOMETRY_WIDTH];
      x[2] = g[TH_DB_GEOMETRY_INNER_AREA];
      x[3] = g[TH_DB_GEOMETRY_TEETH_AREA];
    }
  }

  /* k_d from the selectable units' discrimination (docs/unit-selection.md) */
  table = th_unit_table_new (3, b->groups);
  for (guint i = 0, s = 0; i < b->n_clips; i++) {
    ThAnalysisClip *c = &b->clips[i];
    if (!c->ok || c->held_out)
      continue;
    for (guint f = 0; f < c->n_frames; f++)
      th_unit_table_add (table, s, f, (ThPhoneme) c->phonemes[f],
                         b->features + (b->unit_offset[i] + f) * b->dim, NULL);
    s++;
  }
  if (th_unit_table_size (table) == 0) {
    g_set_error (error, TH_UNITS_ERROR, TH_UNITS_ERROR_EMPTY, "every clip is held out");
    return FALSE;
  }
  if (!th_unit_table_finish (table, error))
    return FALSE;
  th_unit_table_discrimination_weights (table, b->k);
  return TRUE;
}
