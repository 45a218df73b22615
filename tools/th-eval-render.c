/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval-render.c: a held-out sentence through the real elements, into a file
 * (th-eval --video; see th-eval-video.h). The pipeline is built from objects:
 *
 *   phonemesrc location=TIMING whole-utterances=true ─phonemes─ queue ─ unitselect ─┐
 *              └─audio─ fakesink                               mouthcompositor ─ videoconvert ─ x264enc ─ matroskamux ─ filesink
 *   speakersrc ─ queue ───────────────────────────────────────┘
 */
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <string.h>

#include "th-eval-video.h"
#include "th-timing.h"

void
th_eval_video_sentence_clear (ThEvalVideoSentence *s)
{
  g_clear_pointer (&s->name, g_free);
  g_clear_pointer (&s->recording, g_free);
  g_clear_pointer (&s->phonemes, g_free);
  s->n_frames = 0;
}

char *
th_eval_video_find_recording (const char *dir, const char *id)
{
  static const char *const subdirs[] = { "", "video" };
  static const char *const exts[] = { "mpg", "mkv", "mp4", "avi", "mov", "webm", "mpeg" };
  for (guint d = 0; d < G_N_ELEMENTS (subdirs); d++)
    for (guint e = 0; e < G_N_ELEMENTS (exts); e++) {
      g_autofree char *name = g_strdup_printf ("%s.%s", id, exts[e]);
      char *path = g_build_filename (dir, subdirs[d], name, NULL);
      if (g_file_test (path, G_FILE_TEST_IS_REGULAR))
        return path;
      g_free (path);
    }
  return NULL;
}

/* The frames' labels as runs of phonemes: a boundary on each frame edge, so
 * sampling at frame middles (unitselect, th_timing_sample_frames) gives the labels
 * back exactly. */
static ThTiming *
timing_from_labels (const ThEvalVideoSentence *s, int fps_n, int fps_d, GError **error)
{
  g_autoptr (ThTiming) t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_INTERNAL);
  for (guint i = 0; i < s->n_frames;) {
    guint j = i;
    while (j < s->n_frames && s->phonemes[j] == s->phonemes[i])
      j++;
    if (s->phonemes[i] != TH_PH_SIL) {
      gint64 start = th_frame_time (i, fps_n, fps_d), end = th_frame_time (j, fps_n, fps_d);
      if (!th_timing_append (t, start, end - start, th_phoneme_name (s->phonemes[i]), 0, error))
        return NULL;
    }
    i = j;
  }
  /* the sentence's trailing silence: a pause segment to the last frame's end */
  {
    gint64 end = th_timing_end (t), last = th_frame_time (s->n_frames, fps_n, fps_d);
    if (last > end && !th_timing_append (t, end, last - end, "SIL", 0, error))
      return NULL;
  }
  return g_steal_pointer (&t);
}

static gboolean
set_props (GstBin *bin, const char *const *props, GError **error)
{
  for (guint i = 0; props && props[i]; i++) {
    const char *dot = strchr (props[i], '.'), *eq = strchr (props[i], '=');
    g_autofree char *name = NULL, *prop = NULL;
    g_autoptr (GstElement) e = NULL;
    if (!dot || !eq || eq < dot) {
      g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                   "\"%s\": expected ELEMENT.PROPERTY=VALUE", props[i]);
      return FALSE;
    }
    name = g_strndup (props[i], dot - props[i]);
    prop = g_strndup (dot + 1, eq - dot - 1);
    e = gst_bin_get_by_name (bin, name);
    if (!e || !g_object_class_find_property (G_OBJECT_GET_CLASS (e), prop)) {
      g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                   "\"%s\": no element %s with a property %s", props[i], name, prop);
      return FALSE;
    }
    gst_util_set_object_arg (G_OBJECT (e), prop, eq + 1);
  }
  return TRUE;
}

static GstElement *
make (GstBin *bin, const char *factory, const char *name, GError **error)
{
  GstElement *e = gst_element_factory_make (factory, name);
  if (!e) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_MISSING_PLUGIN,
                 "GStreamer element %s is missing (the talkinghead plugin of this build, or "
                 "gstreamer1.0-plugins-good/-ugly)", factory);
    return NULL;
  }
  gst_bin_add (bin, e);
  return e;
}

gboolean
th_eval_video_render (const char *database, const ThEvalVideoSentence *s, int fps_n, int fps_d,
                      const char *const *props, const char *out_path, GError **error)
{
  g_autoptr (ThTiming) timing = timing_from_labels (s, fps_n, fps_d, error);
  g_autofree char *dir = NULL, *timing_path = NULL;
  g_autoptr (GstElement) pipeline = NULL;
  g_autoptr (GstBus) bus = NULL;
  g_autoptr (GstMessage) msg = NULL;
  GstBin *bin;
  GstElement *src, *pq, *sel, *bg, *bq, *comp, *conv, *caps, *enc, *mux, *sink, *asink;
  gboolean ok = FALSE;

  if (!timing)
    return FALSE;
  dir = g_dir_make_tmp ("th-eval-XXXXXX", error);
  if (!dir)
    return FALSE;
  timing_path = g_build_filename (dir, "timing.json", NULL);
  if (!th_timing_write_file (timing, timing_path, "json", error))
    goto out;

  pipeline = gst_pipeline_new ("th-eval-render");
  bin = GST_BIN (pipeline);
  if (!(src = make (bin, "phonemesrc", "phonemesrc", error))
      || !(pq = make (bin, "queue", NULL, error))
      || !(sel = make (bin, "unitselect", "unitselect", error))
      || !(bg = make (bin, "speakersrc", "speakersrc", error))
      || !(bq = make (bin, "queue", NULL, error))
      || !(comp = make (bin, "mouthcompositor", "mouthcompositor", error))
      || !(conv = make (bin, "videoconvert", NULL, error))
      || !(caps = make (bin, "capsfilter", NULL, error))
      || !(enc = make (bin, "x264enc", "x264enc", error))
      || !(mux = make (bin, "matroskamux", NULL, error))
      || !(sink = make (bin, "filesink", NULL, error))
      || !(asink = make (bin, "fakesink", NULL, error)))
    goto out;
  g_object_set (src, "location", timing_path, NULL);
  g_object_set (sel, "database", database, NULL);
  g_object_set (bg, "database", database, NULL);
  g_object_set (comp, "database", database, NULL);
  g_object_set (asink, "sync", FALSE, NULL);
  {
    g_autoptr (GstCaps) c = gst_caps_from_string ("video/x-raw,format=I420");
    g_object_set (caps, "caps", c, NULL);
  }
  /* th-say's settings, so the frames are what a viewer of th-say's files sees:
   * the utterance's phonemes at once and searched whole, as the talkinghead bin
   * does (--set phonemesrc.whole-utterances=false measures the streamed search) */
  g_object_set (src, "whole-utterances", TRUE, NULL);
  gst_util_set_object_arg (G_OBJECT (enc), "speed-preset", "veryfast");
  gst_util_set_object_arg (G_OBJECT (enc), "tune", "zerolatency");
  g_object_set (enc, "key-int-max", 50, NULL);
  g_object_set (sink, "location", out_path, NULL);
  if (!set_props (bin, props, error))
    goto out;

  if (!gst_element_link_pads (src, "phonemes", pq, "sink") || !gst_element_link (pq, sel)
      || !gst_element_link_pads (sel, "src", comp, "units")
      || !gst_element_link (bg, bq) || !gst_element_link_pads (bq, "src", comp, "video")
      || !gst_element_link_many (comp, conv, caps, enc, mux, sink, NULL)
      || !gst_element_link_pads (src, "audio", asink, "sink")) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_NEGOTIATION,
                 "cannot link the rendering pipeline");
    goto out;
  }

  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    bus = gst_element_get_bus (pipeline);
    msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  } else {
    bus = gst_element_get_bus (pipeline);
    msg = gst_bus_timed_pop_filtered (bus, 120 * GST_SECOND, GST_MESSAGE_ERROR | GST_MESSAGE_EOS);
  }
  if (!msg) {
    g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_STATE_CHANGE,
                 "rendering %s did not finish within 120 s", s->name);
  } else if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    g_autoptr (GError) e = NULL;
    gst_message_parse_error (msg, &e, NULL);
    g_set_error (error, e->domain, e->code, "rendering %s: %s", s->name, e->message);
  } else {
    ok = TRUE;
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);

out:
  if (timing_path)
    g_unlink (timing_path);
  g_rmdir (dir);
  return ok;
}
