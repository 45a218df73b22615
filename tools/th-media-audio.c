/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-media-audio.c: uridecodebin ! audioconvert ! audioresample ! appsink. */
#include "th-media-audio.h"

#include <gst/app/gstappsink.h>
#include <gst/audio/audio.h>
#include <gst/gst.h>
#include <string.h>

G_DEFINE_QUARK (th-media-audio-error-quark, th_media_audio_error)

typedef struct {
  GstElement *pipeline;
  GstElement *convert;     /* the head of our audio branch */
  GstElement *path[4];     /* the branch, downstream first: appsink .. audioconvert */
  GByteArray *data;
  gboolean linked;
  gint64 first_time;       /* stream time of the first sample, ns; -1 until known */
} Decode;

static void
pad_added (GstElement *src, GstPad *pad, gpointer user_data)
{
  Decode *d = user_data;
  g_autoptr (GstCaps) caps = gst_pad_get_current_caps (pad);
  GstStructure *s;
  g_autoptr (GstPad) sink = NULL;

  if (caps == NULL)
    caps = gst_pad_query_caps (pad, NULL);
  s = caps && gst_caps_get_size (caps) > 0 ? gst_caps_get_structure (caps, 0) : NULL;
  if (d->linked || s == NULL || !gst_structure_has_name (s, "audio/x-raw")) {
    /* another stream (video, a second audio track): drained, undecoded, so that
     * the demuxer never waits on it */
    GstElement *fake = gst_element_factory_make ("fakesink", NULL);
    if (fake == NULL)
      return;
    g_object_set (fake, "sync", FALSE, "async", FALSE, NULL);
    gst_bin_add (GST_BIN (d->pipeline), fake);
    gst_element_sync_state_with_parent (fake);
    sink = gst_element_get_static_pad (fake, "sink");
    gst_pad_link (pad, sink);
    return;
  }
  /* uridecodebin, unlinked until now, counts as a sink in the pipeline's order and
   * may be PAUSED before the branch: its first push would meet a READY element,
   * return FLUSHING and stop the stream without an error (a hang). So the branch
   * goes to the pipeline's state first (as plugins/gsttalkinghead.c does). */
  for (guint i = 0; i < G_N_ELEMENTS (d->path); i++)
    gst_element_sync_state_with_parent (d->path[i]);
  sink = gst_element_get_static_pad (d->convert, "sink");
  if (gst_pad_link (pad, sink) == GST_PAD_LINK_OK)
    d->linked = TRUE;
}

static void
no_more_pads (GstElement *src, gpointer user_data)
{
  Decode *d = user_data;

  if (!g_atomic_int_get (&d->linked))
    gst_element_post_message (src, gst_message_new_application (
        GST_OBJECT (src), gst_structure_new_empty ("th-no-audio")));
}

static GstFlowReturn
new_sample (GstAppSink *sink, gpointer user_data)
{
  Decode *d = user_data;
  g_autoptr (GstSample) sample = gst_app_sink_pull_sample (sink);
  GstBuffer *buf;
  GstMapInfo map;

  if (sample == NULL)
    return GST_FLOW_EOS;
  buf = gst_sample_get_buffer (sample);
  if (buf && d->data->len == 0 && d->first_time < 0 && GST_BUFFER_PTS_IS_VALID (buf)) {
    const GstSegment *seg = gst_sample_get_segment (sample);
    guint64 t = seg ? gst_segment_to_stream_time (seg, GST_FORMAT_TIME, GST_BUFFER_PTS (buf))
                    : GST_BUFFER_PTS (buf);
    if (t != GST_CLOCK_TIME_NONE)
      d->first_time = (gint64) t;
  }
  if (buf && gst_buffer_map (buf, &map, GST_MAP_READ)) {
    g_byte_array_append (d->data, map.data, (guint) map.size);
    gst_buffer_unmap (buf, &map);
  }
  return GST_FLOW_OK;
}

static GstElement *
make (const char *factory, GError **error)
{
  GstElement *e = gst_element_factory_make (factory, NULL);

  if (e == NULL)
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_INIT,
                 "the GStreamer element \"%s\" is missing (gstreamer1.0-plugins-base)",
                 factory);
  return e;
}

gboolean
th_media_audio_init (GError **error)
{
  static GMutex lock;
  GError *local = NULL;
  gboolean ok = TRUE;

  g_mutex_lock (&lock);
  if (!gst_is_initialized () && !gst_init_check (NULL, NULL, &local)) {
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_INIT,
                 "GStreamer could not be initialized: %s", local->message);
    g_error_free (local);
    ok = FALSE;
  }
  g_mutex_unlock (&lock);
  return ok;
}

gboolean
th_media_audio_decode (const char *location, guint rate, ThMediaAudioFormat format,
                       gpointer *samples, gsize *n_samples, GError **error)
{
  return th_media_audio_decode_timed (location, rate, format, samples, n_samples, NULL, error);
}

gboolean
th_media_audio_decode_timed (const char *location, guint rate, ThMediaAudioFormat format,
                             gpointer *samples, gsize *n_samples, gint64 *first_time,
                             GError **error)
{
  g_autofree char *uri = NULL;
  GError *local = NULL;
  Decode d = { .first_time = -1 };
  GstElement *src, *resample, *filter, *sink;
  g_autoptr (GstCaps) caps = NULL;
  g_autoptr (GstCaps) raw = NULL;
  g_autoptr (GstBus) bus = NULL;
  gboolean ok = FALSE, done = FALSE;
  gsize width = format == TH_MEDIA_AUDIO_S16 ? 2 : 4;

  g_return_val_if_fail (location != NULL && samples != NULL && n_samples != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (rate < 1000 || rate > 768000) {
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_DECODE,
                 "cannot decode to %u Hz", rate);
    return FALSE;
  }
  if (!th_media_audio_init (error))
    return FALSE;
  if (gst_uri_is_valid (location)) {
    uri = g_strdup (location);
  } else {
    if (!g_file_test (location, G_FILE_TEST_EXISTS)) {
      g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_NOT_FOUND,
                   "%s: no such file", location);
      return FALSE;
    }
    if (g_file_test (location, G_FILE_TEST_IS_DIR)) {
      g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_DECODE,
                   "%s: is a directory, not a recording", location);
      return FALSE;
    }
    uri = gst_filename_to_uri (location, &local);
    if (uri == NULL) {
      g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_NOT_FOUND, "%s: %s",
                   location, local->message);
      g_error_free (local);
      return FALSE;
    }
  }

  d.pipeline = gst_pipeline_new (NULL);
  if (!(src = make ("uridecodebin", error)) || !(d.convert = make ("audioconvert", error)) ||
      !(resample = make ("audioresample", error)) || !(filter = make ("capsfilter", error)) ||
      !(sink = make ("appsink", error))) {
    /* what was made is floating: the pipeline owns nothing of it yet */
    gst_object_unref (d.pipeline);
    return FALSE;
  }
  /* stop at raw audio and leave the other streams (video) undecoded */
  raw = gst_caps_new_empty_simple ("audio/x-raw");
  g_object_set (src, "uri", uri, "caps", raw, NULL);
  caps = gst_caps_new_simple ("audio/x-raw",
                              "format", G_TYPE_STRING,
                              format == TH_MEDIA_AUDIO_S16 ? GST_AUDIO_NE (S16) : GST_AUDIO_NE (F32),
                              "layout", G_TYPE_STRING, "interleaved",
                              "channels", G_TYPE_INT, 1,
                              "rate", G_TYPE_INT, (int) rate, NULL);
  g_object_set (filter, "caps", caps, NULL);
  g_object_set (sink, "sync", FALSE, "emit-signals", FALSE, NULL);
  gst_bin_add_many (GST_BIN (d.pipeline), src, d.convert, resample, filter, sink, NULL);
  if (!gst_element_link_many (d.convert, resample, filter, sink, NULL)) {
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_INIT,
                 "cannot link audioconvert ! audioresample ! appsink");
    gst_object_unref (d.pipeline);
    return FALSE;
  }
  {
    GstAppSinkCallbacks cb = { 0 };
    cb.new_sample = new_sample;
    gst_app_sink_set_callbacks (GST_APP_SINK (sink), &cb, &d, NULL);
  }
  d.path[0] = sink;
  d.path[1] = filter;
  d.path[2] = resample;
  d.path[3] = d.convert;
  d.data = g_byte_array_new ();
  g_signal_connect (src, "pad-added", G_CALLBACK (pad_added), &d);
  g_signal_connect (src, "no-more-pads", G_CALLBACK (no_more_pads), &d);

  bus = gst_element_get_bus (d.pipeline);
  if (gst_element_set_state (d.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    /* the error is on the bus, below */
  }
  while (!done) {
    g_autoptr (GstMessage) msg = gst_bus_timed_pop_filtered (
        bus, GST_CLOCK_TIME_NONE,
        GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_APPLICATION);
    if (msg == NULL)
      break;
    switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_EOS:
      ok = TRUE;
      done = TRUE;
      break;
    case GST_MESSAGE_APPLICATION:
      if (gst_message_has_name (msg, "th-no-audio")) {
        g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_NO_AUDIO,
                     "%s: the recording has no audio stream", location);
        done = TRUE;
      }
      break;
    case GST_MESSAGE_ERROR: {
      g_autoptr (GError) gerr = NULL;
      g_autofree char *dbg = NULL;
      int code = TH_MEDIA_AUDIO_ERROR_DECODE;
      gst_message_parse_error (msg, &gerr, &dbg);
      if (g_error_matches (gerr, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND) ||
          g_error_matches (gerr, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_READ))
        code = TH_MEDIA_AUDIO_ERROR_NOT_FOUND;
      if (!d.linked && g_error_matches (gerr, GST_STREAM_ERROR, GST_STREAM_ERROR_FAILED) &&
          dbg && strstr (dbg, "not-linked"))
        code = TH_MEDIA_AUDIO_ERROR_NO_AUDIO;
      g_set_error (error, TH_MEDIA_AUDIO_ERROR, code, "%s: %s", location,
                   code == TH_MEDIA_AUDIO_ERROR_NO_AUDIO ? "the recording has no audio stream"
                                                         : gerr->message);
      done = TRUE;
      break;
    }
    default:
      break;
    }
  }
  gst_element_set_state (d.pipeline, GST_STATE_NULL);
  gst_object_unref (d.pipeline);

  if (ok && !d.linked) {
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_NO_AUDIO,
                 "%s: the recording has no audio stream", location);
    ok = FALSE;
  }
  if (ok && d.data->len < width) {
    g_set_error (error, TH_MEDIA_AUDIO_ERROR, TH_MEDIA_AUDIO_ERROR_NO_AUDIO,
                 "%s: the audio stream holds no samples", location);
    ok = FALSE;
  }
  if (!ok) {
    g_byte_array_unref (d.data);
    return FALSE;
  }
  *n_samples = d.data->len / width;
  *samples = g_byte_array_free (d.data, FALSE);
  if (first_time != NULL)
    *first_time = d.first_time;
  return TRUE;
}

gboolean
th_media_audio_decode_float (const char *location, guint rate, float **samples,
                             gsize *n_samples, GError **error)
{
  return th_media_audio_decode (location, rate, TH_MEDIA_AUDIO_F32, (gpointer *) samples,
                                n_samples, error);
}
