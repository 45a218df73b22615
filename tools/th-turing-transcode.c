/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-turing-transcode.c: a Turing-test clip as WebM (see th-turing-transcode.h).
 *
 *   filesrc VIDEO ─ decodebin ─video─ queue ─ videoconvert ─ videoscale ─ videorate ─ caps ─ vp8enc ─┐
 *   filesrc AUDIO ─ decodebin ─audio─ queue ─ audioconvert ─ audioresample ─ caps ─ opusenc ─────────webmmux ─ filesink
 *
 * The other streams of each file go to fakesinks.
 */
#include <gst/gst.h>
#include <string.h>

#include "th-turing-transcode.h"

typedef struct {
  GstElement *pipeline;
  GstElement *video_in, *audio_in; /* the first element of each branch */
  gboolean video_linked, audio_linked;
  int width, height;
} Transcode;

static GstElement *
make (GstBin *bin, const char *factory)
{
  GstElement *e = gst_element_factory_make (factory, NULL);
  if (e)
    gst_bin_add (bin, e);
  return e;
}

/* queue ! videoconvert ! videoscale ! videorate ! caps ! vp8enc, or the audio
 * counterpart; returns the first element, links the last to MUX. */
static GstElement *
make_branch (GstBin *bin, GstElement *mux, gboolean video, int width, int height)
{
  GstElement *chain[6];
  guint n = 0;
  GstCaps *caps;
  chain[n++] = make (bin, "queue");
  if (video) {
    chain[n++] = make (bin, "videoconvert");
    chain[n++] = make (bin, "videoscale");
    chain[n++] = make (bin, "videorate");
    caps = gst_caps_new_simple ("video/x-raw", "format", G_TYPE_STRING, "I420", "framerate",
                                GST_TYPE_FRACTION, 25, 1, "pixel-aspect-ratio",
                                GST_TYPE_FRACTION, 1, 1, NULL);
    if (width > 0 && height > 0)
      gst_caps_set_simple (caps, "width", G_TYPE_INT, width, "height", G_TYPE_INT, height, NULL);
  } else {
    chain[n++] = make (bin, "audioconvert");
    chain[n++] = make (bin, "audioresample");
    caps = gst_caps_new_simple ("audio/x-raw", "rate", G_TYPE_INT, 48000, "channels", G_TYPE_INT,
                                1, NULL);
  }
  chain[n] = make (bin, "capsfilter");
  if (chain[n])
    g_object_set (chain[n], "caps", caps, NULL);
  gst_caps_unref (caps);
  n++;
  chain[n] = make (bin, video ? "vp8enc" : "opusenc");
  if (chain[n] && video)
    /* a quality target rather than a bit rate, so a clip's detail is kept the same
     * way whichever source it came from; one thread: reproducible */
    g_object_set (chain[n], "end-usage", 2 /* cq */, "cq-level", 10, "target-bitrate", 2000000,
                  "deadline", (gint64) 1, "threads", 1, "keyframe-max-dist", 50, NULL);
  else if (chain[n])
    g_object_set (chain[n], "bitrate", 96000, NULL);
  n++;
  for (guint i = 0; i < n; i++)
    if (!chain[i])
      return NULL;
  for (guint i = 0; i + 1 < n; i++)
    if (!gst_element_link (chain[i], chain[i + 1]))
      return NULL;
  if (!gst_element_link (chain[n - 1], mux))
    return NULL;
  return chain[0];
}

static void
on_caps (GstPad *pad, GParamSpec *pspec, Transcode *t)
{
  g_autoptr (GstCaps) caps = gst_pad_get_current_caps (pad);
  if (caps && gst_caps_get_size (caps) > 0) {
    const GstStructure *s = gst_caps_get_structure (caps, 0);
    gst_structure_get_int (s, "width", &t->width);
    gst_structure_get_int (s, "height", &t->height);
  }
}

/* decodebin's new pad: the first video (of the video file) or audio (of the audio
 * file) stream into its branch, the rest into a fakesink. */
static void
on_pad_added (GstElement *decodebin, GstPad *pad, Transcode *t)
{
  g_autoptr (GstCaps) caps = gst_pad_get_current_caps (pad);
  const char *name = caps ? gst_structure_get_name (gst_caps_get_structure (caps, 0)) : "";
  gboolean from_video = GPOINTER_TO_INT (g_object_get_data (G_OBJECT (decodebin), "video"));
  gboolean from_audio = GPOINTER_TO_INT (g_object_get_data (G_OBJECT (decodebin), "audio"));
  GstElement *target = NULL;
  if (from_video && !t->video_linked && g_str_has_prefix (name, "video/")) {
    target = t->video_in;
    t->video_linked = TRUE;
  } else if (from_audio && !t->audio_linked && g_str_has_prefix (name, "audio/")) {
    target = t->audio_in;
    t->audio_linked = TRUE;
  }
  if (!target) {
    GstElement *sink = gst_element_factory_make ("fakesink", NULL);
    g_object_set (sink, "sync", FALSE, "async", FALSE, NULL);
    gst_bin_add (GST_BIN (t->pipeline), sink);
    gst_element_sync_state_with_parent (sink);
    target = sink;
  }
  {
    g_autoptr (GstPad) sinkpad = gst_element_get_static_pad (target, "sink");
    gst_pad_link (pad, sinkpad);
  }
}

/* A file without the stream it is read for would leave the muxer waiting forever. */
static void
on_no_more_pads (GstElement *decodebin, Transcode *t)
{
  gboolean from_video = GPOINTER_TO_INT (g_object_get_data (G_OBJECT (decodebin), "video"));
  gboolean from_audio = GPOINTER_TO_INT (g_object_get_data (G_OBJECT (decodebin), "audio"));
  if ((from_video && !t->video_linked) || (from_audio && !t->audio_linked))
    GST_ELEMENT_ERROR (decodebin, STREAM, FORMAT,
                       ("%s: no %s stream", (const char *) g_object_get_data (G_OBJECT (decodebin), "path"),
                        from_video && !t->video_linked ? "video" : "audio"), (NULL));
}

static gboolean
add_source (Transcode *t, const char *path, gboolean video, gboolean audio)
{
  GstElement *src = make (GST_BIN (t->pipeline), "filesrc");
  GstElement *dec = make (GST_BIN (t->pipeline), "decodebin");
  if (!src || !dec)
    return FALSE;
  g_object_set (src, "location", path, NULL);
  g_object_set_data_full (G_OBJECT (dec), "path", g_strdup (path), g_free);
  g_object_set_data (G_OBJECT (dec), "video", GINT_TO_POINTER (video));
  g_object_set_data (G_OBJECT (dec), "audio", GINT_TO_POINTER (audio));
  g_signal_connect (dec, "pad-added", G_CALLBACK (on_pad_added), t);
  g_signal_connect (dec, "no-more-pads", G_CALLBACK (on_no_more_pads), t);
  return gst_element_link (src, dec);
}

gboolean
th_turing_transcode (const char *video, const char *audio, const char *out, int width,
                     int height, int *out_width, int *out_height, GError **error)
{
  Transcode t = { 0 };
  GstElement *mux, *sink;
  g_autoptr (GstBus) bus = NULL;
  gboolean ok = FALSE;
  gboolean same = strcmp (video, audio) == 0;
  t.pipeline = gst_pipeline_new ("turing-clip");
  mux = make (GST_BIN (t.pipeline), "webmmux");
  sink = make (GST_BIN (t.pipeline), "filesink");
  if (!mux || !sink) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_MISSING_PLUGIN,
                 "webmmux or filesink missing (gstreamer1.0-plugins-good, -base)");
    goto out;
  }
  g_object_set (sink, "location", out, NULL);
  t.video_in = make_branch (GST_BIN (t.pipeline), mux, TRUE, width, height);
  t.audio_in = make_branch (GST_BIN (t.pipeline), mux, FALSE, 0, 0);
  if (!t.video_in || !t.audio_in || !gst_element_link (mux, sink)
      || !add_source (&t, video, TRUE, same) || (!same && !add_source (&t, audio, FALSE, TRUE))) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_MISSING_PLUGIN,
                 "cannot build the clip encoder (vp8enc, opusenc, decodebin: "
                 "gstreamer1.0-plugins-good, -base)");
    goto out;
  }
  {
    g_autoptr (GstPad) pad = gst_element_get_static_pad (t.video_in, "sink");
    g_autoptr (GstElement) enc = NULL;
    GstPad *encpad;
    /* the size written: the caps that reach the encoder */
    GstIterator *it = gst_bin_iterate_elements (GST_BIN (t.pipeline));
    GValue v = G_VALUE_INIT;
    while (gst_iterator_next (it, &v) == GST_ITERATOR_OK) {
      GstElement *e = g_value_get_object (&v);
      if (g_str_has_prefix (GST_OBJECT_NAME (e), "vp8enc"))
        enc = gst_object_ref (e);
      g_value_reset (&v);
    }
    g_value_unset (&v);
    gst_iterator_free (it);
    encpad = enc ? gst_element_get_static_pad (enc, "sink") : NULL;
    if (encpad) {
      g_signal_connect (encpad, "notify::caps", G_CALLBACK (on_caps), &t);
      gst_object_unref (encpad);
    }
  }
  bus = gst_element_get_bus (t.pipeline);
  if (gst_element_set_state (t.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_STATE_CHANGE, "%s: cannot start decoding",
                 video);
    goto out;
  }
  for (;;) {
    g_autoptr (GstMessage) msg = gst_bus_timed_pop_filtered (
        bus, 120 * GST_SECOND, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
    if (!msg) {
      g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_FAILED,
                   "%s: no end of stream after 120 s", out);
      break;
    }
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
      g_autoptr (GError) err = NULL;
      g_autofree char *dbg = NULL;
      gst_message_parse_error (msg, &err, &dbg);
      g_set_error (error, err->domain, err->code, "%s (from %s): %s", out,
                   GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)), err->message);
      break;
    }
    if (!t.video_linked || !t.audio_linked) {
      g_set_error (error, GST_STREAM_ERROR, GST_STREAM_ERROR_FORMAT, "%s has no %s stream",
                   t.video_linked ? audio : video, t.video_linked ? "audio" : "video");
      break;
    }
    ok = TRUE;
    break;
  }
out:
  gst_element_set_state (t.pipeline, GST_STATE_NULL);
  gst_object_unref (t.pipeline);
  if (ok && out_width)
    *out_width = t.width;
  if (ok && out_height)
    *out_height = t.height;
  return ok;
}

static gboolean
run_to_eos (GstElement *pipeline, const char *what, GError **error)
{
  g_autoptr (GstBus) bus = gst_element_get_bus (pipeline);
  g_autoptr (GstMessage) msg = NULL;
  gboolean ok = FALSE;
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_STATE_CHANGE, "%s: cannot start", what);
    return FALSE;
  }
  msg = gst_bus_timed_pop_filtered (bus, 120 * GST_SECOND, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  if (!msg)
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_FAILED, "%s: no end after 120 s", what);
  else if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    g_autoptr (GError) err = NULL;
    gst_message_parse_error (msg, &err, NULL);
    g_set_error (error, err->domain, err->code, "%s: %s", what, err->message);
  } else
    ok = TRUE;
  gst_element_set_state (pipeline, GST_STATE_NULL);
  return ok;
}

static void
on_audio_pad (GstElement *decodebin, GstPad *pad, GstElement *convert)
{
  g_autoptr (GstCaps) caps = gst_pad_get_current_caps (pad);
  g_autoptr (GstPad) sinkpad = gst_element_get_static_pad (convert, "sink");
  GstElement *pipeline = GST_ELEMENT (gst_element_get_parent (decodebin));
  if (caps && g_str_has_prefix (gst_structure_get_name (gst_caps_get_structure (caps, 0)), "audio/")
      && !gst_pad_is_linked (sinkpad))
    gst_pad_link (pad, sinkpad);
  else {
    GstElement *sink = gst_element_factory_make ("fakesink", NULL);
    g_autoptr (GstPad) fpad = gst_element_get_static_pad (sink, "sink");
    g_object_set (sink, "sync", FALSE, "async", FALSE, NULL);
    gst_bin_add (GST_BIN (pipeline), sink);
    gst_element_sync_state_with_parent (sink);
    gst_pad_link (pad, fpad);
  }
  gst_object_unref (pipeline);
}

gboolean
th_turing_extract_wav (const char *media, const char *wav, GError **error)
{
  g_autoptr (GstElement) pipeline = gst_pipeline_new ("turing-wav");
  GstElement *src = make (GST_BIN (pipeline), "filesrc");
  GstElement *dec = make (GST_BIN (pipeline), "decodebin");
  GstElement *conv = make (GST_BIN (pipeline), "audioconvert");
  GstElement *res = make (GST_BIN (pipeline), "audioresample");
  GstElement *caps = make (GST_BIN (pipeline), "capsfilter");
  GstElement *enc = make (GST_BIN (pipeline), "wavenc");
  GstElement *sink = make (GST_BIN (pipeline), "filesink");
  g_autoptr (GstCaps) c = NULL;
  if (!src || !dec || !conv || !res || !caps || !enc || !sink) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_MISSING_PLUGIN,
                 "decodebin, audioconvert or wavenc missing (gstreamer1.0-plugins-base, -good)");
    return FALSE;
  }
  c = gst_caps_new_simple ("audio/x-raw", "format", G_TYPE_STRING, "S16LE", "layout",
                           G_TYPE_STRING, "interleaved", "rate", G_TYPE_INT, 48000, "channels",
                           G_TYPE_INT, 1, NULL);
  g_object_set (caps, "caps", c, NULL);
  g_object_set (src, "location", media, NULL);
  g_object_set (sink, "location", wav, NULL);
  g_signal_connect (dec, "pad-added", G_CALLBACK (on_audio_pad), conv);
  if (!gst_element_link (src, dec) || !gst_element_link_many (conv, res, caps, enc, sink, NULL)) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_NEGOTIATION, "%s: cannot build the WAV writer",
                 media);
    return FALSE;
  }
  return run_to_eos (pipeline, media, error);
}
