/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-truth.c: the synthetic speaker's truth files and what the analysis
 * is measured by against them (th-analysis.h). */
#include "th-analysis.h"

#include <json-glib/json-glib.h>
#include <math.h>
#include <string.h>

/* mouth-plane points (cm) whose placement is compared with the truth */
static const float truth_points[][2] = {
  { -2.5f, -1.f }, { 0.f, -1.f }, { 2.5f, -1.f },
  { -2.5f, 0.f }, { 0.f, 0.f }, { 2.5f, 0.f },
  { -2.5f, 1.f }, { 0.f, 1.f }, { 2.5f, 1.f },
};
#define N_TRUTH_POINTS G_N_ELEMENTS (truth_points)

void
th_synth_truth_clear (ThSynthTruth *t)
{
  g_free (t->affine);
  g_free (t->opening);
  memset (t, 0, sizeof *t);
}

gboolean
th_synth_truth_read (const char *path, ThSynthTruth *t, GError **error)
{
  g_autoptr (JsonParser) parser = json_parser_new ();
  JsonObject *root;
  JsonArray *frames;

  memset (t, 0, sizeof *t);
  if (!json_parser_load_from_file (parser, path, error))
    return FALSE;
  root = JSON_NODE_HOLDS_OBJECT (json_parser_get_root (parser))
             ? json_node_get_object (json_parser_get_root (parser)) : NULL;
  frames = root && json_object_has_member (root, "frames")
               ? json_object_get_array_member (root, "frames") : NULL;
  if (frames == NULL || json_array_get_length (frames) == 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "%s: no frames", path);
    return FALSE;
  }
  t->n_frames = json_array_get_length (frames);
  t->affine = g_malloc0_n (t->n_frames, sizeof (float[6]));
  t->opening = g_new0 (float, t->n_frames);
  for (guint i = 0; i < t->n_frames; i++) {
    JsonObject *f = json_array_get_object_element (frames, i);
    JsonArray *a = f && json_object_has_member (f, "mouth_affine")
                       ? json_object_get_array_member (f, "mouth_affine") : NULL;
    if (a == NULL || json_array_get_length (a) != 6 ||
        !json_object_has_member (f, "lip_gap_cm")) {
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                   "%s: frame %u lacks mouth_affine or lip_gap_cm", path, i);
      th_synth_truth_clear (t);
      return FALSE;
    }
    for (guint k = 0; k < 6; k++)
      t->affine[i][k] = (float) json_array_get_double_element (a, k);
    t->opening[i] = (float) json_object_get_double_member (f, "lip_gap_cm");
    if (i == 0) {
      JsonArray *b = json_object_has_member (f, "mouth_bbox")
                         ? json_object_get_array_member (f, "mouth_bbox") : NULL;
      if (b == NULL || json_array_get_length (b) != 4) {
        g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                     "%s: frame 0 lacks mouth_bbox", path);
        th_synth_truth_clear (t);
        return FALSE;
      }
      t->mouth0.x = (float) json_array_get_double_element (b, 0);
      t->mouth0.y = (float) json_array_get_double_element (b, 1);
      t->mouth0.w = (float) json_array_get_double_element (b, 2) - t->mouth0.x;
      t->mouth0.h = (float) json_array_get_double_element (b, 3) - t->mouth0.y;
    }
  }
  t->have = TRUE;
  return TRUE;
}

void
th_truth_measure_clip (const ThSynthTruth *ref, const float ref_placement[6],
                       const ThSynthTruth *t, const float *placements, const float *opening,
                       guint stride, guint n_frames, ThTruthMeasures *m)
{
  float inv[6], q[N_TRUTH_POINTS][2];
  guint n = MIN (n_frames, t->n_frames);

  g_return_if_fail (ref != NULL && t != NULL && m != NULL);
  if (!t->have || !ref->have || !th_affine_invert (ref_placement, inv))
    return;
  if (m->err_all == NULL) {
    m->err_all = g_array_new (FALSE, FALSE, sizeof (double));
    m->est = g_array_new (FALSE, FALSE, sizeof (double));
    m->truth = g_array_new (FALSE, FALSE, sizeof (double));
  }
  /* the truth points in the normalized image: where the reference frame has them */
  for (guint j = 0; j < N_TRUTH_POINTS; j++) {
    float px, py;
    th_affine_apply (ref->affine[0], truth_points[j][0], truth_points[j][1], &px, &py);
    th_affine_apply (inv, px, py, &q[j][0], &q[j][1]);
  }
  for (guint i = 0; i < n; i++) {
    double e = 0, est = opening[(gsize) i * stride], tru = t->opening[i];
    for (guint j = 0; j < N_TRUTH_POINTS; j++) {
      float ex, ey, tx, ty;
      th_affine_apply (placements + 6 * i, q[j][0], q[j][1], &ex, &ey);
      th_affine_apply (t->affine[i], truth_points[j][0], truth_points[j][1], &tx, &ty);
      e += hypot (ex - tx, ey - ty);
    }
    e /= N_TRUTH_POINTS;
    m->err_sum += e;
    m->err_max = MAX (m->err_max, e);
    m->n_err++;
    g_array_append_val (m->err_all, e);
    g_array_append_val (m->est, est);
    g_array_append_val (m->truth, tru);
  }
}

void
th_truth_measures_clear (ThTruthMeasures *m)
{
  if (m->err_all != NULL) {
    g_array_free (m->err_all, TRUE);
    g_array_free (m->est, TRUE);
    g_array_free (m->truth, TRUE);
  }
  memset (m, 0, sizeof *m);
}
