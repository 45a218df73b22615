/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-pipeline.c: talkinghead ! encoders ! muxer ! filesink, or a window. */
#include "th-say-pipeline.h"

#include <gio/gio.h>
#include <string.h>

static const ThSayContainer containers[] = {
  /* Opus before AAC in MP4: GStreamer 1.22's mp4mux writes no edit list for the
   * AAC encoder's delay (46 ms late in every player); its Opus header is
   * byte-swapped, which th-say repairs after writing (th-say-mp4.h) */
  { "mp4", "H.264 + Opus", { "x264enc", "openh264enc", NULL }, { "opusenc", "avenc_aac", NULL }, "mp4mux" },
  { "m4v", "H.264 + Opus", { "x264enc", "openh264enc", NULL }, { "opusenc", "avenc_aac", NULL }, "mp4mux" },
  /* MOV: qtmux has the same AAC delay and no Opus, so 16-bit PCM (identity: the raw
   * samples go to the muxer as they are) */
  { "mov", "H.264 + PCM", { "x264enc", "openh264enc", NULL }, { "identity", NULL }, "qtmux" },
  { "webm", "VP8 + Opus", { "vp8enc", NULL }, { "opusenc", "vorbisenc", NULL }, "webmmux" },
  { "mkv", "H.264 + Opus", { "x264enc", "vp8enc", NULL }, { "opusenc", "flacenc", NULL }, "matroskamux" },
};

const ThSayContainer *
th_say_container_for (const char *output, GError **error)
{
  g_autofree char *base = g_path_get_basename (output);
  const char *ext = strrchr (base, '.');

  for (gsize i = 0; ext && i < G_N_ELEMENTS (containers); i++)
    if (g_ascii_strcasecmp (ext + 1, containers[i].extension) == 0)
      return &containers[i];
  g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_SUPPORTED,
               "Unknown output format \"%s\": use .mp4 (H.264 + Opus), .webm (VP8 + Opus), "
               ".mkv (H.264 + Opus) or .mov (H.264 + PCM)", output);
  return NULL;
}

static const char *
first_available (const char *const *names)
{
  for (int i = 0; names[i]; i++) {
    GstElementFactory *f = gst_element_factory_find (names[i]);
    if (f) {
      gst_object_unref (f);
      return names[i];
    }
  }
  return NULL;
}

static gboolean
has_factory (const char *name)
{
  return first_available ((const char *const[]) { name, NULL }) != NULL;
}

const char *
th_say_window_sink (GError **error)
{
  const char *x11 = g_getenv ("DISPLAY"), *wayland = g_getenv ("WAYLAND_DISPLAY");

  if (wayland && *wayland && has_factory ("waylandsink"))
    return "waylandsink";
  if (x11 && *x11) {
    const char *sink = first_available ((const char *const[]) {
        "xvimagesink", "ximagesink", "glimagesink", NULL });
    if (sink)
      return sink;
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND,
                 "no video sink for the display %s (install gstreamer1.0-x): use -o FILE", x11);
    return NULL;
  }
  g_set_error_literal (error, G_IO_ERROR, G_IO_ERROR_NOT_CONNECTED,
                       "no display (neither DISPLAY nor WAYLAND_DISPLAY is set): use -o FILE");
  return NULL;
}

/* A new element of FACTORY, added to BIN; NULL with an error when it is missing. */
static GstElement *
add (GstBin *bin, const char *factory, const char *name, GError **error)
{
  GstElement *e = gst_element_factory_make (factory, name);
  if (!e) {
    if (error && !*error)
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND,
                   "the GStreamer element %s is missing (run scripts/setup.sh)", factory);
    return NULL;
  }
  gst_bin_add (bin, e);
  return e;
}

/* Links the CHAIN of elements (NULL-terminated) after the pad SRC_PAD of HEAD. */
static gboolean
link_chain (GstElement *head, const char *src_pad, GstElement **chain, GError **error)
{
  if (!gst_element_link_pads (head, src_pad, chain[0], NULL))
    goto fail;
  for (int i = 0; chain[i + 1]; i++)
    if (!gst_element_link (chain[i], chain[i + 1]))
      goto fail;
  return TRUE;
fail:
  g_set_error (error, G_IO_ERROR, G_IO_ERROR_FAILED,
               "cannot link the %s branch of the pipeline", src_pad);
  return FALSE;
}

/* Encoder settings: quality over size, and keyframes often enough to seek. */
static void
set_encoder_options (GstElement *enc, const char *factory)
{
  if (g_str_equal (factory, "x264enc")) {
    gst_util_set_object_arg (G_OBJECT (enc), "speed-preset", "veryfast");
    gst_util_set_object_arg (G_OBJECT (enc), "tune", "zerolatency");
    g_object_set (enc, "key-int-max", 50, NULL);
  } else if (g_str_equal (factory, "vp8enc")) {
    g_object_set (enc, "deadline", (gint64) 1, "cpu-used", 8, "target-bitrate", 1500000,
                  "keyframe-max-dist", 50, NULL);
  }
}

static gboolean
add_file_output (GstBin *bin, GstElement *head, const ThSayPipelineSpec *spec, GError **error)
{
  const ThSayContainer *c = spec->container;
  const char *venc_name = first_available (c->video), *aenc_name = first_available (c->audio);
  GstElement *v[6], *a[6], *mux, *sink;
  GstCaps *i420;

  if (!venc_name || !aenc_name || !has_factory (c->muxer)) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_SUPPORTED,
                 "No %s installed for .%s (wanted %s, %s and %s: run scripts/setup.sh)",
                 !venc_name ? "video encoder" : !aenc_name ? "audio encoder" : "muxer",
                 c->extension, c->video[0], c->audio[0], c->muxer);
    return FALSE;
  }
  mux = add (bin, c->muxer, "mux", error);
  sink = add (bin, "filesink", "sink", error);
  /* I420 from the head on: the speaker's frames are converted once each (and
   * kept) by speakersrc, the mouth is composited in I420, and the encoder gets
   * the frames as they are (videoconvert passes them through) */
  v[0] = add (bin, "capsfilter", "head-format", error);
  v[1] = add (bin, "queue", "video-queue", error);
  v[2] = add (bin, "videoconvert", NULL, error);
  v[3] = add (bin, venc_name, "video-encoder", error);
  v[4] = add (bin, "queue", NULL, error);
  v[5] = NULL;
  a[0] = add (bin, "queue", "audio-queue", error);
  a[1] = add (bin, "audioconvert", NULL, error);
  a[2] = add (bin, "audioresample", NULL, error);
  a[3] = add (bin, aenc_name, "audio-encoder", error);
  a[4] = add (bin, "queue", NULL, error);
  a[5] = NULL;
  if (!mux || !sink || !v[0] || !v[1] || !v[2] || !v[3] || !v[4] || !a[0] || !a[1] || !a[2]
      || !a[3] || !a[4])
    return FALSE;
  i420 = gst_caps_from_string ("video/x-raw,format=I420");
  g_object_set (v[0], "caps", i420, NULL);
  gst_caps_unref (i420);
  set_encoder_options (v[3], venc_name);
  /* any bytes of a file name, as they are */
  g_object_set (sink, "location", spec->location, NULL);
  if (!link_chain (head, "video", v, error) || !link_chain (head, "audio", a, error))
    return FALSE;
  if (!gst_element_link (v[4], mux) || !gst_element_link (a[4], mux)
      || !gst_element_link (mux, sink)) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_FAILED, "cannot link the muxer %s", c->muxer);
    return FALSE;
  }
  return TRUE;
}

static gboolean
add_window (GstBin *bin, GstElement *head, const ThSayPipelineSpec *spec, GError **error)
{
  GstElement *v[4], *a[5];

  v[0] = add (bin, "queue", "video-queue", error);
  v[1] = add (bin, "videoconvert", NULL, error);
  v[2] = add (bin, spec->video_sink, "video-sink", error);
  v[3] = NULL;
  a[0] = add (bin, "queue", "audio-queue", error);
  a[1] = add (bin, "audioconvert", NULL, error);
  a[2] = add (bin, "audioresample", NULL, error);
  a[3] = add (bin, "autoaudiosink", "audio-sink", error);
  a[4] = NULL;
  if (!v[0] || !v[1] || !v[2] || !a[0] || !a[1] || !a[2] || !a[3])
    return FALSE;
  return link_chain (head, "video", v, error) && link_chain (head, "audio", a, error);
}

GstElement *
th_say_pipeline_new (const ThSayPipelineSpec *spec, GstElement **head_out, GError **error)
{
  GstElement *pipeline = gst_pipeline_new ("th-say");
  GstElement *head = add (GST_BIN (pipeline), "talkinghead", "th", error);
  gboolean ok;

  if (!head) {
    gst_object_unref (pipeline);
    return NULL;
  }
  g_object_set (head, "database", spec->database, "is-live", spec->live, NULL);
  if (spec->voice)
    g_object_set (head, "language", spec->voice, NULL);
  if (spec->rate > 0)
    g_object_set (head, "rate", spec->rate, NULL);
  if (spec->text)
    g_object_set (head, "text", spec->text, NULL);
  if (spec->timing)
    g_object_set (head, "location", spec->timing, NULL);
  if (spec->audio)
    g_object_set (head, "audio-location", spec->audio, NULL);

  ok = spec->location ? add_file_output (GST_BIN (pipeline), head, spec, error)
                      : add_window (GST_BIN (pipeline), head, spec, error);
  if (!ok) {
    gst_object_unref (pipeline);
    return NULL;
  }
  *head_out = gst_object_ref (head);
  return pipeline;
}
