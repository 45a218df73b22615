/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mkv-writer.c: appsrc ! avenc_ffv1 / flacenc ! matroskamux ! filesink. */
#include "th-mkv-writer.h"

#include "th-atomic-file.h"

#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <string.h>

struct _ThMkvWriter {
  ThAtomicFile *file; /* the muxer writes its temporary, renamed when the file is whole */
  GstElement *pipeline;
  GstAppSrc *video, *audio;
  guint width, height;
  int fps_n, fps_d;
  guint rate;
  guint64 frame;
  guint64 sample;
};

static gboolean
bus_error (ThMkvWriter *w, GError **error)
{
  g_autoptr (GstBus) bus = gst_element_get_bus (w->pipeline);
  g_autoptr (GstMessage) msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  if (msg) {
    gst_message_parse_error (msg, error, NULL);
    return TRUE;
  }
  return FALSE;
}

ThMkvWriter *
th_mkv_writer_new (const char *path, guint width, guint height, int fps_n, int fps_d,
                   guint sample_rate, GError **error)
{
  g_autofree char *desc = g_strdup_printf (
      "appsrc name=v format=time block=true max-bytes=%u "
      "caps=video/x-raw,format=BGRx,width=%u,height=%u,framerate=%d/%d "
      "! queue ! avenc_ffv1 ! queue ! matroskamux name=mux ! filesink name=sink "
      "appsrc name=a format=time block=true "
      "caps=audio/x-raw,format=S16LE,layout=interleaved,rate=%u,channels=1 "
      "! queue ! flacenc ! queue ! mux.",
      width * height * 4 * 4, width, height, fps_n, fps_d, sample_rate);
  ThAtomicFile *file = th_atomic_file_new (path, error);
  ThMkvWriter *w;
  GstElement *sink;

  if (file == NULL)
    return NULL;
  w = g_new0 (ThMkvWriter, 1);
  w->file = file;
  w->pipeline = gst_parse_launch (desc, error);
  if (w->pipeline == NULL || (error && *error)) {
    g_prefix_error (error, "cannot build the encoding pipeline (gstreamer1.0-libav and "
                           "gstreamer1.0-plugins-good installed?): ");
    if (w->pipeline)
      gst_object_unref (w->pipeline);
    th_atomic_file_abort (w->file);
    g_free (w);
    return NULL;
  }
  w->video = GST_APP_SRC (gst_bin_get_by_name (GST_BIN (w->pipeline), "v"));
  w->audio = GST_APP_SRC (gst_bin_get_by_name (GST_BIN (w->pipeline), "a"));
  sink = gst_bin_get_by_name (GST_BIN (w->pipeline), "sink");
  /* set apart from the description: any character may be in the path */
  g_object_set (sink, "location", th_atomic_file_get_tmp_path (w->file), NULL);
  gst_object_unref (sink);
  w->width = width;
  w->height = height;
  w->fps_n = fps_n;
  w->fps_d = fps_d;
  w->rate = sample_rate;
  if (gst_element_set_state (w->pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    if (!bus_error (w, error))
      g_set_error (error, GST_CORE_ERROR, GST_CORE_ERROR_STATE_CHANGE,
                   "cannot start writing %s", path);
    th_mkv_writer_free (w);
    return NULL;
  }
  return w;
}

gboolean
th_mkv_writer_push (ThMkvWriter *w, const guint8 *bgrx, const gint16 *samples, gsize n,
                    GError **error)
{
  gsize size = (gsize) w->width * w->height * 4;
  GstBuffer *vb = gst_buffer_new_memdup (bgrx, size);
  GstClockTime t0 = gst_util_uint64_scale (w->frame, GST_SECOND * w->fps_d, w->fps_n);
  GstClockTime t1 = gst_util_uint64_scale (w->frame + 1, GST_SECOND * w->fps_d, w->fps_n);

  GST_BUFFER_PTS (vb) = t0;
  GST_BUFFER_DURATION (vb) = t1 - t0;
  w->frame++;
  if (gst_app_src_push_buffer (w->video, vb) != GST_FLOW_OK)
    goto fail;
  if (n > 0) {
    GstBuffer *ab = gst_buffer_new_memdup (samples, n * sizeof (gint16));
    GstClockTime a0 = gst_util_uint64_scale (w->sample, GST_SECOND, w->rate);
    GstClockTime a1 = gst_util_uint64_scale (w->sample + n, GST_SECOND, w->rate);
    GST_BUFFER_PTS (ab) = a0;
    GST_BUFFER_DURATION (ab) = a1 - a0;
    w->sample += n;
    if (gst_app_src_push_buffer (w->audio, ab) != GST_FLOW_OK)
      goto fail;
  }
  return TRUE;

fail:
  if (!bus_error (w, error))
    g_set_error (error, GST_STREAM_ERROR, GST_STREAM_ERROR_FAILED, "encoding stopped");
  return FALSE;
}

gboolean
th_mkv_writer_finish (ThMkvWriter *w, GError **error)
{
  g_autoptr (GstBus) bus = gst_element_get_bus (w->pipeline);
  g_autoptr (GstMessage) msg = NULL;
  gboolean ok = TRUE;

  gst_app_src_end_of_stream (w->video);
  gst_app_src_end_of_stream (w->audio);
  msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE,
                                    GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  if (msg && GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    gst_message_parse_error (msg, error, NULL);
    ok = FALSE;
  }
  /* stopped first: filesink has closed the temporary when it is renamed */
  gst_element_set_state (w->pipeline, GST_STATE_NULL);
  if (ok) {
    ok = th_atomic_file_commit (w->file, error);
    w->file = NULL;
  }
  th_mkv_writer_free (w);
  return ok;
}

void
th_mkv_writer_free (ThMkvWriter *w)
{
  if (w == NULL)
    return;
  gst_element_set_state (w->pipeline, GST_STATE_NULL);
  th_atomic_file_abort (w->file); /* not finished: the target stays as it was */
  gst_object_unref (w->video);
  gst_object_unref (w->audio);
  gst_object_unref (w->pipeline);
  g_free (w);
}

static guint64
drain (GstElement *sink, gboolean audio)
{
  guint64 n = 0;
  for (;;) {
    GstSample *sample = NULL;
    /* NULL at the end; a timeout too, so a failed pipeline cannot hang us */
    g_signal_emit_by_name (sink, "try-pull-sample", (guint64) (10 * GST_SECOND), &sample);
    if (sample == NULL)
      return n;
    /* frames count one per buffer, audio by its S16 mono size */
    n += audio ? gst_buffer_get_size (gst_sample_get_buffer (sample)) / 2 : 1;
    gst_sample_unref (sample);
  }
}

typedef struct {
  GstElement *sink;
  gboolean audio;
  guint64 n;
} Drain;

static gpointer
drain_thread (gpointer data)
{
  Drain *d = data;
  d->n = drain (d->sink, d->audio);
  return NULL;
}

gboolean
th_mkv_count (const char *path, guint64 *frames, guint64 *samples, GError **error)
{
  /* fatal errors: without a decoder the sinks would wait for ever */
  GstElement *p = gst_parse_launch_full (
      "filesrc name=src ! matroskademux name=d "
      "d. ! queue ! avdec_ffv1 ! appsink name=v sync=false "
      "d. ! queue ! flacparse ! flacdec ! audioconvert ! audio/x-raw,format=S16LE,channels=1 "
      "! appsink name=a sync=false", NULL, GST_PARSE_FLAG_FATAL_ERRORS, error);
  GstElement *src;
  Drain v = { 0 }, a = { 0 };
  GThread *tv, *ta;
  gboolean ok = TRUE;

  if (p == NULL)
    return FALSE;
  src = gst_bin_get_by_name (GST_BIN (p), "src");
  g_object_set (src, "location", path, NULL);
  gst_object_unref (src);
  v.sink = gst_bin_get_by_name (GST_BIN (p), "v");
  a.sink = gst_bin_get_by_name (GST_BIN (p), "a");
  a.audio = TRUE;
  gst_element_set_state (p, GST_STATE_PLAYING);
  /* both sinks at once: the demuxer would stall one waiting on the other */
  tv = g_thread_new ("count-v", drain_thread, &v);
  ta = g_thread_new ("count-a", drain_thread, &a);
  g_thread_join (tv);
  g_thread_join (ta);
  {
    g_autoptr (GstBus) bus = gst_element_get_bus (p);
    g_autoptr (GstMessage) msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      gst_message_parse_error (msg, error, NULL);
      ok = FALSE;
    }
  }
  gst_element_set_state (p, GST_STATE_NULL);
  gst_object_unref (v.sink);
  gst_object_unref (a.sink);
  gst_object_unref (p);
  *frames = v.n;
  *samples = a.n;
  return ok;
}
