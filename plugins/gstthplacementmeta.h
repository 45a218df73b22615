/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstthplacementmeta.h: where the mouth lies in a background video frame.
 *
 * GstThPlacementMeta carries the 2x3 affine map of the speaker database
 * (th_db_background_placement): (x', y') = (a0 x + a1 y + a2, a3 x + a4 y + a5)
 * takes normalized mouth image coordinates (pixel (i, j) of the mouth image
 * covers [i, i+1) x [j, j+1)) into frame coordinates of the buffer it is
 * attached to, with the size of the mouth image it refers to, and where the
 * database knows it the face's outline across that mouth image (th-outline.h:
 * where the mouth's mask must end so as not to paste over the jaw line).
 * speakersrc puts one on every frame; mouthcompositor reads it. */
#pragma once

#include <gst/gst.h>

#include "th-outline.h"

G_BEGIN_DECLS

#define GST_TH_PLACEMENT_META_API_TYPE (gst_th_placement_meta_api_get_type ())
#define GST_TH_PLACEMENT_META_INFO (gst_th_placement_meta_get_info ())

typedef struct {
  GstMeta meta;

  float affine[6];     /* mouth image -> frame, frame pixels */
  guint mouth_width;   /* the mouth image the map starts from, pixels */
  guint mouth_height;
  gboolean has_outline; /* outline is known (on some of its rows at least) */
  ThOutline outline;    /* the face's edges, the mouth image's pixels as above */
} GstThPlacementMeta;

GType gst_th_placement_meta_api_get_type (void);
const GstMetaInfo *gst_th_placement_meta_get_info (void);

GstThPlacementMeta *gst_buffer_add_th_placement_meta (GstBuffer *buffer, const float affine[6],
                                                      guint mouth_width, guint mouth_height);
void gst_th_placement_meta_set_outline (GstThPlacementMeta *meta, const ThOutline *outline);

#define gst_buffer_get_th_placement_meta(b) \
  ((GstThPlacementMeta *) gst_buffer_get_meta ((b), GST_TH_PLACEMENT_META_API_TYPE))

G_END_DECLS
