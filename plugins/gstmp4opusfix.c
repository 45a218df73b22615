/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstmp4opusfix.c: mp4mux ! mp4opusfix ! filesink, for MP4 that ffmpeg and
 * browsers decode from the first sample. */

/**
 * SECTION:element-mp4opusfix
 * @title: mp4opusfix
 *
 * GStreamer 1.22's mp4mux writes the Opus specific box (`dOps`: PreSkip,
 * InputSampleRate, OutputGain) little-endian where the Opus-in-ISOBMFF spec says
 * big-endian. GStreamer plays such a file, but ffmpeg and browsers read a
 * pre-skip of 14337 samples and drop the first 0.3 s of the audio. mp4opusfix
 * goes between mp4mux (or qtmux) and the sink and rewrites those fields in the
 * `moov` box as the muxer pushes it (one buffer, in place: no size changes, so
 * the muxer's seeks back into the file still land where they should). All other
 * data passes untouched, and a header that is right already (a fixed mp4mux) is
 * left as it is.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 -e talkinghead name=th text="Hello" th.video ! queue ! videoconvert ! x264enc ! mp4mux name=mux ! mp4opusfix ! filesink location=hello.mp4 th.audio ! queue ! audioconvert ! audioresample ! opusenc ! mux.
 * ]| The talking head to an MP4 file (H.264 and Opus) that every player decodes completely.
 * |[
 * gst-launch-1.0 -e audiotestsrc num-buffers=50 ! audioconvert ! opusenc ! mp4mux ! mp4opusfix ! filesink location=tone.mp4
 * ]| One second of a tone as Opus in MP4.
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstmp4opusfix.h"

#include <string.h>

#include "th-mp4-opus.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_mp4_opus_fix_debug);
#define GST_CAT_DEFAULT gst_th_mp4_opus_fix_debug

struct _GstThMp4OpusFix {
  GstBaseTransform parent;
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/quicktime"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/quicktime"));

#define gst_th_mp4_opus_fix_parent_class parent_class
G_DEFINE_TYPE (GstThMp4OpusFix, gst_th_mp4_opus_fix, GST_TYPE_BASE_TRANSFORM);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (mp4opusfix, "mp4opusfix", GST_RANK_NONE,
    GST_TYPE_TH_MP4_OPUS_FIX,
    GST_DEBUG_CATEGORY_INIT (gst_th_mp4_opus_fix_debug, "mp4opusfix", 0,
        "Opus header of MP4 files"));

/* Whether BUF begins with a moov box: the muxer pushes it whole, at the end
 * of the file (or first, with faststart or fragments). */
static gboolean
starts_with_moov (GstBuffer *buf)
{
  guint8 head[8];

  return gst_buffer_extract (buf, 0, head, sizeof (head)) == sizeof (head)
      && memcmp (head + 4, "moov", 4) == 0;
}

static GstFlowReturn
gst_th_mp4_opus_fix_transform_ip (GstBaseTransform *trans, GstBuffer *buf)
{
  GstMapInfo map;
  guint fixed;

  if (!starts_with_moov (buf))
    return GST_FLOW_OK;
  if (!gst_buffer_map (buf, &map, GST_MAP_READWRITE)) {
    GST_ELEMENT_ERROR (trans, RESOURCE, FAILED, ("Cannot map the moov box"), (NULL));
    return GST_FLOW_ERROR;
  }
  fixed = th_mp4_fix_opus (map.data, map.size);
  gst_buffer_unmap (buf, &map);
  GST_INFO_OBJECT (trans, "moov box of %" G_GSIZE_FORMAT " bytes: %u Opus header(s) "
                   "rewritten big-endian", gst_buffer_get_size (buf), fixed);
  return GST_FLOW_OK;
}

static void
gst_th_mp4_opus_fix_class_init (GstThMp4OpusFixClass *klass)
{
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);
  gst_element_class_set_static_metadata (element_class, "MP4 Opus header fix",
      "Filter/Muxer", "After mp4mux 1.22: rewrites the Opus header (dOps) of the moov box "
      "big-endian as the spec says, so that ffmpeg and browsers decode the audio from its "
      "first sample", "talkinghead developers");
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_th_mp4_opus_fix_transform_ip);
}

static void
gst_th_mp4_opus_fix_init (GstThMp4OpusFix *self)
{
  /* in place; the muxer's buffers are writable, so no copies */
  gst_base_transform_set_in_place (GST_BASE_TRANSFORM (self), TRUE);
}
