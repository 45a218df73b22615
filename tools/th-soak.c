/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-soak: the live talking head for a long time, as a benchmark of memory and sync.
 *
 *   th-soak [--minutes 10] [--database DB] [--seed 1] [--every 30]
 *
 * A live talkinghead bin (is-live=true) runs into two appsinks (video, audio; both
 * sync=true, as a window or an RTP sender would). Every 1-3 s (random, --seed) it is
 * told to say one of a few sentences; one say in four is interrupted 0.3-1.5 s later.
 * Every --every seconds it prints the resident memory (RSS; its heap part RssAnon and
 * its file part RssFile, mostly the memory-mapped database, from /proc/self/status) and the
 * end of each stream so far (running time of the last buffer's end) and their
 * difference. At the end it sends EOS and prints the final A/V end difference, the
 * growth of RSS and heap over the run's second half (least squares, MB/min: what keeps
 * growing after the warm-up) and PASS when the heap grows less than 0.05 MB/min and
 * the ends are within a frame.
 *
 * Without --database it uses the default speaker (th-say --default-speaker).
 * GST_PLUGIN_PATH must name the plugin (build/plugins).
 */
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef struct {
  GMutex lock;
  GstElement *pipeline, *head;
  GstClockTime video_end, audio_end; /* running time, under lock */
  guint64 video_frames;
  gboolean eos, failed;
} Soak;

static const char *const sentences[] = {
  "Hello, how are you today?",
  "The quick brown fox jumps over the lazy dog.",
  "Please take a seat, the doctor will see you shortly.",
  "Seven hundred and fifty two.",
  "Would you like to hear the weather forecast for tomorrow?",
  "Yes.",
  "Thank you for calling, your call is important to us.",
  "Peter Piper picked a peck of pickled peppers.",
};

/* FIELD of /proc/self/status ("VmRSS", "RssAnon", "RssFile") in MB. RssFile is mostly
 * the memory-mapped database, whose pages count once touched: it levels off at the
 * file's size; heap growth (a leak) shows in RssAnon. */
static double
status_mb (const char *field)
{
  g_autofree char *status = NULL;
  const char *p;
  gsize n = strlen (field);
  if (!g_file_get_contents ("/proc/self/status", &status, NULL, NULL))
    return 0;
  for (p = status; p != NULL && *p; p = strchr (p, '\n'), p = p ? p + 1 : NULL)
    if (strncmp (p, field, n) == 0 && p[n] == ':')
      return g_ascii_strtod (p + n + 1, NULL) / 1024.0; /* kB */
  return 0;
}

static double
rss_mb (void)
{
  return status_mb ("VmRSS");
}

static GstFlowReturn
on_sample (GstAppSink *sink, gpointer data)
{
  Soak *s = data;
  GstSample *sample = gst_app_sink_pull_sample (sink);
  gboolean video = g_str_equal (GST_OBJECT_NAME (sink), "v");
  GstBuffer *buf;
  const GstSegment *seg;

  if (sample == NULL)
    return GST_FLOW_EOS;
  buf = gst_sample_get_buffer (sample);
  seg = gst_sample_get_segment (sample);
  if (buf && seg && GST_BUFFER_PTS_IS_VALID (buf)) {
    GstClockTime end = GST_BUFFER_PTS (buf) +
                       (GST_BUFFER_DURATION_IS_VALID (buf) ? GST_BUFFER_DURATION (buf) : 0);
    GstClockTime rt = gst_segment_to_running_time (seg, GST_FORMAT_TIME, end);
    g_mutex_lock (&s->lock);
    if (GST_CLOCK_TIME_IS_VALID (rt)) {
      if (video) {
        s->video_end = MAX (s->video_end, rt);
        s->video_frames++;
      } else {
        s->audio_end = MAX (s->audio_end, rt);
      }
    }
    g_mutex_unlock (&s->lock);
  }
  gst_sample_unref (sample);
  return GST_FLOW_OK;
}

static void
poll_bus (Soak *s, GstBus *bus)
{
  GstMessage *msg;
  while ((msg = gst_bus_pop (bus)) != NULL) {
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
      g_autoptr (GError) err = NULL;
      gst_message_parse_error (msg, &err, NULL);
      g_printerr ("th-soak: %s\n", err->message);
      s->failed = TRUE;
    } else if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_EOS) {
      s->eos = TRUE;
    }
    gst_message_unref (msg);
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

/* The slope of Y over X (least squares), in Y per X unit. */
static double
slope (const double *x, const double *y, guint n)
{
  double mx = 0, my = 0, sxy = 0, sxx = 0;
  if (n < 2)
    return 0;
  for (guint i = 0; i < n; i++) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  for (guint i = 0; i < n; i++) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0;
}

static GstElement *
appsink (Soak *s, const char *name)
{
  GstElement *sink = gst_element_factory_make ("appsink", name);
  GstAppSinkCallbacks cb = { .new_sample = on_sample };
  g_object_set (sink, "sync", TRUE, "emit-signals", FALSE, NULL);
  gst_app_sink_set_callbacks (GST_APP_SINK (sink), &cb, s, NULL);
  return sink;
}

int
main (int argc, char **argv)
{
  g_autofree char *database = NULL;
  double minutes = 10;
  int seed = 1, every = 30;
  GOptionEntry entries[] = {
    { "minutes", 'm', 0, G_OPTION_ARG_DOUBLE, &minutes, "How long (10)", "M" },
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &database,
      "Speaker database (default: the default speaker)", "DB" },
    { "seed", 0, 0, G_OPTION_ARG_INT, &seed, "Random seed of the says and interrupts (1)", "S" },
    { "every", 0, 0, G_OPTION_ARG_INT, &every, "Seconds between reports (30)", "S" },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("- the live head for a long time: "
                                                         "RSS over time, A/V end difference");
  g_autoptr (GError) error = NULL;
  g_autoptr (GRand) rand = NULL;
  GstElement *vq, *aq, *vsink, *asink;
  GstBus *bus;
  Soak s = { 0 };
  GArray *t_s = g_array_new (FALSE, FALSE, sizeof (double));
  GArray *rss = g_array_new (FALSE, FALSE, sizeof (double));
  GArray *anon_mb = g_array_new (FALSE, FALSE, sizeof (double));
  gint64 start, end, next_say, next_interrupt = 0, next_report;
  guint n_says = 0, n_interrupts = 0;
  double growth, anon_growth, diff_ms, frame_ms = 40;
  int status;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("th-soak: %s\n", error->message);
    return 2;
  }
  if (!(minutes > 0 && minutes <= 24 * 60) || every < 1 || seed < 0) {
    g_printerr ("th-soak: --minutes 0..1440, --every >= 1, --seed >= 0\n");
    return 2;
  }
  if (database == NULL && (database = default_speaker (&error)) == NULL) {
    g_printerr ("th-soak: no default speaker: %s\n", error->message);
    return 1;
  }
  rand = g_rand_new_with_seed ((guint32) seed);
  g_mutex_init (&s.lock);
  s.pipeline = gst_pipeline_new ("soak");
  s.head = gst_element_factory_make ("talkinghead", "th");
  vq = gst_element_factory_make ("queue", NULL);
  aq = gst_element_factory_make ("queue", NULL);
  if (s.head == NULL || vq == NULL) {
    g_printerr ("th-soak: no talkinghead element (GST_PLUGIN_PATH=build/plugins?)\n");
    return 1;
  }
  vsink = appsink (&s, "v");
  asink = appsink (&s, "a");
  g_object_set (s.head, "is-live", TRUE, "database", database, NULL);
  gst_bin_add_many (GST_BIN (s.pipeline), s.head, vq, aq, vsink, asink, NULL);
  if (!gst_element_link_pads (s.head, "video", vq, "sink") || !gst_element_link (vq, vsink)
      || !gst_element_link_pads (s.head, "audio", aq, "sink") || !gst_element_link (aq, asink)) {
    g_printerr ("th-soak: cannot link the talkinghead bin's video and audio pads\n");
    return 1;
  }
  bus = gst_element_get_bus (s.pipeline);
  if (gst_element_set_state (s.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    poll_bus (&s, bus);
    g_printerr ("th-soak: the pipeline does not start\n");
    return 1;
  }

  printf ("th-soak: %s, %.1f min, says every 1-3 s, one in four interrupted (seed %d)\n",
          database, minutes, seed);
  printf ("  %8s %9s %8s %8s %6s %10s %12s %12s %9s\n", "time s", "RSS MB", "anon MB",
          "file MB", "says", "interrupts", "video end s", "audio end s", "A-V ms");
  start = g_get_monotonic_time ();
  end = start + (gint64) (minutes * 60 * G_USEC_PER_SEC);
  next_say = start + G_USEC_PER_SEC;
  next_report = start;
  while (!s.failed) {
    gint64 now = g_get_monotonic_time ();
    poll_bus (&s, bus);
    if (now >= next_report) {
      double t = (now - start) / 1e6, r = rss_mb (), anon = status_mb ("RssAnon");
      GstClockTime v, a;
      g_mutex_lock (&s.lock);
      v = s.video_end;
      a = s.audio_end;
      g_mutex_unlock (&s.lock);
      g_array_append_val (t_s, t);
      g_array_append_val (rss, r);
      g_array_append_val (anon_mb, anon);
      printf ("  %8.0f %9.1f %8.1f %8.1f %6u %10u %12.3f %12.3f %9.1f\n", t, r, anon,
              status_mb ("RssFile"), n_says, n_interrupts, v / 1e9, a / 1e9,
              ((double) a - (double) v) / 1e6);
      fflush (stdout);
      next_report += (gint64) every * G_USEC_PER_SEC;
    }
    if (now >= end)
      break;
    if (now >= next_say) {
      g_signal_emit_by_name (s.head, "say", sentences[g_rand_int_range (rand, 0, G_N_ELEMENTS (sentences))]);
      n_says++;
      if (g_rand_int_range (rand, 0, 4) == 0)
        next_interrupt = now + g_rand_int_range (rand, 300, 1500) * 1000;
      next_say = now + g_rand_int_range (rand, 1000, 3000) * 1000;
    }
    if (next_interrupt != 0 && now >= next_interrupt) {
      g_signal_emit_by_name (s.head, "interrupt");
      n_interrupts++;
      next_interrupt = 0;
    }
    g_usleep (10000);
  }

  /* the end: EOS through both streams, then where each ended */
  gst_element_send_event (s.pipeline, gst_event_new_eos ());
  for (int i = 0; i < 1000 && !s.eos && !s.failed; i++) {
    poll_bus (&s, bus);
    g_usleep (10000);
  }
  {
    GstCaps *caps = NULL;
    GstPad *pad = gst_element_get_static_pad (vsink, "sink");
    gint fps_n = 0, fps_d = 1;
    caps = gst_pad_get_current_caps (pad);
    if (caps && gst_structure_get_fraction (gst_caps_get_structure (caps, 0), "framerate", &fps_n,
                                            &fps_d) && fps_n > 0)
      frame_ms = 1000.0 * fps_d / fps_n;
    if (caps)
      gst_caps_unref (caps);
    gst_object_unref (pad);
  }
  diff_ms = ((double) s.audio_end - (double) s.video_end) / 1e6;
  {
    /* the second half: past the warm-up (caches, pools, the first utterances) */
    guint half = t_s->len / 2;
    growth = slope ((double *) t_s->data + half, (double *) rss->data + half, t_s->len - half) * 60;
    anon_growth = slope ((double *) t_s->data + half, (double *) anon_mb->data + half,
                         t_s->len - half) * 60;
  }
  printf ("end after %.0f s (%s): %" G_GUINT64_FORMAT " video frames, video %.3f s, audio %.3f s, "
          "A/V end difference %.1f ms (a frame: %.0f ms)\n",
          (g_get_monotonic_time () - start) / 1e6, s.eos ? "EOS" : "no EOS within 10 s",
          s.video_frames, s.video_end / 1e9, s.audio_end / 1e9, diff_ms, frame_ms);
  printf ("RSS %.1f -> %.1f MB (heap %.1f -> %.1f MB); growth over the second half: RSS %.3f "
          "MB/min, heap %.3f MB/min; %u says, %u interrupts\n",
          g_array_index (rss, double, 0), rss_mb (), g_array_index (anon_mb, double, 0),
          status_mb ("RssAnon"), growth, anon_growth, n_says, n_interrupts);
  status = s.failed || !s.eos ? 1 : 0;
  printf ("%s: heap growth < 0.05 MB/min and |A-V| <= one frame\n",
          status == 0 && anon_growth < 0.05 && ABS (diff_ms) <= frame_ms ? "PASS" : "FAIL");
  gst_element_set_state (s.pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (s.pipeline);
  g_array_unref (t_s);
  g_array_unref (rss);
  g_array_unref (anon_mb);
  g_mutex_clear (&s.lock);
  return status;
}
