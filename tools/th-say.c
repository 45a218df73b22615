/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say: text in, a talking-head video out (a file, or a window with --play).
 *
 *   th-say "Hello, how are you?" -o hello.mp4
 *   th-say "Hello" --play
 *   th-say "Guten Tag" -o hallo.webm --language de --voice f2 --database speaker.thdb
 *   th-say --audio speech.wav --transcript "Hello there" -o hello.mp4
 *   th-say --audio speech.wav --timing speech.json -o hello.mp4
 *   some-dialog-system | th-say --live --play     (a line "/stop" or SIGUSR1 interrupts)
 *
 * Without --database it uses the embedded default speaker: the synthetic speaker
 * of th-record-synthetic, analysed by th-build-db, made on first use and cached
 * ($TH_CACHE_DIR, else $XDG_CACHE_HOME/talkinghead).
 *
 * The output is written to a temporary file beside it and renamed when complete:
 * a failed or killed run leaves an existing file as it was. Exit status: 0 done,
 * 1 the run failed, 2 the command line is wrong (th-say-input.h); after SIGINT or
 * SIGTERM the file holds what was said until then and the status is 128 + signal.
 */
#include <gio/gio.h>
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "th-atomic-file.h"
#include "th-own-plugins.h"
#include "th-say-input.h"
#include "th-say-mp4.h"
#include "th-say-pipeline.h"
#include "th-say-run.h"
#include "th-say-speaker.h"
#include "th-tts.h"

#define MAX_UTTERANCE_BYTES 2000

typedef struct {
  char *output, *database, *voice, *language, *audio, *timing, *transcript, *text_file;
  gboolean play, print_default, live;
  int rate;
} Options;

static void
options_clear (Options *o)
{
  g_free (o->output);
  g_free (o->database);
  g_free (o->voice);
  g_free (o->language);
  g_free (o->audio);
  g_free (o->timing);
  g_free (o->transcript);
  g_free (o->text_file);
}

static int
usage_error (const char *message)
{
  fprintf (stderr, "th-say: %s\n", message);
  return 2;
}

/* The checks of the command line that need no database: 0 or an exit status. */
static int
check_options (const Options *o, const char *text)
{
  g_autoptr (GError) error = NULL;

  if (!o->output && !o->play)
    return usage_error ("give an output file (-o out.mp4) or --play");
  if (o->output && o->play)
    return usage_error ("-o and --play exclude each other");
  if (o->audio) {
    if (text)
      return usage_error ("with --audio the text is --transcript TEXT (or --timing FILE)");
    if (!o->timing && !o->transcript)
      return usage_error ("--audio needs --timing FILE or --transcript TEXT");
    if (o->live)
      return usage_error ("--audio and --live exclude each other");
  } else if (o->timing || o->transcript) {
    return usage_error ("--timing and --transcript go with --audio FILE");
  } else if (!text && !o->live) {
    return usage_error ("no text given (th-say \"TEXT\" -o out.mp4, see --help)");
  }
  if (o->transcript && !g_utf8_validate (o->transcript, -1, NULL))
    return usage_error ("the transcript is not UTF-8");
  if (!th_say_check_rate (o->rate, &error))
    return usage_error (error->message);
  if (o->output && !th_say_container_for (o->output, &error))
    return usage_error (error->message);
  return 0;
}

/* The text of --text-file PATH ("-": stdin); NULL with an error. */
static char *
read_text_file (const char *path, GError **error)
{
  char *text = NULL;

  if (!g_str_equal (path, "-")) {
    if (!g_file_get_contents (path, &text, NULL, error))
      return NULL;
  } else {
    GString *in = g_string_new (NULL);
    char chunk[65536];
    size_t n;
    while ((n = fread (chunk, 1, sizeof chunk, stdin)) > 0)
      g_string_append_len (in, chunk, n);
    text = g_string_free (in, FALSE);
  }
  return text;
}

/* The words after the options (or --text-file's), as one text; NULL when there
 * are none. *STATUS: an exit status when they are unusable. */
static char *
text_of (int argc, char **argv, const char *text_file, int *status)
{
  char *text;

  *status = 0;
  if (text_file) {
    g_autoptr (GError) error = NULL;
    if (argc >= 2) {
      *status = usage_error ("give the text as words or as --text-file, not both");
      return NULL;
    }
    text = read_text_file (text_file, &error);
    if (!text) {
      fprintf (stderr, "th-say: %s\n", error->message);
      *status = 1;
      return NULL;
    }
  } else if (argc < 2) {
    return NULL;
  } else {
    text = g_strjoinv (" ", argv + 1);
  }
  if (!g_utf8_validate (text, -1, NULL)) {
    *status = usage_error ("the text is not UTF-8");
  } else if (*g_strstrip (text) == '\0') {
    *status = usage_error ("the text is empty");
  }
  if (*status) {
    g_free (text);
    return NULL;
  }
  return text;
}

/* With --audio: the timing to animate, in a temporary JSON file of DIR when it
 * had to be aligned (else the user's file). NULL on error (printed). */
static char *
prepare_speech (const Options *o, const char *voice, const char *dir)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) timing = NULL;
  g_autofree char *path = NULL;
  gint64 duration = 0;

  timing = th_say_speech_timing (o->audio, o->timing, o->transcript, voice, &duration, &error);
  if (!timing) {
    fprintf (stderr, "th-say: %s\n", error->message);
    return NULL;
  }
  if (o->timing && (timing->kind != TH_TIMING_WORDS && th_timing_n_segments (timing) > 0)
      && !o->transcript && timing->words == NULL)
    return g_strdup (o->timing);
  path = g_build_filename (dir, "speech.json", NULL);
  if (!th_timing_write_file (timing, path, "json", &error)) {
    fprintf (stderr, "th-say: %s\n", error->message);
    return NULL;
  }
  return g_steal_pointer (&path);
}

int
main (int argc, char **argv)
{
  Options o = { 0 };
  GOptionEntry entries[] = {
    { "output", 'o', 0, G_OPTION_ARG_FILENAME, &o.output,
      "Output file: .mp4 (H.264 + Opus), .webm (VP8 + Opus), .mkv, .mov (H.264 + PCM)", "FILE" },
    { "play", 0, 0, G_OPTION_ARG_NONE, &o.play, "Show it in a window instead", NULL },
    { "text-file", 't', 0, G_OPTION_ARG_FILENAME, &o.text_file,
      "Say the text of FILE (- for stdin), sentence by sentence: for long texts", "FILE" },
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &o.database,
      "Speaker database (default: the embedded synthetic speaker)", "DB" },
    { "language", 'l', 0, G_OPTION_ARG_STRING, &o.language,
      "Language (espeak-ng): en, en-us, de, fr, es, it, pt, nl, pl, ru, cmn, ja, hi, ar ...",
      "LANG" },
    { "voice", 0, 0, G_OPTION_ARG_STRING, &o.voice,
      "Voice variant (m1..m7, f1..f5, croak ...) or a full espeak-ng voice (en-us+f2)", "VOICE" },
    { "rate", 0, 0, G_OPTION_ARG_INT, &o.rate, "Speaking rate, 80..450 words per minute", "WPM" },
    { "live", 0, 0, G_OPTION_ARG_NONE, &o.live,
      "Live: say each line read from stdin as it comes (a line /stop or SIGUSR1 "
      "interrupts); end at end of input", NULL },
    { "audio", 0, 0, G_OPTION_ARG_FILENAME, &o.audio,
      "Speech of another TTS (WAV or any audio file) to animate, with --timing or --transcript",
      "FILE" },
    { "timing", 0, 0, G_OPTION_ARG_FILENAME, &o.timing,
      "Phoneme, viseme or word timing of --audio (TextGrid, HTK, Polly, Festival, GRID, JSON)",
      "FILE" },
    { "transcript", 0, 0, G_OPTION_ARG_STRING, &o.transcript,
      "What --audio says: aligned to it in process", "TEXT" },
    { "default-speaker", 0, 0, G_OPTION_ARG_NONE, &o.print_default,
      "Print the default speaker's database path (making it first if needed) and exit", NULL },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx =
      g_option_context_new ("\"TEXT\" - say TEXT as a talking-head video");
  g_autoptr (GError) error = NULL;
  g_autofree char *text = NULL, *voice = NULL, *speech_dir = NULL, *timing = NULL;
  g_autoptr (GPtrArray) pieces = NULL;
  ThAtomicFile *file = NULL;
  const char *window_sink = NULL;
  ThSayPipelineSpec spec = { 0 };
  ThSayRun run = { 0 };
  int status, signalled = 0;

  g_option_context_set_summary (ctx,
      "Exit status: 0 done, 1 the run failed (database, audio, display, pipeline),\n"
      "2 the command line is wrong (option, language, voice, rate, format, text);\n"
      "after SIGINT/SIGTERM the file holds what was said so far, status 128 + signal.");
  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error))
    return usage_error (error->message);
  if (o.print_default) {
    g_autofree char *path = th_say_default_speaker (&error);
    if (!path) {
      fprintf (stderr, "th-say: no default speaker: %s\n", error->message);
      return 1;
    }
    printf ("%s\n", path);
    return 0;
  }
  text = text_of (argc, argv, o.text_file, &status);
  if (status || (status = check_options (&o, text)) != 0)
    goto out;
  voice = th_say_resolve_voice (o.language, o.voice, &error);
  if (!voice) {
    status = usage_error (error->message);
    goto out;
  }
  if (o.play && !(window_sink = th_say_window_sink (&error))) {
    fprintf (stderr, "th-say: %s\n", error->message);
    status = 1;
    goto out;
  }
  if (!o.database) {
    o.database = th_say_default_speaker (&error);
    if (!o.database) {
      fprintf (stderr, "th-say: no default speaker: %s\n", error->message);
      status = 1;
      goto out;
    }
  } else if (!th_say_check_database (o.database, &error)) {
    fprintf (stderr, "th-say: %s\n", error->message);
    status = 1;
    goto out;
  }
  if (o.audio) {
    speech_dir = g_dir_make_tmp ("th-say-XXXXXX", &error);
    if (!speech_dir || !(timing = prepare_speech (&o, voice, speech_dir))) {
      if (!speech_dir)
        fprintf (stderr, "th-say: %s\n", error->message);
      status = 1;
      goto out;
    }
  }
  if (o.output && !(file = th_atomic_file_new (o.output, &error))) {
    fprintf (stderr, "th-say: cannot write %s: %s\n", o.output, error->message);
    status = 1;
    goto out;
  }

  /* a long text is spoken sentence by sentence: the first is synthesized (and
   * encoded) while the others wait */
  if (text)
    pieces = th_tts_split_sentences (text, MAX_UTTERANCE_BYTES);
  spec.database = o.database;
  spec.voice = voice;
  spec.rate = o.rate;
  spec.live = o.live;
  spec.text = pieces && pieces->len ? g_ptr_array_index (pieces, 0) : NULL;
  spec.timing = timing;
  spec.audio = o.audio;
  spec.location = file ? th_atomic_file_get_tmp_path (file) : NULL;
  spec.container = o.output ? th_say_container_for (o.output, NULL) : NULL;
  spec.video_sink = window_sink;
  th_use_own_plugins ();
  run.pipeline = th_say_pipeline_new (&spec, &run.head, &error);
  if (!run.pipeline) {
    fprintf (stderr, "th-say: cannot build the pipeline: %s\n", error->message);
    status = 1;
    goto out;
  }
  /* a file gets every sentence now (no gaps); live, th-say hands them over one
   * by one, so that /stop drops those not spoken yet */
  if (pieces && pieces->len > 1 && !o.live)
    for (guint i = 1; i < pieces->len; i++)
      g_signal_emit_by_name (run.head, "say", g_ptr_array_index (pieces, i));
  if (pieces && o.live) {
    g_free (g_ptr_array_steal_index (pieces, 0));
    run.later = pieces;
  }
  run.live = o.live;
  run.speaking = spec.text && o.live;
  run.progress = isatty (fileno (stderr)) && !o.live;
  status = th_say_run (&run, &signalled);
  gst_object_unref (run.head);
  gst_object_unref (run.pipeline);

  if (status == 0 && file && g_str_equal (spec.container->muxer, "mp4mux") &&
      !th_say_mp4_fix_opus (spec.location, NULL, &error)) {
    fprintf (stderr, "th-say: %s\n", error->message);
    status = 1;
  }
  if (status == 0 && file) {
    gboolean ok = th_atomic_file_commit (g_steal_pointer (&file), &error);
    if (!ok) {
      fprintf (stderr, "th-say: cannot write %s: %s\n", o.output, error->message);
      status = 1;
    } else {
      printf ("%s\n", o.output);
    }
  }
  if (status == 0 && signalled)
    status = 128 + signalled;

out:
  th_atomic_file_abort (file);
  if (speech_dir) {
    if (timing && !g_str_equal (timing, o.timing ? o.timing : ""))
      g_unlink (timing);
    g_rmdir (speech_dir);
  }
  options_clear (&o);
  return status;
}
