/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-bench-live: live latency from "say" to the first speaking frame at the sink.
 *
 *   th-bench-live [--database DB] [--text TEXT] [--repeat N] [--streamed]
 *
 * A live talkinghead bin (is-live=true) runs into an appsink (video) and a fakesink
 * (audio), both sync=true, as a window or an RTP sender would. After a second of
 * idle head the program emits "say" and notes the wall-clock time (monotonic) and
 * the pipeline's running time. A pad probe on unitselect's src pad (inside the bin)
 * finds the first unit record after the say that is not the rest mouth
 * (TH_MOUTH_UNIT_REST, lib/th-stream.h): its PTS is the first speaking frame. Its
 * latency is the wall-clock time at which the appsink receives the video frame of
 * that PTS (avsync keeps the timestamps; the sink waits for the clock), minus the
 * time of the say. Each run waits until the utterance ends ("phonemesrc-utterance-end")
 * and repeats.
 *
 * Reported per run and as the median: the latency; the part of it that is the
 * speech's own lead-in (first speaking frame's running time minus the say's: espeak's
 * leading pause is silent in the audio too, so it is no lag of the video); and the
 * lookahead's share: (lookahead + n) frames of unitselect, the delay the unit
 * search needs before it may decide a frame when phonemes stream in. The
 * talkinghead bin sends whole utterances (phonemesrc whole-utterances=true):
 * unitselect searches each at once and that share is 0; --streamed turns that off
 * and measures the bounded lookahead instead. Target (issue 15): a median of at
 * most 150 ms with whole utterances, 250 ms plus the lookahead streamed.
 *
 * Without --database it uses the default speaker (th-say --default-speaker, made
 * on first use, cached). GST_PLUGIN_PATH must name the plugin (build/plugins).
 */
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <stdio.h>
#include <string.h>

#include "th-stream.h"

typedef struct {
  GMutex lock;
  GMainLoop *loop;
  GstElement *pipeline, *head;
  /* per run, under lock */
  gboolean armed;              /* a say has been emitted, no speaking unit seen yet */
  GstClockTime say_rt;         /* running time at the say */
  gint64 say_wall;             /* g_get_monotonic_time at the say, us */
  GstClockTime unit_pts;       /* PTS of the first speaking unit (running time) */
  gint64 frame_wall;           /* arrival of its frame at the sink */
  gboolean utterance_done;
  GstSegment unit_segment;
  gboolean failed;
} Bench;

static GstPadProbeReturn
on_unit (GstPad *pad, GstPadProbeInfo *info, gpointer data)
{
  Bench *b = data;

  if (GST_PAD_PROBE_INFO_TYPE (info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
    GstEvent *ev = GST_PAD_PROBE_INFO_EVENT (info);
    if (GST_EVENT_TYPE (ev) == GST_EVENT_SEGMENT) {
      g_mutex_lock (&b->lock);
      gst_event_copy_segment (ev, &b->unit_segment);
      g_mutex_unlock (&b->lock);
    }
    return GST_PAD_PROBE_OK;
  }
  {
    GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER (info);
    ThMouthUnitRecord rec;
    if (gst_buffer_extract (buf, 0, &rec, sizeof rec) != sizeof rec)
      return GST_PAD_PROBE_OK;
    g_mutex_lock (&b->lock);
    if (b->armed && !(rec.flags & TH_MOUTH_UNIT_REST) && rec.unit != TH_UNIT_REST) {
      GstClockTime rt = gst_segment_to_running_time (&b->unit_segment, GST_FORMAT_TIME,
                                                     GST_BUFFER_PTS (buf));
      if (GST_CLOCK_TIME_IS_VALID (rt) && rt >= b->say_rt) {
        b->unit_pts = rt;
        b->armed = FALSE;
      }
    }
    g_mutex_unlock (&b->lock);
  }
  return GST_PAD_PROBE_OK;
}

static GstFlowReturn
on_sample (GstAppSink *sink, gpointer data)
{
  Bench *b = data;
  GstSample *s = gst_app_sink_pull_sample (sink);
  gint64 now = g_get_monotonic_time ();
  GstBuffer *buf;
  const GstSegment *seg;

  if (s == NULL)
    return GST_FLOW_EOS;
  buf = gst_sample_get_buffer (s);
  seg = gst_sample_get_segment (s);
  g_mutex_lock (&b->lock);
  if (GST_CLOCK_TIME_IS_VALID (b->unit_pts) && b->frame_wall == 0 && buf && seg) {
    GstClockTime rt = gst_segment_to_running_time (seg, GST_FORMAT_TIME, GST_BUFFER_PTS (buf));
    GstClockTime dur = GST_BUFFER_DURATION_IS_VALID (buf) ? GST_BUFFER_DURATION (buf) : 0;
    /* the frame that shows the unit: its span contains the unit's start */
    if (GST_CLOCK_TIME_IS_VALID (rt) && rt + MAX (dur, 1) > b->unit_pts)
      b->frame_wall = now;
  }
  g_mutex_unlock (&b->lock);
  gst_sample_unref (s);
  return GST_FLOW_OK;
}

static gboolean
on_bus (GstBus *bus, GstMessage *msg, gpointer data)
{
  Bench *b = data;
  switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_ERROR: {
      g_autoptr (GError) err = NULL;
      gst_message_parse_error (msg, &err, NULL);
      g_printerr ("th-bench-live: %s\n", err->message);
      b->failed = TRUE;
      g_main_loop_quit (b->loop);
      break;
    }
    case GST_MESSAGE_ELEMENT:
      if (gst_message_has_name (msg, "phonemesrc-utterance-end")) {
        g_mutex_lock (&b->lock);
        b->utterance_done = TRUE;
        g_mutex_unlock (&b->lock);
      }
      break;
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

static GstElement *
find_child (GstBin *bin, const char *factory)
{
  GstIterator *it = gst_bin_iterate_recurse (bin);
  GValue v = G_VALUE_INIT;
  GstElement *found = NULL;
  while (!found && gst_iterator_next (it, &v) == GST_ITERATOR_OK) {
    GstElement *e = g_value_get_object (&v);
    GstElementFactory *f = gst_element_get_factory (e);
    if (f && g_str_equal (GST_OBJECT_NAME (f), factory))
      found = gst_object_ref (e);
    g_value_reset (&v);
  }
  g_value_unset (&v);
  gst_iterator_free (it);
  return found;
}

static GstClockTime
running_time (GstElement *pipeline)
{
  GstClock *clock = gst_element_get_clock (pipeline);
  GstClockTime t;
  if (clock == NULL)
    return GST_CLOCK_TIME_NONE;
  t = gst_clock_get_time (clock) - gst_element_get_base_time (pipeline);
  gst_object_unref (clock);
  return t;
}

/* Runs the main loop for MS milliseconds (or until COND is TRUE, checked every 5 ms). */
static void
spin (Bench *b, guint ms, gboolean *cond)
{
  gint64 end = g_get_monotonic_time () + (gint64) ms * 1000;
  while (g_get_monotonic_time () < end && !b->failed) {
    gboolean done = FALSE;
    g_main_context_iteration (NULL, FALSE);
    if (cond) {
      g_mutex_lock (&b->lock);
      done = *cond;
      g_mutex_unlock (&b->lock);
    }
    if (done)
      break;
    g_usleep (2000);
  }
}

static char *
default_speaker (GError **error)
{
  g_autofree char *self = g_file_read_link ("/proc/self/exe", NULL);
  g_autofree char *dir = self ? g_path_get_dirname (self) : g_strdup (".");
  g_autofree char *say = g_build_filename (dir, "th-say", NULL);
  char *argv[] = { say, "--default-speaker", NULL };
  g_autofree char *out = NULL;
  int status;
  if (!g_spawn_sync (NULL, argv, NULL, G_SPAWN_DEFAULT, NULL, NULL, &out, NULL, &status, error)
      || !g_spawn_check_wait_status (status, error))
    return NULL;
  return g_strdup (g_strstrip (out));
}

static int
compare_double (gconstpointer a, gconstpointer b)
{
  double x = *(const double *) a, y = *(const double *) b;
  return (x > y) - (x < y);
}

int
main (int argc, char **argv)
{
  g_autofree char *database = NULL, *text = NULL;
  int repeat = 5;
  gboolean streamed = FALSE;
  GOptionEntry entries[] = {
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &database,
      "Speaker database (default: the default speaker)", "DB" },
    { "text", 't', 0, G_OPTION_ARG_STRING, &text, "What to say (\"Hello there.\")", "TEXT" },
    { "repeat", 'r', 0, G_OPTION_ARG_INT, &repeat, "Runs (5)", "N" },
    { "streamed", 0, 0, G_OPTION_ARG_NONE, &streamed,
      "Phonemes streamed in when due (phonemesrc whole-utterances=false): the lookahead applies",
      NULL },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("- live latency from say to the "
                                                         "first speaking frame");
  g_autoptr (GError) error = NULL;
  GstElement *vq, *aq, *vsink, *asink;
  Bench b = { 0 };
  GstElement *units, *sink;
  GstPad *pad;
  GstBus *bus;
  guint lookahead = 0, n_ctx = 0, fps_n = 25;
  double lat[64], lead[64], sinklat[64];
  int done = 0;
  GstClockTime min_lat = 0, max_lat = 0;
  gboolean live, whole = FALSE;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("th-bench-live: %s\n", error->message);
    return 2;
  }
  if (repeat < 1 || repeat > 64) {
    g_printerr ("th-bench-live: --repeat 1..64\n");
    return 2;
  }
  if (text == NULL)
    text = g_strdup ("Hello there.");
  if (database == NULL && (database = default_speaker (&error)) == NULL) {
    g_printerr ("th-bench-live: no default speaker: %s\n", error->message);
    return 1;
  }
  /* built from elements: the database path goes into a property as it is (a
   * launch description would need escaping, which breaks non-ASCII paths) */
  b.pipeline = gst_pipeline_new ("th-bench-live");
  b.head = gst_element_factory_make ("talkinghead", "th");
  vq = gst_element_factory_make ("queue", NULL);
  aq = gst_element_factory_make ("queue", NULL);
  vsink = gst_element_factory_make ("appsink", "v");
  asink = gst_element_factory_make ("fakesink", NULL);
  if (!b.head || !vq || !aq || !vsink || !asink) {
    g_printerr ("th-bench-live: an element is missing (talkinghead: is GST_PLUGIN_PATH set?)\n");
    return 1;
  }
  g_object_set (b.head, "is-live", TRUE, "database", database, NULL);
  g_object_set (vsink, "sync", TRUE, "emit-signals", FALSE, NULL);
  g_object_set (asink, "sync", TRUE, NULL);
  gst_bin_add_many (GST_BIN (b.pipeline), b.head, vq, aq, vsink, asink, NULL);
  if (!gst_element_link_pads (b.head, "video", vq, "sink") || !gst_element_link (vq, vsink)
      || !gst_element_link_pads (b.head, "audio", aq, "sink") || !gst_element_link (aq, asink)) {
    g_printerr ("th-bench-live: cannot link the pipeline\n");
    return 1;
  }
  gst_object_ref (b.head);
  g_mutex_init (&b.lock);
  b.loop = g_main_loop_new (NULL, FALSE);
  b.unit_pts = GST_CLOCK_TIME_NONE;
  gst_segment_init (&b.unit_segment, GST_FORMAT_TIME);
  units = find_child (GST_BIN (b.head), "unitselect");
  if (units == NULL) {
    g_printerr ("th-bench-live: no unitselect in the talkinghead bin\n");
    return 1;
  }
  g_object_get (units, "lookahead", &lookahead, "n", &n_ctx, NULL);
  {
    GstElement *src = find_child (GST_BIN (b.head), "phonemesrc");
    if (src == NULL) {
      g_printerr ("th-bench-live: no phonemesrc in the talkinghead bin\n");
      return 1;
    }
    if (streamed)
      g_object_set (src, "whole-utterances", FALSE, NULL);
    g_object_get (src, "whole-utterances", &whole, NULL);
    gst_object_unref (src);
  }
  /* whole utterances are searched at once: no lookahead to wait for */
  if (whole)
    lookahead = n_ctx = 0;
  pad = gst_element_get_static_pad (units, "src");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM,
                     on_unit, &b, NULL);
  gst_object_unref (pad);
  sink = gst_bin_get_by_name (GST_BIN (b.pipeline), "v");
  {
    GstAppSinkCallbacks cb = { .new_sample = on_sample };
    gst_app_sink_set_callbacks (GST_APP_SINK (sink), &cb, &b, NULL);
  }
  bus = gst_element_get_bus (b.pipeline);
  gst_bus_add_watch (bus, on_bus, &b);
  if (gst_element_set_state (b.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    GstMessage *m = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (m) {
      g_autoptr (GError) err = NULL;
      gst_message_parse_error (m, &err, NULL);
      g_printerr ("th-bench-live: %s\n", err->message);
      gst_message_unref (m);
    } else {
      g_printerr ("th-bench-live: the pipeline does not start\n");
    }
    return 1;
  }
  spin (&b, 1500, NULL);   /* settle: the idle head runs */
  {
    GstQuery *q = gst_query_new_latency ();
    if (gst_element_query (b.pipeline, q))
      gst_query_parse_latency (q, &live, &min_lat, &max_lat);
    gst_query_unref (q);
  }

  printf ("th-bench-live: %s, \"%s\", %s: lookahead %u + n %u frames = %u ms at %u fps; "
          "pipeline latency %.0f ms\n", database, text,
          whole ? "whole utterances" : "streamed phonemes", lookahead, n_ctx,
          (lookahead + n_ctx) * 1000 / fps_n, fps_n, min_lat / 1e6);
  printf ("  %-4s %12s %14s %16s\n", "run", "latency ms", "lead-in ms", "after lead-in ms");
  for (int i = 0; i < repeat && !b.failed; i++) {
    gboolean got = FALSE;
    g_mutex_lock (&b.lock);
    b.unit_pts = GST_CLOCK_TIME_NONE;
    b.frame_wall = 0;
    b.utterance_done = FALSE;
    b.say_wall = g_get_monotonic_time ();
    b.say_rt = running_time (b.pipeline);
    b.armed = TRUE;
    g_mutex_unlock (&b.lock);
    g_signal_emit_by_name (b.head, "say", text);
    {
      gint64 end = g_get_monotonic_time () + 5 * G_USEC_PER_SEC;
      while (g_get_monotonic_time () < end && !b.failed) {
        spin (&b, 5, NULL);
        g_mutex_lock (&b.lock);
        got = b.frame_wall != 0;
        g_mutex_unlock (&b.lock);
        if (got)
          break;
      }
    }
    if (!got) {
      g_printerr ("th-bench-live: run %d: no speaking frame within 5 s\n", i + 1);
      b.failed = TRUE;
      break;
    }
    lat[done] = (b.frame_wall - b.say_wall) / 1000.0;
    lead[done] = (double) (b.unit_pts - b.say_rt) / 1e6;
    sinklat[done] = lat[done] - lead[done];
    printf ("  %-4d %12.1f %14.1f %16.1f\n", i + 1, lat[done], lead[done], sinklat[done]);
    done++;
    spin (&b, 10000, &b.utterance_done);
    spin (&b, 500, NULL);
  }
  if (done > 0) {
    double la = (lookahead + n_ctx) * 1000.0 / fps_n;
    double target = whole ? 150 : 250 + la;
    qsort (lat, done, sizeof (double), compare_double);
    qsort (lead, done, sizeof (double), compare_double);
    qsort (sinklat, done, sizeof (double), compare_double);
    printf ("median: latency %.1f ms (lead-in %.1f ms, after it %.1f ms); lookahead share "
            "%.0f ms; target <= %.0f ms%s: %s\n",
            lat[done / 2], lead[done / 2], sinklat[done / 2], la, target,
            whole ? "" : " (250 ms + lookahead)", lat[done / 2] <= target ? "PASS" : "FAIL");
  }
  gst_element_set_state (b.pipeline, GST_STATE_NULL);
  gst_bus_remove_watch (bus);
  gst_object_unref (bus);
  gst_object_unref (sink);
  gst_object_unref (units);
  gst_object_unref (b.head);
  gst_object_unref (b.pipeline);
  g_main_loop_unref (b.loop);
  g_mutex_clear (&b.lock);
  return b.failed || done == 0 ? 1 : 0;
}
