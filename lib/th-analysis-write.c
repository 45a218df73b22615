/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-write.c: the analysed clips' units and the background track into a
 * database writer (th-analysis-build.h). */
#include "th-analysis-build-private.h"

typedef struct {
  ThAnalysisBuild *b;
  ThDbWriter *writer;
  const guint *seq_index;
  guint worker, n_workers;
  char *error;
} AddWork;

/* whole clips per thread: a sequence's units go in frame order, and the image
 * compression (the expensive part) runs in parallel */
static gpointer
add_worker (gpointer user_data)
{
  AddWork *w = user_data;
  ThAnalysisBuild *b = w->b;
  gsize mouth_bytes = (gsize) b->mouth_w * b->mouth_h * 3;

  for (guint i = w->worker; i < b->n_clips; i += w->n_workers) {
    ThAnalysisClip *c = &b->clips[i];
    if (!c->ok)
      continue;
    for (guint f = 0; f < c->n_frames; f++) {
      GError *err = NULL;
      const float *feat = b->features + (b->unit_offset[i] + f) * b->dim;
      if (!th_db_writer_add_unit (w->writer, w->seq_index[i], f, (ThPhoneme) c->phonemes[f],
                                  feat, c->geometry + TH_ANALYSIS_N_GEOMETRY * f,
                                  c->mouths + f * mouth_bytes, &err)) {
        if (w->error == NULL)
          w->error = g_strdup_printf ("%s frame %u: %s", c->id, f, err->message);
        g_error_free (err);
        return NULL;
      }
      if (c->outlines != NULL) {
        ThOutline outline;
        th_outline_from_values (c->outlines + (gsize) TH_OUTLINE_N_VALUES * f, TH_OUTLINE_N_VALUES,
                                &outline);
        th_db_writer_set_unit_outline (w->writer, w->seq_index[i], f, &outline);
      }
    }
  }
  return NULL;
}

static gboolean
add_units (ThAnalysisBuild *b, ThDbWriter *writer, guint jobs, GError **error)
{
  g_autofree guint *seq = g_new0 (guint, b->n_clips);
  g_autofree AddWork *aw = g_new0 (AddWork, jobs);
  g_autofree GThread **threads = g_new0 (GThread *, jobs);
  gboolean ok = TRUE;

  for (guint i = 0; i < b->n_clips; i++)
    if (b->clips[i].ok)
      seq[i] = th_db_writer_add_sequence (writer, b->clips[i].id, b->clips[i].held_out);
  for (guint j = 0; j < jobs; j++) {
    aw[j] = (AddWork) { b, writer, seq, j, jobs, NULL };
    threads[j] = g_thread_new ("th-db-add", add_worker, &aw[j]);
  }
  for (guint j = 0; j < jobs; j++)
    g_thread_join (threads[j]);
  for (guint j = 0; j < jobs; j++)
    if (aw[j].error != NULL) {
      if (ok)
        g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_INVALID, aw[j].error);
      ok = FALSE;
      g_free (aw[j].error);
    }
  return ok;
}

static gboolean
add_background (ThDbWriter *writer, const ThAnalysisClip *c, const guint8 *frames,
                const float *placements, const float *outlines, guint n, guint *n_added,
                GError **error)
{
  gsize frame_bytes = (gsize) c->width * c->height * 3;

  for (guint f = 0; f < n; f++) {
    if (!th_db_writer_add_background_frame (writer, c->width, c->height,
                                            frames + f * frame_bytes, placements + 6 * f,
                                            error)) {
      g_prefix_error (error, "background %s: ", c->id);
      return FALSE;
    }
    if (outlines != NULL) {
      ThOutline outline;
      th_outline_from_values (outlines + (gsize) TH_OUTLINE_N_VALUES * f, TH_OUTLINE_N_VALUES, &outline);
      th_db_writer_set_background_outline (writer, *n_added, &outline);
    }
    (*n_added)++;
  }
  return TRUE;
}

ThDbWriter *
th_analysis_build_new_writer (const ThAnalysisBuild *b)
{
  ThDbWriter *writer;
  const ThAnalysisClip *rc;

  g_return_val_if_fail (b != NULL && b->ref_index < b->n_clips && b->pca != NULL, NULL);
  rc = &b->clips[b->ref_index];
  writer = th_db_writer_new ((guint) rc->fps_n, (guint) rc->fps_d, b->mouth_w, b->mouth_h, 3,
                             b->groups);
  th_db_writer_set_feature_weights (writer, b->k);
  return writer;
}

gboolean
th_analysis_build_fill_writer (ThAnalysisBuild *b, ThDbWriter *writer, guint jobs,
                               GError **error)
{
  const ThAnalysisRestRun *rest;

  g_return_val_if_fail (b != NULL && writer != NULL && b->features != NULL && jobs >= 1, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);
  rest = &b->rest;
  b->n_background = 0;
  /* a run too short to loop unnoticed is no background track */
  b->use_rest = !b->opts.background_given && rest->n >= TH_ANALYSIS_MIN_REST_FRAMES &&
                rest->clip < b->n_clips && b->clips[rest->clip].ok;
  if (!add_units (b, writer, jobs, error))
    return FALSE;
  if (b->use_rest)
    return add_background (writer, &b->clips[rest->clip], rest->frames, rest->placements,
                           rest->outlines,
                           rest->n, &b->n_background, error);
  for (guint i = 0; i < b->n_clips; i++) {
    const ThAnalysisClip *c = &b->clips[i];
    if (!c->ok || !c->background || c->frames == NULL)
      continue;
    if (!add_background (writer, c, c->frames, c->placements, c->outlines, c->n_frames,
                         &b->n_background,
                         error))
      return FALSE;
  }
  return TRUE;
}
