/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-avcheck-mouth.h: the mouth-opening signal of a talking-head video, one value
 * per frame, measured on the file alone (th-avcheck).
 *
 * The normalized mouth image of each frame comes from one of two sources:
 *   track     OpenCV: the face and mouth are found in the first frame (Haar
 *             cascade, th_mouth_find_face), that frame is the reference, and every
 *             frame is registered to it (ECC, th_mouth_tracker_process), as the
 *             analysis (th-build-db) does on recordings. Needs nothing but the file.
 *   database  each frame is matched to the database background frame it was made
 *             from (least absolute difference of 4x-subsampled luma outside the
 *             mouth), and the mouth image is cut out at that background frame's
 *             stored placement: exactly where mouthcompositor pasted the unit.
 *   auto      track; database when the face is not found and a database is given.
 * The opening is th_mouth_geometry_measure's, in mouth-image pixels.
 */
#pragma once

#include <glib.h>

#include "th-db.h"
#include "th-media-video.h"

G_BEGIN_DECLS

typedef enum {
  TH_MOUTH_SOURCE_AUTO,
  TH_MOUTH_SOURCE_TRACK,
  TH_MOUTH_SOURCE_DATABASE,
} ThMouthSource;

typedef struct {
  ThMediaVideoInfo info;
  guint n_frames;
  float *opening;          /* n_frames values, mouth-image pixels */
  guint *background;       /* n_frames matched background frames; NULL when tracked */
  gboolean used_database;
  guint lost;              /* tracked frames where ECC did not converge */
  char *face_error;        /* auto fell back to the database: why tracking failed */
} ThMouthSignal;

/* Decodes PATH and measures its mouth opening per frame. DB (may be NULL unless
 * SOURCE is database) gives the background frames and placements; the mouth
 * image is MOUTH_W x MOUTH_H. */
gboolean th_mouth_signal_measure (const char *path, ThMouthSource source, ThDb *db,
                                  guint mouth_w, guint mouth_h, ThMouthSignal *out,
                                  GError **error);

void th_mouth_signal_clear (ThMouthSignal *signal);

G_END_DECLS
