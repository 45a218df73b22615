/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstthplacementmeta.c: the mouth placement meta of background frames.
 *
 * Tagged "video", "size" and "orientation": elements that keep the geometry
 * (videoconvert, queue, tee, ...) keep the meta, elements that change it in ways
 * the meta does not know drop it. A buffer copy copies it (not a copy of a byte
 * region, which has no geometry); a scale (videoscale, videoconvertscale) scales
 * the map with the frame (the outline is in mouth image coordinates: it stays);
 * every other transform drops it.
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstthplacementmeta.h"

#include <string.h>
#include <gst/video/video.h>

GType
gst_th_placement_meta_api_get_type (void)
{
  static GType type = 0;
  static const gchar *tags[] = {
    GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_SIZE_STR, GST_META_TAG_VIDEO_ORIENTATION_STR, NULL
  };

  if (g_once_init_enter (&type)) {
    GType t = gst_meta_api_type_register ("GstThPlacementMetaAPI", tags);
    g_once_init_leave (&type, t);
  }
  return type;
}

static gboolean
placement_meta_init (GstMeta *meta, gpointer params, GstBuffer *buffer)
{
  GstThPlacementMeta *pmeta = (GstThPlacementMeta *) meta;

  memset (pmeta->affine, 0, sizeof (pmeta->affine));
  pmeta->mouth_width = pmeta->mouth_height = 0;
  pmeta->has_outline = FALSE;
  th_outline_unknown (&pmeta->outline);
  return TRUE;
}

static gboolean
placement_meta_transform (GstBuffer *dest, GstMeta *meta, GstBuffer *buffer, GQuark type,
                          gpointer data)
{
  GstThPlacementMeta *smeta = (GstThPlacementMeta *) meta, *dmeta;
  float affine[6];

  memcpy (affine, smeta->affine, sizeof (affine));
  if (GST_META_TRANSFORM_IS_COPY (type)) {
    GstMetaTransformCopy *copy = data;
    if (copy->region)
      return FALSE;
  } else if (GST_VIDEO_META_TRANSFORM_IS_SCALE (type)) {
    GstVideoMetaTransform *trans = data;
    gint in_w = GST_VIDEO_INFO_WIDTH (trans->in_info);
    gint in_h = GST_VIDEO_INFO_HEIGHT (trans->in_info);
    float sx, sy;

    if (in_w <= 0 || in_h <= 0)
      return FALSE;
    sx = (float) GST_VIDEO_INFO_WIDTH (trans->out_info) / in_w;
    sy = (float) GST_VIDEO_INFO_HEIGHT (trans->out_info) / in_h;
    affine[0] *= sx; affine[1] *= sx; affine[2] *= sx;
    affine[3] *= sy; affine[4] *= sy; affine[5] *= sy;
  } else {
    return FALSE;
  }
  /* a copy of a buffer that already carries one replaces it */
  dmeta = gst_buffer_get_th_placement_meta (dest);
  if (dmeta) {
    memcpy (dmeta->affine, affine, sizeof (affine));
    dmeta->mouth_width = smeta->mouth_width;
    dmeta->mouth_height = smeta->mouth_height;
  } else {
    dmeta = gst_buffer_add_th_placement_meta (dest, affine, smeta->mouth_width,
                                              smeta->mouth_height);
    if (!dmeta)
      return FALSE;
  }
  gst_th_placement_meta_set_outline (dmeta, smeta->has_outline ? &smeta->outline : NULL);
  return TRUE;
}

const GstMetaInfo *
gst_th_placement_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;

  if (g_once_init_enter ((GstMetaInfo **) &info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_TH_PLACEMENT_META_API_TYPE,
        "GstThPlacementMeta", sizeof (GstThPlacementMeta), placement_meta_init,
        NULL, placement_meta_transform);
    g_once_init_leave ((GstMetaInfo **) &info, (GstMetaInfo *) mi);
  }
  return info;
}

/**
 * gst_buffer_add_th_placement_meta:
 * @buffer: a video frame
 * @affine: the 2x3 map from mouth image coordinates into the frame
 * @mouth_width: width of the mouth image the map refers to
 * @mouth_height: its height
 *
 * Returns: (transfer none): the new meta on @buffer.
 */
GstThPlacementMeta *
gst_buffer_add_th_placement_meta (GstBuffer *buffer, const float affine[6], guint mouth_width,
                                  guint mouth_height)
{
  GstThPlacementMeta *meta;

  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  g_return_val_if_fail (affine != NULL, NULL);

  meta = (GstThPlacementMeta *) gst_buffer_add_meta (buffer, GST_TH_PLACEMENT_META_INFO, NULL);
  if (!meta)
    return NULL;
  memcpy (meta->affine, affine, sizeof (meta->affine));
  meta->mouth_width = mouth_width;
  meta->mouth_height = mouth_height;
  return meta;
}

/**
 * gst_th_placement_meta_set_outline:
 * @meta: a placement meta
 * @outline: (nullable): the face's outline across the mouth image of @meta
 *   (th-outline.h), or %NULL
 *
 * Sets the outline; %NULL or one known on no row: none.
 */
void
gst_th_placement_meta_set_outline (GstThPlacementMeta *meta, const ThOutline *outline)
{
  g_return_if_fail (meta != NULL);

  meta->has_outline = outline != NULL && th_outline_known (outline);
  if (meta->has_outline)
    meta->outline = *outline;
  else
    th_outline_unknown (&meta->outline);
}
