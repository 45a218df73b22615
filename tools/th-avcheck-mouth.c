/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-avcheck-mouth.c: the mouth-opening signal of a video (see th-avcheck-mouth.h). */
#include "th-avcheck-mouth.h"

#include <gio/gio.h>
#include <math.h>
#include <string.h>

#include "th-mouth-features.h"
#include "th-mouth-track.h"

#define BG_STEP 4   /* background matching on every 4th pixel in x and y */

typedef struct {
  /* options */
  ThMouthSource source;
  ThDb *db;
  /* state */
  gboolean started;
  gboolean use_db;          /* the database source is in use */
  guint width, height;
  guint mouth_w, mouth_h;
  ThMouthReference *ref;
  ThMouthTracker *tracker;
  guint lost;               /* frames where ECC did not converge */
  GError *face_error;       /* why the face was not found (auto fell back) */
  /* database matching: subsampled luma of each background frame, the mask */
  guint n_bg, sw, sh;
  guint8 *bg_luma;          /* n_bg * sw * sh */
  guint8 *mask;             /* sw * sh: 1 = compare */
  guint8 *frame_luma;
  guint8 *bg_rgb;
  GArray *bg_indices;
  /* output */
  guint8 *mouth;
  GArray *opening;          /* float per frame */
} VideoRun;

static guint8
luma (const guint8 *p)
{
  return (guint8) ((77 * p[0] + 150 * p[1] + 29 * p[2]) >> 8);
}

static void
subsample_luma (const guint8 *rgb, guint width, guint sw, guint sh, guint8 *out)
{
  for (guint y = 0; y < sh; y++)
    for (guint x = 0; x < sw; x++)
      out[y * sw + x] = luma (rgb + ((gsize) (y * BG_STEP) * width + x * BG_STEP) * 3);
}

/* The background frames of the database, subsampled, and the mask that leaves out
 * every frame's mouth window (enlarged by half its size). */
static gboolean
prepare_database (VideoRun *r, GError **error)
{
  guint bw, bh;
  th_db_background_size (r->db, &bw, &bh);
  r->n_bg = th_db_n_background_frames (r->db);
  if (r->n_bg == 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "the database has no background frames");
    return FALSE;
  }
  if (bw != r->width || bh != r->height) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "the database's background is %ux%u, the video %ux%u", bw, bh, r->width,
                 r->height);
    return FALSE;
  }
  r->sw = bw / BG_STEP;
  r->sh = bh / BG_STEP;
  r->bg_luma = g_malloc ((gsize) r->n_bg * r->sw * r->sh);
  r->mask = g_malloc ((gsize) r->sw * r->sh);
  memset (r->mask, 1, (gsize) r->sw * r->sh);
  r->frame_luma = g_malloc ((gsize) r->sw * r->sh);
  r->bg_rgb = g_malloc ((gsize) bw * bh * 3);
  for (guint i = 0; i < r->n_bg; i++) {
    float p[6], x0 = G_MAXFLOAT, y0 = G_MAXFLOAT, x1 = -G_MAXFLOAT, y1 = -G_MAXFLOAT;
    if (!th_db_background_frame (r->db, i, r->bg_rgb, p, error))
      return FALSE;
    subsample_luma (r->bg_rgb, bw, r->sw, r->sh, r->bg_luma + (gsize) i * r->sw * r->sh);
    for (int c = 0; c < 4; c++) {
      float u = (c & 1) ? r->mouth_w : 0, v = (c & 2) ? r->mouth_h : 0, px, py;
      th_affine_apply (p, u, v, &px, &py);
      x0 = MIN (x0, px); x1 = MAX (x1, px); y0 = MIN (y0, py); y1 = MAX (y1, py);
    }
    {
      float mx = 0.5f * (x1 - x0), my = 0.5f * (y1 - y0);
      int sx0 = (int) floorf ((x0 - mx) / BG_STEP), sx1 = (int) ceilf ((x1 + mx) / BG_STEP);
      int sy0 = (int) floorf ((y0 - my) / BG_STEP), sy1 = (int) ceilf ((y1 + my) / BG_STEP);
      for (int y = MAX (sy0, 0); y < MIN (sy1, (int) r->sh); y++)
        for (int x = MAX (sx0, 0); x < MIN (sx1, (int) r->sw); x++)
          r->mask[y * r->sw + x] = 0;
    }
  }
  return TRUE;
}

static guint
match_background (VideoRun *r, const guint8 *rgb)
{
  guint best = 0;
  guint64 best_sad = G_MAXUINT64;
  gsize n = (gsize) r->sw * r->sh;
  subsample_luma (rgb, r->width, r->sw, r->sh, r->frame_luma);
  for (guint i = 0; i < r->n_bg; i++) {
    const guint8 *b = r->bg_luma + i * n;
    guint64 sad = 0;
    for (gsize j = 0; j < n; j++)
      sad += r->mask[j] ? (guint64) ABS ((int) b[j] - (int) r->frame_luma[j]) : 0;
    if (sad < best_sad) {
      best_sad = sad;
      best = i;
    }
  }
  return best;
}

static gboolean
start_tracking (VideoRun *r, const guint8 *rgb, GError **error)
{
  ThMouthTrackParams params;
  ThRect face, mouth;

  if (!th_mouth_find_face (rgb, r->width, r->height, NULL, &face, &mouth, error))
    return FALSE;
  th_mouth_track_params_init (&params);
  params.mouth_width = r->mouth_w;
  params.mouth_height = r->mouth_h;
  r->ref = th_mouth_reference_new (&params, rgb, r->width, r->height, &face, &mouth, error);
  if (r->ref == NULL)
    return FALSE;
  r->tracker = th_mouth_tracker_new (r->ref);
  th_mouth_tracker_start (r->tracker, NULL);
  return TRUE;
}

static gboolean
on_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb, gpointer user_data,
          GError **error)
{
  VideoRun *r = user_data;
  ThMouthGeometry g;
  float placement[6];

  if (!r->started) {
    r->started = TRUE;
    r->width = info->width;
    r->height = info->height;
    if (r->source != TH_MOUTH_SOURCE_DATABASE) {
      GError *err = NULL;
      if (!start_tracking (r, rgb, &err)) {
        if (r->source == TH_MOUTH_SOURCE_TRACK || r->db == NULL) {
          g_propagate_prefixed_error (error, err, "mouth tracking: ");
          return FALSE;
        }
        r->face_error = err;
        r->use_db = TRUE;
      }
    } else {
      r->use_db = TRUE;
    }
    if (r->use_db && !prepare_database (r, error))
      return FALSE;
  }

  if (r->use_db) {
    guint i = match_background (r, rgb);
    g_array_append_val (r->bg_indices, i);
    th_db_background_placement (r->db, i, placement);
    if (!th_mouth_extract (rgb, r->width, r->height, placement, r->mouth_w, r->mouth_h,
                           r->mouth, error))
      return FALSE;
  } else {
    GError *err = NULL;
    if (!th_mouth_tracker_process (r->tracker, rgb, r->width, r->height, NULL, placement,
                                   r->mouth, NULL, &err)) {
      if (err->domain == TH_MOUTH_TRACK_ERROR && err->code == TH_MOUTH_TRACK_ERROR_LOST) {
        r->lost++;
        g_clear_error (&err);
      } else {
        g_propagate_error (error, err);
        return FALSE;
      }
    }
  }
  th_mouth_geometry_measure (r->mouth, r->mouth_w, r->mouth_h, NULL, &g);
  g_array_append_val (r->opening, g.opening);
  (void) index;
  return TRUE;
}

static void
video_run_clear (VideoRun *r)
{
  if (r->tracker)
    th_mouth_tracker_free (r->tracker);
  if (r->ref)
    th_mouth_reference_unref (r->ref);
  g_clear_error (&r->face_error);
  g_free (r->bg_luma);
  g_free (r->mask);
  g_free (r->frame_luma);
  g_free (r->bg_rgb);
  g_free (r->mouth);
  if (r->opening)
    g_array_unref (r->opening);
  if (r->bg_indices)
    g_array_unref (r->bg_indices);
}

gboolean
th_mouth_signal_measure (const char *path, ThMouthSource source, ThDb *db, guint mouth_w,
                         guint mouth_h, ThMouthSignal *out, GError **error)
{
  VideoRun r = { 0 };
  gboolean ok;

  memset (out, 0, sizeof *out);
  if (source == TH_MOUTH_SOURCE_DATABASE && db == NULL) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_ARGUMENT,
                 "the database mouth source needs a database");
    return FALSE;
  }
  r.source = source;
  r.db = db;
  r.mouth_w = mouth_w;
  r.mouth_h = mouth_h;
  r.opening = g_array_new (FALSE, FALSE, sizeof (float));
  r.bg_indices = g_array_new (FALSE, FALSE, sizeof (guint));
  r.mouth = g_malloc ((gsize) mouth_w * mouth_h * 3);
  ok = th_media_video_foreach (path, on_frame, &r, &out->info, &out->n_frames, error);
  if (ok) {
    out->n_frames = r.opening->len;
    out->opening = (float *) g_array_free (g_steal_pointer (&r.opening), FALSE);
    if (r.use_db)
      out->background = (guint *) g_array_free (g_steal_pointer (&r.bg_indices), FALSE);
    out->used_database = r.use_db;
    out->lost = r.lost;
    out->face_error = r.face_error ? g_strdup (r.face_error->message) : NULL;
  }
  video_run_clear (&r);
  return ok;
}

void
th_mouth_signal_clear (ThMouthSignal *signal)
{
  g_clear_pointer (&signal->opening, g_free);
  g_clear_pointer (&signal->background, g_free);
  g_clear_pointer (&signal->face_error, g_free);
  signal->n_frames = 0;
}
