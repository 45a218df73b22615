/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say: text in, a talking-head video out (a file, or a window with --play).
 *
 *   th-say "Hello, how are you?" -o hello.mp4
 *   th-say "Hello" --play
 *   th-say "Hello" -o hello.webm --database speaker.thdb --voice en-us
 *   some-dialog-system | th-say --live --play
 *
 * Without --database it uses the embedded default speaker: the synthetic speaker
 * of th-record-synthetic, analysed by th-build-db, made on first use and cached
 * ($TH_CACHE_DIR, else $XDG_CACHE_HOME/talkinghead).
 */
#include <gio/gio.h>
#include <gst/gst.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "th-say-speaker.h"

typedef struct {
  const char *extension;
  const char *video[3];   /* encoders to try, in order */
  const char *audio[3];
  const char *muxer;
} Container;

static const Container containers[] = {
  /* Opus before AAC in MP4: GStreamer 1.22's mp4mux writes no edit list for the
   * AAC encoder's 1024-sample delay, so AAC audio would start 46 ms late */
  { "mp4", { "x264enc", "openh264enc", NULL }, { "opusenc", "avenc_aac", NULL }, "mp4mux" },
  { "m4v", { "x264enc", "openh264enc", NULL }, { "opusenc", "avenc_aac", NULL }, "mp4mux" },
  /* MOV: qtmux has the same AAC delay and no Opus, so 16-bit PCM (identity: the raw
   * samples go to the muxer as they are) */
  { "mov", { "x264enc", "openh264enc", NULL }, { "identity", NULL }, "qtmux" },
  { "webm", { "vp8enc", NULL }, { "opusenc", "vorbisenc", NULL }, "webmmux" },
  { "mkv", { "x264enc", "vp8enc", NULL }, { "opusenc", "flacenc", NULL }, "matroskamux" },
};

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

/* Encoder settings: quality over size, and keyframes often enough to seek. */
static const char *
encoder_options (const char *encoder)
{
  if (g_str_equal (encoder, "x264enc"))
    return " speed-preset=veryfast tune=zerolatency key-int-max=50";
  if (g_str_equal (encoder, "vp8enc"))
    return " deadline=1 cpu-used=8 target-bitrate=1500000 keyframe-max-dist=50";
  return "";
}

/* The talkinghead plugin of this build or installation: build/plugins beside
 * build/tools, or the system's gstreamer-1.0 folder (found by GStreamer itself). */
static void
use_own_plugins (void)
{
  g_autofree char *self = g_file_read_link ("/proc/self/exe", NULL);
  g_autofree char *dir = self ? g_path_get_dirname (self) : NULL;
  g_autofree char *plugins = dir ? g_build_filename (dir, "..", "plugins", NULL) : NULL;

  if (plugins && g_file_test (plugins, G_FILE_TEST_IS_DIR))
    gst_registry_scan_path (gst_registry_get (), plugins);
}

static char *
build_description (const char *database, const char *text, const char *voice, int rate,
                   gboolean live, const char *output, gboolean play, GError **error)
{
  g_autofree char *quoted_text = g_strescape (text ? text : "", NULL);
  g_autofree char *quoted_db = g_strescape (database, NULL);
  GString *d = g_string_new (NULL);
  const char *ext;

  g_string_append_printf (d, "talkinghead name=th database=\"%s\"", quoted_db);
  if (text)
    g_string_append_printf (d, " text=\"%s\"", quoted_text);
  if (live)
    g_string_append (d, " is-live=true");
  if (voice)
    g_string_append_printf (d, " voice=\"%s\"", voice);
  if (rate > 0)
    g_string_append_printf (d, " rate=%d", rate);
  if (play) {
    g_string_append (d, " th.video ! queue ! videoconvert ! autovideosink"
                        " th.audio ! queue ! audioconvert ! audioresample ! autoaudiosink");
    return g_string_free (d, FALSE);
  }

  ext = strrchr (output, '.');
  for (gsize i = 0; ext && i < G_N_ELEMENTS (containers); i++) {
    const Container *c = &containers[i];
    const char *venc, *aenc;
    g_autofree char *quoted_out = NULL;
    if (g_ascii_strcasecmp (ext + 1, c->extension) != 0)
      continue;
    venc = first_available (c->video);
    aenc = first_available (c->audio);
    if (!venc || !aenc || !first_available ((const char *const[]) { c->muxer, NULL })) {
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_SUPPORTED,
                   "No %s encoder or muxer installed for .%s (wanted %s, %s and %s)",
                   !venc ? "video" : !aenc ? "audio" : "", c->extension, c->video[0], c->audio[0],
                   c->muxer);
      g_string_free (d, TRUE);
      return NULL;
    }
    quoted_out = g_strescape (output, NULL);
    g_string_append_printf (d,
        " th.video ! queue ! videoconvert ! video/x-raw,format=I420 ! %s%s ! queue ! mux."
        " th.audio ! queue ! audioconvert ! audioresample ! %s ! queue ! mux."
        " %s name=mux ! filesink location=\"%s\"",
        venc, encoder_options (venc), aenc, c->muxer, quoted_out);
    return g_string_free (d, FALSE);
  }
  g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_SUPPORTED,
               "Unknown output format \"%s\": use .mp4 (H.264 + Opus), .webm (VP8 + Opus), "
               ".mkv (H.264 + Opus) or .mov (H.264 + PCM)", output);
  g_string_free (d, TRUE);
  return NULL;
}

typedef struct {
  GMainLoop *loop;
  GstElement *pipeline;
  GstElement *head;       /* the talkinghead bin */
  int status;
  gboolean progress;
  gboolean stdin_done;    /* live: no more lines; end once the head is idle */
  guint pending;          /* live: utterances said and not finished */
} Run;

/* Live mode: one utterance per line of stdin. */
static gboolean
on_stdin (GIOChannel *channel, GIOCondition cond, gpointer data)
{
  Run *run = data;
  g_autofree char *line = NULL;
  GIOStatus status = g_io_channel_read_line (channel, &line, NULL, NULL, NULL);

  if (status == G_IO_STATUS_NORMAL && line) {
    g_strstrip (line);
    if (*line) {
      run->pending++;
      g_signal_emit_by_name (run->head, "say", line);
    }
    return G_SOURCE_CONTINUE;
  }
  if (status == G_IO_STATUS_AGAIN)
    return G_SOURCE_CONTINUE;
  /* end of input: finish what is being said, then end */
  run->stdin_done = TRUE;
  if (run->pending == 0)
    gst_element_send_event (run->pipeline, gst_event_new_eos ());
  return G_SOURCE_REMOVE;
}

static gboolean
on_bus (GstBus *bus, GstMessage *msg, gpointer data)
{
  Run *run = data;

  switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_ERROR: {
      g_autoptr (GError) err = NULL;
      g_autofree char *dbg = NULL;
      gst_message_parse_error (msg, &err, &dbg);
      fprintf (stderr, "\nth-say: %s\n", err->message);
      if (dbg && g_getenv ("TH_DEBUG"))
        fprintf (stderr, "  (%s)\n", dbg);
      run->status = 1;
      g_main_loop_quit (run->loop);
      break;
    }
    case GST_MESSAGE_WARNING: {
      g_autoptr (GError) err = NULL;
      gst_message_parse_warning (msg, &err, NULL);
      fprintf (stderr, "\nth-say: warning: %s\n", err->message);
      break;
    }
    case GST_MESSAGE_EOS:
      g_main_loop_quit (run->loop);
      break;
    case GST_MESSAGE_ELEMENT:
      /* phonemesrc tells when an utterance is over (live mode) */
      if (gst_message_has_name (msg, "phonemesrc-utterance-end") && run->pending > 0
          && --run->pending == 0 && run->stdin_done)
        gst_element_send_event (run->pipeline, gst_event_new_eos ());
      break;
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

static gboolean
show_progress (gpointer data)
{
  Run *run = data;
  gint64 pos;
  if (run->progress && gst_element_query_position (run->pipeline, GST_FORMAT_TIME, &pos))
    fprintf (stderr, "\rth-say: %.1f s of video", pos / 1e9);
  return G_SOURCE_CONTINUE;
}

int
main (int argc, char **argv)
{
  g_autofree char *output = NULL, *database = NULL, *voice = NULL, *description = NULL;
  gboolean play = FALSE, print_default = FALSE, live = FALSE;
  int rate = 0;
  GOptionEntry entries[] = {
    { "output", 'o', 0, G_OPTION_ARG_FILENAME, &output,
      "Output file: .mp4 (H.264 + Opus), .webm (VP8 + Opus), .mkv, .mov (H.264 + PCM)", "FILE" },
    { "play", 0, 0, G_OPTION_ARG_NONE, &play, "Show it in a window instead", NULL },
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &database,
      "Speaker database (default: the embedded synthetic speaker)", "DB" },
    { "voice", 0, 0, G_OPTION_ARG_STRING, &voice, "espeak-ng voice, e.g. en-us", "VOICE" },
    { "rate", 0, 0, G_OPTION_ARG_INT, &rate, "Speaking rate, words per minute", "WPM" },
    { "live", 0, 0, G_OPTION_ARG_NONE, &live,
      "Live: say each line read from stdin (a pipe or a FIFO) as it comes; end at end of input", NULL },
    { "default-speaker", 0, 0, G_OPTION_ARG_NONE, &print_default,
      "Print the default speaker's database path (making it first if needed) and exit", NULL },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("\"TEXT\" - say TEXT as a talking-head video");
  g_autoptr (GError) error = NULL;
  g_autofree char *text = NULL;
  Run run = { 0 };
  GstBus *bus;
  guint progress_id;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    fprintf (stderr, "th-say: %s\n", error->message);
    return 2;
  }
  if (print_default) {
    g_autofree char *path = th_say_default_speaker (&error);
    if (!path) {
      fprintf (stderr, "th-say: no default speaker: %s\n", error->message);
      return 1;
    }
    printf ("%s\n", path);
    return 0;
  }
  if (argc < 2 && !live) {
    fprintf (stderr, "th-say: no text given (th-say \"TEXT\" -o out.mp4, see --help)\n");
    return 2;
  }
  if (argc >= 2) {
    text = g_strjoinv (" ", argv + 1);
    if (*g_strstrip (text) == '\0') {
      fprintf (stderr, "th-say: the text is empty\n");
      return 2;
    }
  }
  if (!output && !play) {
    fprintf (stderr, "th-say: give an output file (-o out.mp4) or --play\n");
    return 2;
  }
  if (!database) {
    database = th_say_default_speaker (&error);
    if (!database) {
      fprintf (stderr, "th-say: no default speaker: %s\n", error->message);
      return 1;
    }
  } else if (!g_file_test (database, G_FILE_TEST_IS_REGULAR)) {
    fprintf (stderr, "th-say: the database \"%s\" does not exist\n", database);
    return 1;
  }

  description = build_description (database, text, voice, rate, live, output, play, &error);
  if (!description) {
    fprintf (stderr, "th-say: %s\n", error->message);
    return 2;
  }
  use_own_plugins ();
  run.pipeline = gst_parse_launch_full (description, NULL, GST_PARSE_FLAG_FATAL_ERRORS, &error);
  if (!run.pipeline) {
    fprintf (stderr, "th-say: cannot build the pipeline: %s\n", error->message);
    return 1;
  }
  run.loop = g_main_loop_new (NULL, FALSE);
  run.progress = isatty (fileno (stderr)) && !live;
  run.head = gst_bin_get_by_name (GST_BIN (run.pipeline), "th");
  if (live) {
    GIOChannel *in = g_io_channel_unix_new (fileno (stdin));
    run.pending = text ? 1 : 0;
    g_io_add_watch (in, G_IO_IN | G_IO_HUP | G_IO_ERR, on_stdin, &run);
    g_io_channel_unref (in);
  }
  bus = gst_element_get_bus (run.pipeline);
  gst_bus_add_watch (bus, on_bus, &run);
  progress_id = g_timeout_add (250, show_progress, &run);
  if (gst_element_set_state (run.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    /* the element that failed said why on the bus */
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      on_bus (bus, msg, &run);
      gst_message_unref (msg);
    } else {
      fprintf (stderr, "th-say: the pipeline did not start\n");
    }
    run.status = 1;
  } else
    g_main_loop_run (run.loop);
  if (run.progress)
    fprintf (stderr, "\n");
  g_source_remove (progress_id);
  gst_element_set_state (run.pipeline, GST_STATE_NULL);
  gst_bus_remove_watch (bus);
  gst_object_unref (bus);
  gst_object_unref (run.head);
  gst_object_unref (run.pipeline);
  g_main_loop_unref (run.loop);
  if (run.status == 0 && output)
    printf ("%s\n", output);
  return run.status;
}
