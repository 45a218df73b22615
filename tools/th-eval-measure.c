/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval-measure.c: the realism measures of every frame of a video file, with
 * facial landmarks tracked from frame to frame (th-eval --video). */
#include <string.h>

#include "th-eval-video.h"
#include "th-media-video.h"

typedef struct {
  ThLandmarker *lm;
  GArray *measures;    /* of ThFrameMeasure */
  guint8 *prev;        /* the previous frame, for the image changes */
  gsize frame_size;
  ThRect face;         /* the previous frame's face box, the next one's hint */
  gboolean have_face;
} Measuring;

static gboolean
on_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb, gpointer user_data,
          GError **error)
{
  Measuring *m = user_data;
  ThLandmarks lm;
  ThFrameMeasure fm;
  gboolean found;

  (void) index;
  (void) error;
  if (!m->prev) {
    m->frame_size = (gsize) info->width * info->height * 3;
    m->prev = g_malloc (m->frame_size);
  }
  /* from the previous face box; where it loses the face, detect afresh */
  found = m->have_face && th_landmarker_detect (m->lm, rgb, info->width, info->height, &m->face,
                                                &lm, NULL);
  if (!found)
    found = th_landmarker_detect (m->lm, rgb, info->width, info->height, NULL, &lm, NULL);
  if (found) {
    th_realism_measure_frame (rgb, m->measures->len ? m->prev : NULL, info->width, info->height,
                              lm.x, lm.y, &fm);
    m->face = lm.face;
    m->have_face = TRUE;
  } else {
    th_frame_measure_invalid (&fm);
    m->have_face = FALSE;
  }
  g_array_append_val (m->measures, fm);
  memcpy (m->prev, rgb, m->frame_size);
  return TRUE;
}

ThFrameMeasure *
th_eval_video_measure (ThLandmarker *lm, const char *path, guint *n_frames, GError **error)
{
  Measuring m = { .lm = lm, .measures = g_array_new (FALSE, FALSE, sizeof (ThFrameMeasure)) };
  gboolean ok = th_media_video_foreach (path, on_frame, &m, NULL, NULL, error);

  g_free (m.prev);
  if (!ok) {
    g_array_free (m.measures, TRUE);
    return NULL;
  }
  *n_frames = m.measures->len;
  return (ThFrameMeasure *) g_array_free (m.measures, FALSE);
}
