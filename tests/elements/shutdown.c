/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The talking-head pipeline goes to NULL at once after an error, and when it is
 * stopped at any moment while it streams: no streaming thread of phonemesrc,
 * unitselect, mouthcompositor or avsync stays blocked in a push, a queue or a wait while
 * the state change waits for it. Each pipeline runs many times, each run under a
 * watchdog that names the run and the step it hung in. */
#include <gst/check/gstcheck.h>

#define DB "random:100:1"
#define RUNS 15
/* seconds one step may take before the watchdog aborts the test */
#define DEADLINE_S 20

/* units without a framerate (test-th-say.sh): mouthcompositor refuses them while
 * phonemesrc, unitselect and videotestsrc are still starting up */
#define NO_FRAMERATE \
  "videotestsrc ! video/x-raw,format=I420,width=320,height=240 ! m.video " \
  "mouthcompositor name=m database=" DB " mouth-x=160 mouth-y=180 mouth-width=80 ! fakesink " \
  "phonemesrc text=Hi name=p whole-utterances=%s p.phonemes ! unitselect database=" DB " ! " \
  "capssetter replace=true caps=application/x-th-mouth-units ! m.units p.audio ! fakesink"

/* the whole synthesis up to avsync, fakesinks synced to the clock: stopped while
 * it plays (or prerolls) */
#define SAYING \
  "videotestsrc ! video/x-raw,format=I420,width=160,height=120,framerate=25/1 ! m.video " \
  "mouthcompositor name=m database=" DB " mouth-x=80 mouth-y=90 mouth-width=40 ! av.vsink " \
  "phonemesrc name=p whole-utterances=%s is-live=%s " \
  "text=\"Hello there, this is a sentence long enough to be stopped in.\" " \
  "p.phonemes ! unitselect database=" DB " ! m.units p.audio ! av.asink " \
  "avsync name=av av.vsrc ! fakesink sync=true av.asrc ! fakesink sync=true"

typedef struct {
  GMutex lock;
  GCond cond;
  const char *step;       /* what the test is doing now, NULL: stop watching */
  guint run;
  gint64 deadline;        /* monotonic µs */
  gboolean quit;
} Watchdog;

static gpointer
watchdog_thread (gpointer data)
{
  Watchdog *w = data;

  g_mutex_lock (&w->lock);
  while (!w->quit) {
    if (w->step && g_get_monotonic_time () >= w->deadline) {
      g_printerr ("watchdog: run %u hangs in \"%s\" (more than %d s)\n", w->run, w->step,
                  DEADLINE_S);
      abort ();
    }
    if (w->step)
      g_cond_wait_until (&w->cond, &w->lock, w->deadline);
    else
      g_cond_wait (&w->cond, &w->lock);
  }
  g_mutex_unlock (&w->lock);
  return NULL;
}

static void
watch (Watchdog *w, guint run, const char *step)
{
  g_mutex_lock (&w->lock);
  w->run = run;
  w->step = step;
  w->deadline = g_get_monotonic_time () + DEADLINE_S * G_USEC_PER_SEC;
  g_cond_signal (&w->cond);
  g_mutex_unlock (&w->lock);
}

static GThread *
watchdog_start (Watchdog *w)
{
  g_mutex_init (&w->lock);
  g_cond_init (&w->cond);
  w->step = NULL;
  w->quit = FALSE;
  return g_thread_new ("watchdog", watchdog_thread, w);
}

static void
watchdog_stop (Watchdog *w, GThread *thread)
{
  g_mutex_lock (&w->lock);
  w->quit = TRUE;
  g_cond_signal (&w->cond);
  g_mutex_unlock (&w->lock);
  g_thread_join (thread);
  g_mutex_clear (&w->lock);
  g_cond_clear (&w->cond);
}

static GstElement *
launch (const char *desc)
{
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc, &error);

  fail_unless (pipeline != NULL && error == NULL, "%s: %s", desc, error ? error->message : "");
  return pipeline;
}

static void
set_null (Watchdog *w, guint run, GstElement *pipeline)
{
  watch (w, run, "set_state (NULL)");
  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_NULL),
                          GST_STATE_CHANGE_SUCCESS);
  watch (w, run, NULL);
}

/* The error comes while the pipeline starts; NULL right after it. */
GST_START_TEST (test_null_right_after_error)
{
  Watchdog w;
  GThread *thread = watchdog_start (&w);

  for (guint run = 0; run < 2 * RUNS; run++) {
    g_autofree char *desc = g_strdup_printf (NO_FRAMERATE, run % 2 ? "true" : "false");
    GstElement *pipeline = launch (desc);
    GstBus *bus = gst_element_get_bus (pipeline);
    GstMessage *msg;
    GError *error = NULL;

    watch (&w, run, "set_state (PLAYING)");
    gst_element_set_state (pipeline, GST_STATE_PLAYING);
    watch (&w, run, "waiting for the error");
    msg = gst_bus_timed_pop_filtered (bus, 10 * GST_SECOND, GST_MESSAGE_ERROR | GST_MESSAGE_EOS);
    fail_unless (msg != NULL && GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR,
                 "run %u: no error within 10 s", run);
    gst_message_parse_error (msg, &error, NULL);
    fail_unless (strstr (error->message, "without a framerate") != NULL, "run %u: %s", run,
                 error->message);
    g_error_free (error);
    gst_message_unref (msg);
    set_null (&w, run, pipeline);
    gst_object_unref (bus);
    gst_object_unref (pipeline);
  }
  watchdog_stop (&w, thread);
}
GST_END_TEST;

/* Stopped at any moment of its start or its run, from PLAYING or PAUSED, live or
 * not, streamed or whole utterances: 0 to 60 ms after the start. */
GST_START_TEST (test_null_while_streaming)
{
  Watchdog w;
  GThread *thread = watchdog_start (&w);

  for (guint run = 0; run < 2 * RUNS; run++) {
    gboolean whole = run % 2, live = (run / 2) % 2, paused = (run / 4) % 3 == 0;
    g_autofree char *desc = g_strdup_printf (SAYING, whole ? "true" : "false",
                                             live ? "true" : "false");
    GstElement *pipeline = launch (desc);
    GstBus *bus = gst_element_get_bus (pipeline);
    GstMessage *msg;

    watch (&w, run, paused ? "set_state (PAUSED)" : "set_state (PLAYING)");
    fail_if (gst_element_set_state (pipeline, paused ? GST_STATE_PAUSED : GST_STATE_PLAYING)
             == GST_STATE_CHANGE_FAILURE);
    watch (&w, run, "streaming");
    g_usleep ((run * 7 % 61) * 1000);
    msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      GError *error = NULL;
      gst_message_parse_error (msg, &error, NULL);
      fail ("run %u: %s", run, error->message);
    }
    set_null (&w, run, pipeline);
    gst_object_unref (bus);
    gst_object_unref (pipeline);
  }
  watchdog_stop (&w, thread);
}
GST_END_TEST;

static Suite *
shutdown_suite (void)
{
  Suite *s = suite_create ("shutdown");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_null_right_after_error);
  tcase_add_test (tc, test_null_while_streaming);
  return s;
}

GST_CHECK_MAIN (shutdown);
