/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-run.c: the main loop of th-say: bus, stdin (live), signals. */
#include "th-say-run.h"

#include <glib-unix.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "th-tts.h"

#define STOP_COMMAND "/stop"
#define MAX_UTTERANCE_BYTES 2000   /* longer sentences are cut (th_tts_split_sentences) */
#define EOS_TIMEOUT_S 10           /* after a signal: how long finalizing may take */

typedef struct {
  ThSayRun *run;
  GMainLoop *loop;
  int status;
  int signalled;
  gboolean stdin_done;    /* live: no more lines; end once the head is idle */
  guint line;             /* live: lines read */
  GQueue sentences;       /* live: to say after the current one, owned */
  guint eos_timeout;
} Loop;

static void
send_eos (Loop *l)
{
  gst_element_send_event (l->run->pipeline, gst_event_new_eos ());
}

/* Live: the next sentence to the head when it is idle; the end after the last
 * one when the input has ended. */
static void
feed (Loop *l)
{
  char *sentence;

  if (l->run->speaking)
    return;
  sentence = g_queue_pop_head (&l->sentences);
  if (sentence) {
    l->run->speaking = TRUE;
    g_signal_emit_by_name (l->run->head, "say", sentence);
    g_free (sentence);
  } else if (l->stdin_done) {
    send_eos (l);
  }
}

/* Live: TEXT as utterances, a sentence each. */
static void
say (Loop *l, const char *text)
{
  g_autoptr (GPtrArray) pieces = th_tts_split_sentences (text, MAX_UTTERANCE_BYTES);
  for (guint i = 0; i < pieces->len; i++)
    g_queue_push_tail (&l->sentences, g_strdup (g_ptr_array_index (pieces, i)));
  feed (l);
}

/* Barge-in: what is being said stops, what was not said yet is dropped. */
static void
interrupt (Loop *l)
{
  g_queue_clear_full (&l->sentences, g_free);
  g_signal_emit_by_name (l->run->head, "interrupt");
}

static gboolean
on_stdin (GIOChannel *channel, GIOCondition cond, gpointer data)
{
  Loop *l = data;
  g_autofree char *line = NULL;
  g_autoptr (GError) error = NULL;
  GIOStatus status = g_io_channel_read_line (channel, &line, NULL, NULL, &error);

  if (status == G_IO_STATUS_NORMAL && line) {
    l->line++;
    /* the channel reads bytes (no encoding): a bad line is skipped, not the end */
    if (!g_utf8_validate (line, -1, NULL)) {
      fprintf (stderr, "th-say: line %u of the input is not UTF-8: skipped\n", l->line);
      return G_SOURCE_CONTINUE;
    }
    g_strstrip (line);
    if (g_str_equal (line, STOP_COMMAND))
      interrupt (l);
    else if (*line)
      say (l, line);
    return G_SOURCE_CONTINUE;
  }
  if (status == G_IO_STATUS_AGAIN)
    return G_SOURCE_CONTINUE;
  if (status == G_IO_STATUS_ERROR)
    fprintf (stderr, "th-say: cannot read the input: %s\n", error->message);
  /* end of input: finish what is being said, then end */
  l->stdin_done = TRUE;
  feed (l);
  return G_SOURCE_REMOVE;
}

static gboolean
on_eos_timeout (gpointer data)
{
  Loop *l = data;
  fprintf (stderr, "\nth-say: the pipeline did not finish within %d s of the signal\n",
           EOS_TIMEOUT_S);
  l->status = 1;
  l->eos_timeout = 0;
  g_main_loop_quit (l->loop);
  return G_SOURCE_REMOVE;
}

/* SIGINT, SIGTERM: end the stream (EOS) so that the muxer finalizes the file;
 * a second signal ends at once. */
static gboolean
on_stop_signal (gpointer data, int signo)
{
  Loop *l = data;
  if (l->signalled) {
    fprintf (stderr, "\nth-say: stopped without finishing the file\n");
    l->status = 1;
    g_main_loop_quit (l->loop);
    return G_SOURCE_CONTINUE;
  }
  l->signalled = signo;
  fprintf (stderr, "\nth-say: %s: finishing the file (again to abort)\n",
           signo == SIGINT ? "interrupted" : "terminated");
  send_eos (l);
  l->eos_timeout = g_timeout_add_seconds (EOS_TIMEOUT_S, on_eos_timeout, l);
  return G_SOURCE_CONTINUE;
}

static gboolean
on_sigint (gpointer data)
{
  return on_stop_signal (data, SIGINT);
}

static gboolean
on_sigterm (gpointer data)
{
  return on_stop_signal (data, SIGTERM);
}

/* SIGUSR1: barge-in, as a "/stop" line. */
static gboolean
on_sigusr1 (gpointer data)
{
  interrupt (data);
  return G_SOURCE_CONTINUE;
}

static gboolean
on_bus (GstBus *bus, GstMessage *msg, gpointer data)
{
  Loop *l = data;

  switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_ERROR: {
      g_autoptr (GError) err = NULL;
      g_autofree char *dbg = NULL;
      gst_message_parse_error (msg, &err, &dbg);
      fprintf (stderr, "\nth-say: %s\n", err->message);
      if (dbg && g_getenv ("TH_DEBUG"))
        fprintf (stderr, "  (%s)\n", dbg);
      l->status = 1;
      g_main_loop_quit (l->loop);
      break;
    }
    case GST_MESSAGE_WARNING: {
      g_autoptr (GError) err = NULL;
      gst_message_parse_warning (msg, &err, NULL);
      fprintf (stderr, "\nth-say: warning: %s\n", err->message);
      break;
    }
    case GST_MESSAGE_EOS:
      g_main_loop_quit (l->loop);
      break;
    case GST_MESSAGE_ELEMENT:
      /* phonemesrc tells when an utterance is over (live mode) */
      if (gst_message_has_name (msg, "phonemesrc-utterance-end") && l->run->live) {
        l->run->speaking = FALSE;
        feed (l);
      }
      break;
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

static gboolean
show_progress (gpointer data)
{
  Loop *l = data;
  gint64 pos;
  if (gst_element_query_position (l->run->pipeline, GST_FORMAT_TIME, &pos))
    fprintf (stderr, "\rth-say: %.1f s of video", pos / 1e9);
  return G_SOURCE_CONTINUE;
}

int
th_say_run (ThSayRun *run, int *signalled)
{
  Loop l = { .run = run, .loop = g_main_loop_new (NULL, FALSE) };
  GstBus *bus = gst_element_get_bus (run->pipeline);
  guint progress_id = 0, sources[3], stdin_id = 0;

  g_queue_init (&l.sentences);
  for (guint i = 0; run->later && i < run->later->len; i++)
    g_queue_push_tail (&l.sentences, g_strdup (g_ptr_array_index (run->later, i)));

  sources[0] = g_unix_signal_add (SIGINT, on_sigint, &l);
  sources[1] = g_unix_signal_add (SIGTERM, on_sigterm, &l);
  sources[2] = g_unix_signal_add (SIGUSR1, on_sigusr1, &l);
  if (run->live) {
    GIOChannel *in = g_io_channel_unix_new (fileno (stdin));
    g_io_channel_set_encoding (in, NULL, NULL);
    stdin_id = g_io_add_watch (in, G_IO_IN | G_IO_HUP | G_IO_ERR, on_stdin, &l);
    g_io_channel_unref (in);
  }
  gst_bus_add_watch (bus, on_bus, &l);
  if (run->progress)
    progress_id = g_timeout_add (250, show_progress, &l);
  if (gst_element_set_state (run->pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    /* the element that failed said why on the bus */
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      on_bus (bus, msg, &l);
      gst_message_unref (msg);
    } else {
      fprintf (stderr, "th-say: the pipeline did not start\n");
    }
    l.status = 1;
  } else {
    g_main_loop_run (l.loop);
  }
  if (run->progress)
    fprintf (stderr, "\n");
  if (progress_id)
    g_source_remove (progress_id);
  if (l.eos_timeout)
    g_source_remove (l.eos_timeout);
  if (stdin_id && !l.stdin_done)
    g_source_remove (stdin_id);
  for (int i = 0; i < 3; i++)
    g_source_remove (sources[i]);
  gst_element_set_state (run->pipeline, GST_STATE_NULL);
  gst_bus_remove_watch (bus);
  gst_object_unref (bus);
  g_main_loop_unref (l.loop);
  g_queue_clear_full (&l.sentences, g_free);
  *signalled = l.signalled;
  return l.status;
}
