/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-media-video.c: video decoding through GStreamer (see th-media-video.h). */
#include "th-media-video.h"

#include <string.h>

#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>

G_DEFINE_QUARK (th-media-video-error-quark, th_media_video_error)

/* How long one pull waits before the bus is looked at again. */
#define PULL_TIMEOUT (100 * GST_MSECOND)

typedef struct {
  GstElement *pipeline;
  GstElement *convert;     /* videoconvert, linked to decodebin's first video pad */
  gint video_linked;       /* atomic: a video pad was linked */
  gint no_more_pads;       /* atomic: decodebin exposed all its pads */
  GstElement *path[3];     /* the video branch, downstream first: appsink .. videoconvert */
} Decoder;

static void
on_pad_added (GstElement *decodebin, GstPad *pad, gpointer user_data)
{
  Decoder *d = user_data;
  GstCaps *caps = gst_pad_get_current_caps (pad);
  const char *name = "";
  gboolean is_video;

  if (caps == NULL)
    caps = gst_pad_query_caps (pad, NULL);
  if (caps != NULL && gst_caps_get_size (caps) > 0)
    name = gst_structure_get_name (gst_caps_get_structure (caps, 0));
  is_video = g_str_has_prefix (name, "video/");

  if (is_video && g_atomic_int_compare_and_exchange (&d->video_linked, 0, 1)) {
    GstPad *sinkpad;
    /* decodebin, its source pads unlinked until now, counts as a sink in the
     * pipeline's order and may be PAUSED before the branch: its first push would
     * meet a READY element and stop the stream without an error. The branch goes
     * to the pipeline's state first (as plugins/gsttalkinghead.c does). */
    for (guint i = 0; i < G_N_ELEMENTS (d->path); i++)
      gst_element_sync_state_with_parent (d->path[i]);
    sinkpad = gst_element_get_static_pad (d->convert, "sink");
    if (gst_pad_link (pad, sinkpad) != GST_PAD_LINK_OK)
      g_atomic_int_set (&d->video_linked, 0);
    gst_object_unref (sinkpad);
  } else {
    /* audio, subtitles, a second video: drained into a fakesink so that the
     * demuxer never sees not-linked */
    GstElement *sink = gst_element_factory_make ("fakesink", NULL);
    if (sink != NULL) {
      GstPad *sinkpad;
      g_object_set (sink, "sync", FALSE, "async", FALSE, NULL);
      gst_bin_add (GST_BIN (d->pipeline), sink);
      gst_element_sync_state_with_parent (sink);
      sinkpad = gst_element_get_static_pad (sink, "sink");
      gst_pad_link (pad, sinkpad);
      gst_object_unref (sinkpad);
    }
  }
  if (caps != NULL)
    gst_caps_unref (caps);
}

static void
on_no_more_pads (GstElement *decodebin, gpointer user_data)
{
  Decoder *d = user_data;
  g_atomic_int_set (&d->no_more_pads, 1);
}

/* An ERROR message of the bus as a GError; TRUE at EOS, FALSE otherwise. */
static gboolean
check_bus (GstBus *bus, const char *path, gboolean *eos, GError **error)
{
  GstMessage *msg;

  while ((msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR | GST_MESSAGE_EOS)) != NULL) {
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_EOS) {
      *eos = TRUE;
      gst_message_unref (msg);
      continue;
    }
    {
      GError *err = NULL;
      char *dbg = NULL;
      gst_message_parse_error (msg, &err, &dbg);
      /* the file source's errors are about the file itself */
      if (err->domain == GST_RESOURCE_ERROR)
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_OPEN, "%s: %s", path,
                     err->message);
      else
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_DECODE,
                     "%s: cannot decode: %s", path, err->message);
      g_error_free (err);
      g_free (dbg);
      gst_message_unref (msg);
      return FALSE;
    }
  }
  return TRUE;
}

gboolean
th_media_video_foreach (const char *path, ThMediaVideoFrameFunc func, gpointer user_data,
                        ThMediaVideoInfo *info_out, guint *n_frames_out, GError **error)
{
  Decoder d = { 0 };
  GstElement *src, *decodebin, *capsfilter, *sink;
  GstCaps *caps;
  GstBus *bus;
  ThMediaVideoInfo info = { 0, 0, 0, 1, -1 };
  guint n = 0;
  gboolean ok = TRUE, eos = FALSE;
  guint8 *packed = NULL;
  GstVideoInfo vinfo;
  gboolean have_vinfo = FALSE;

  g_return_val_if_fail (path != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (!g_file_test (path, G_FILE_TEST_IS_REGULAR)) {
    g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_OPEN,
                 "%s: no such file", path);
    return FALSE;
  }

  d.pipeline = gst_pipeline_new (NULL);
  src = gst_element_factory_make ("filesrc", NULL);
  decodebin = gst_element_factory_make ("decodebin", NULL);
  d.convert = gst_element_factory_make ("videoconvert", NULL);
  capsfilter = gst_element_factory_make ("capsfilter", NULL);
  sink = gst_element_factory_make ("appsink", NULL);
  if (src == NULL || decodebin == NULL || d.convert == NULL || capsfilter == NULL ||
      sink == NULL) {
    GstElement *made[] = { src, decodebin, d.convert, capsfilter, sink };
    g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_DECODE,
                 "%s: GStreamer lacks filesrc, decodebin, videoconvert or appsink "
                 "(gstreamer1.0-plugins-base)", path);
    for (guint i = 0; i < G_N_ELEMENTS (made); i++)
      if (made[i] != NULL)
        gst_object_unref (gst_object_ref_sink (made[i]));
    gst_object_unref (d.pipeline);
    return FALSE;
  }
  g_object_set (src, "location", path, NULL);
  caps = gst_caps_new_simple ("video/x-raw", "format", G_TYPE_STRING, "RGB", NULL);
  g_object_set (capsfilter, "caps", caps, NULL);
  gst_caps_unref (caps);
  /* no clock: as fast as it decodes; a small queue so that decoding runs ahead */
  g_object_set (sink, "sync", FALSE, "max-buffers", 8, "drop", FALSE, NULL);
  gst_bin_add_many (GST_BIN (d.pipeline), src, decodebin, d.convert, capsfilter, sink, NULL);
  if (!gst_element_link (src, decodebin) || !gst_element_link_many (d.convert, capsfilter, sink, NULL)) {
    g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_DECODE,
                 "%s: cannot link the decoding pipeline", path);
    gst_object_unref (d.pipeline);
    return FALSE;
  }
  d.path[0] = sink;
  d.path[1] = capsfilter;
  d.path[2] = d.convert;
  g_signal_connect (decodebin, "pad-added", G_CALLBACK (on_pad_added), &d);
  g_signal_connect (decodebin, "no-more-pads", G_CALLBACK (on_no_more_pads), &d);

  bus = gst_element_get_bus (d.pipeline);
  if (gst_element_set_state (d.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    ok = check_bus (bus, path, &eos, error);
    if (ok)
      g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_DECODE,
                   "%s: the decoding pipeline does not start", path);
    ok = FALSE;
  }

  while (ok) {
    GstSample *sample = gst_app_sink_try_pull_sample (GST_APP_SINK (sink), PULL_TIMEOUT);

    if (sample == NULL) {
      if (!check_bus (bus, path, &eos, error)) {
        ok = FALSE;
        break;
      }
      if (gst_app_sink_is_eos (GST_APP_SINK (sink)))
        break;
      if (g_atomic_int_get (&d.no_more_pads) && !g_atomic_int_get (&d.video_linked)) {
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_NO_VIDEO,
                     "%s: no video stream", path);
        ok = FALSE;
        break;
      }
      /* EOS of the pipeline without one at the appsink: nothing reached it */
      if (eos && !g_atomic_int_get (&d.video_linked)) {
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_NO_VIDEO,
                     "%s: no video stream", path);
        ok = FALSE;
        break;
      }
      continue;
    }

    if (!have_vinfo) {
      GstCaps *scaps = gst_sample_get_caps (sample);
      if (scaps == NULL || !gst_video_info_from_caps (&vinfo, scaps) ||
          GST_VIDEO_INFO_WIDTH (&vinfo) <= 0 || GST_VIDEO_INFO_HEIGHT (&vinfo) <= 0 ||
          GST_VIDEO_INFO_WIDTH (&vinfo) > 16384 || GST_VIDEO_INFO_HEIGHT (&vinfo) > 16384) {
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_FORMAT,
                     "%s: decoded frames without a usable size", path);
        gst_sample_unref (sample);
        ok = FALSE;
        break;
      }
      have_vinfo = TRUE;
      info.width = GST_VIDEO_INFO_WIDTH (&vinfo);
      info.height = GST_VIDEO_INFO_HEIGHT (&vinfo);
      info.fps_n = GST_VIDEO_INFO_FPS_N (&vinfo);
      info.fps_d = GST_VIDEO_INFO_FPS_D (&vinfo);
      if (info.fps_n <= 0 || info.fps_d <= 0) {
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_FORMAT,
                     "%s: the video has no fixed frame rate", path);
        gst_sample_unref (sample);
        ok = FALSE;
        break;
      }
      packed = g_malloc ((gsize) info.width * info.height * 3);
      {
        GstBuffer *first = gst_sample_get_buffer (sample);
        const GstSegment *seg = gst_sample_get_segment (sample);
        if (first != NULL && GST_BUFFER_PTS_IS_VALID (first)) {
          guint64 t = seg ? gst_segment_to_stream_time (seg, GST_FORMAT_TIME,
                                                        GST_BUFFER_PTS (first))
                          : GST_BUFFER_PTS (first);
          if (t != GST_CLOCK_TIME_NONE)
            info.first_time = (gint64) t;
        }
      }
    }

    {
      GstBuffer *buf = gst_sample_get_buffer (sample);
      GstVideoFrame frame;
      if (buf == NULL || !gst_video_frame_map (&frame, &vinfo, buf, GST_MAP_READ)) {
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_DECODE,
                     "%s: cannot map frame %u", path, n);
        gst_sample_unref (sample);
        ok = FALSE;
        break;
      }
      {
        const guint8 *data = GST_VIDEO_FRAME_PLANE_DATA (&frame, 0);
        int stride = GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0);
        gsize row = (gsize) info.width * 3;
        for (guint y = 0; y < info.height; y++)
          memcpy (packed + y * row, data + (gsize) y * stride, row);
      }
      gst_video_frame_unmap (&frame);
    }
    gst_sample_unref (sample);

    if (func != NULL && !func (&info, n, packed, user_data, error)) {
      if (error != NULL && *error == NULL)
        g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_ABORTED,
                     "%s: decoding stopped at frame %u", path, n);
      ok = FALSE;
      break;
    }
    n++;
  }

  if (ok && n == 0) {
    g_set_error (error, TH_MEDIA_VIDEO_ERROR, TH_MEDIA_VIDEO_ERROR_FORMAT,
                 "%s: no video frames", path);
    ok = FALSE;
  }

  gst_element_set_state (d.pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (d.pipeline);
  g_free (packed);

  if (ok) {
    if (info_out != NULL)
      *info_out = info;
    if (n_frames_out != NULL)
      *n_frames_out = n;
  }
  return ok;
}

typedef struct {
  ThMediaVideo *video;
  guint max_frames;
  GByteArray *data;
} Collect;

static gboolean
collect_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb,
               gpointer user_data, GError **error)
{
  Collect *c = user_data;
  gsize size = (gsize) info->width * info->height * 3;

  if (c->max_frames > 0 && index >= c->max_frames)
    return TRUE; /* decoded to the end all the same: few frames more cost little */
  g_byte_array_append (c->data, rgb, size);
  c->video->n_frames = index + 1;
  return TRUE;
}

ThMediaVideo *
th_media_video_decode (const char *path, guint max_frames, GError **error)
{
  ThMediaVideo *video = g_new0 (ThMediaVideo, 1);
  Collect c = { video, max_frames, g_byte_array_new () };

  if (!th_media_video_foreach (path, collect_frame, &c, &video->info, NULL, error)) {
    g_byte_array_unref (c.data);
    g_free (video);
    return NULL;
  }
  video->frame_size = (gsize) video->info.width * video->info.height * 3;
  video->rgb = g_byte_array_free (c.data, FALSE);
  return video;
}

void
th_media_video_free (ThMediaVideo *video)
{
  if (video == NULL)
    return;
  g_free (video->rgb);
  g_free (video);
}
