/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-align: aligns the phonemes of a transcript to a recording (TextGrid or JSON
 * out), or evaluates the alignment over a recordings directory.
 *
 *   th-align RECORDING --transcript "text" | --transcripts transcripts.tsv
 *            [--words ID.align] [-o out.TextGrid|out.json]
 *   th-align --eval-dir DIR [--limit N] [--threads N]
 *
 * A recordings directory (DESIGN.md, "Recordings"): ID.<video> (or video/ID.<video>),
 * transcripts.tsv (id<TAB>text) and align/ID.* with the truth: phoneme timings
 * (TextGrid, HTK) give boundary errors of phonemes, word timings (GRID .align) of
 * words. GRID clips: M. Cooke, J. Barker, S. Cunningham, X. Shao, J. Acoust. Soc.
 * Am. 120(5), 2006, CC BY 4.0.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "th-align.h"
#include "th-media-audio.h"
#include "th-recordings.h"

#define ALIGN_RATE 16000

static char *
basename_id (const char *path)
{
  g_autofree char *base = g_path_get_basename (path);
  char *dot = strrchr (base, '.');

  if (dot && dot != base)
    *dot = '\0';
  return g_strdup (base);
}

/* ---- one recording ---------------------------------------------------------- */

static ThTiming *
align_one (const char *recording, const char *transcript, const ThTiming *given,
           const ThAlignOptions *opts, double *duration_s, GError **error)
{
  g_autofree float *samples = NULL;
  gsize n = 0;

  if (!th_media_audio_decode_float (recording, ALIGN_RATE, &samples, &n, error))
    return NULL;
  if (duration_s)
    *duration_s = (double) n / ALIGN_RATE;
  return th_align (opts, samples, n, ALIGN_RATE, transcript, given, error);
}

/* ---- evaluation ------------------------------------------------------------ */

typedef struct {
  char *id;
  char *recording;   /* path, NULL if none */
  char *truth;       /* path, NULL if none */
  char *text;        /* transcript (borrowed from the table) */
} Clip;

typedef struct {
  GPtrArray *clips;        /* of Clip* */
  const ThAlignOptions *opts;
  gint next;               /* atomic */
  GMutex lock;
  guint done, failed;
  GArray *word_err, *phone_err; /* doubles, ms */
  double audio_s;
  gint64 t0;
  gboolean progress;
} Eval;

/* id -> path of the files in DIR (the first name wins). */
static void
index_dir (const char *dir, gboolean media, GHashTable *into)
{
  g_autoptr (GDir) d = g_dir_open (dir, 0, NULL);
  const char *name;

  if (d == NULL)
    return;
  while ((name = g_dir_read_name (d))) {
    g_autofree char *path = g_build_filename (dir, name, NULL);
    char *id;
    if (name[0] == '.' || (media && !th_recordings_is_media (name)) ||
        !g_file_test (path, G_FILE_TEST_IS_REGULAR))
      continue;
    id = basename_id (name);
    if (g_hash_table_contains (into, id)) {
      /* prefer TextGrid truth over other formats */
      if (!media && g_str_has_suffix (name, ".TextGrid"))
        g_hash_table_replace (into, id, g_strdup (path));
      else
        g_free (id);
      continue;
    }
    g_hash_table_insert (into, id, g_strdup (path));
  }
}

static void
clip_free (gpointer p)
{
  Clip *c = p;
  g_free (c->id);
  g_free (c->recording);
  g_free (c->truth);
  g_free (c);
}

static void
report_progress_locked (Eval *e)
{
  double wall = (g_get_monotonic_time () - e->t0) / 1e6;

  if (!e->progress)
    return;
  fprintf (stderr, "\rth-align: %u/%u clips, %u failed, %.1fx real time   ", e->done,
           e->clips->len, e->failed, wall > 0 ? e->audio_s / wall : 0.0);
  fflush (stderr);
}

static gpointer
eval_worker (gpointer data)
{
  Eval *e = data;

  for (;;) {
    gint k = g_atomic_int_add (&e->next, 1);
    Clip *c;
    g_autoptr (ThTiming) hyp = NULL;
    g_autoptr (ThTiming) truth = NULL;
    g_autoptr (GError) error = NULL;
    g_autoptr (GArray) we = g_array_new (FALSE, FALSE, sizeof (double));
    g_autoptr (GArray) pe = g_array_new (FALSE, FALSE, sizeof (double));
    double dur = 0;

    if (k >= (gint) e->clips->len)
      break;
    c = e->clips->pdata[k];
    if (c->recording == NULL)
      g_set_error (&error, G_FILE_ERROR, G_FILE_ERROR_NOENT, "no recording");
    else if (c->truth && !(truth = th_timing_read_file (c->truth, NULL, &error)))
      g_prefix_error (&error, "truth: ");
    else
      hyp = align_one (c->recording, c->text, NULL, e->opts, &dur, &error);
    if (hyp && truth) {
      if (truth->kind == TH_TIMING_PHONEMES)
        th_align_phoneme_errors (hyp, truth, pe);
      if (truth->kind == TH_TIMING_WORDS || (truth->words && truth->words->len > 0))
        th_align_word_errors (hyp, truth, we);
    }

    g_mutex_lock (&e->lock);
    e->done++;
    if (hyp == NULL) {
      e->failed++;
      fprintf (stderr, "%sth-align: %s: %s\n", e->progress ? "\n" : "", c->id,
               error ? error->message : "failed");
    } else {
      e->audio_s += dur;
      g_array_append_vals (e->word_err, we->data, we->len);
      g_array_append_vals (e->phone_err, pe->data, pe->len);
    }
    report_progress_locked (e);
    g_mutex_unlock (&e->lock);
  }
  return NULL;
}

static int
eval_dir (const char *dir, const ThAlignOptions *opts, guint limit, guint threads,
          gboolean progress)
{
  g_autofree char *tsv = g_build_filename (dir, "transcripts.tsv", NULL);
  g_autofree char *video_dir = g_build_filename (dir, "video", NULL);
  g_autofree char *align_dir = g_build_filename (dir, "align", NULL);
  g_autoptr (GPtrArray) order = g_ptr_array_new_with_free_func (g_free);
  g_autoptr (GHashTable) media = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, g_free);
  g_autoptr (GHashTable) truths = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, g_free);
  g_autoptr (GHashTable) texts = NULL;
  g_autoptr (GError) error = NULL;
  g_autoptr (GPtrArray) workers = g_ptr_array_new ();
  Eval e = { 0 };
  double wall;
  guint no_truth = 0;

  texts = th_recordings_read_transcripts (tsv, order, &error);
  if (texts == NULL) {
    fprintf (stderr, "th-align: %s\n", error->message);
    return 1;
  }
  index_dir (dir, TRUE, media);
  index_dir (video_dir, TRUE, media);
  index_dir (align_dir, FALSE, truths);

  e.clips = g_ptr_array_new_with_free_func (clip_free);
  for (guint i = 0; i < order->len && (limit == 0 || e.clips->len < limit); i++) {
    const char *id = order->pdata[i];
    Clip *c = g_new0 (Clip, 1);
    c->id = g_strdup (id);
    c->recording = g_strdup (g_hash_table_lookup (media, id));
    c->truth = g_strdup (g_hash_table_lookup (truths, id));
    c->text = g_hash_table_lookup (texts, id);
    no_truth += c->truth == NULL;
    g_ptr_array_add (e.clips, c);
  }
  if (e.clips->len == 0) {
    fprintf (stderr, "th-align: %s lists no clips\n", tsv);
    g_ptr_array_unref (e.clips);
    return 1;
  }
  e.opts = opts;
  e.word_err = g_array_new (FALSE, FALSE, sizeof (double));
  e.phone_err = g_array_new (FALSE, FALSE, sizeof (double));
  e.progress = progress;
  g_mutex_init (&e.lock);
  e.t0 = g_get_monotonic_time ();

  /* GStreamer once, before the threads */
  if (!th_media_audio_init (&error)) {
    fprintf (stderr, "th-align: %s\n", error->message);
    return 1;
  }
  for (guint t = 0; t < MAX (threads, 1); t++)
    g_ptr_array_add (workers, g_thread_new ("th-align", eval_worker, &e));
  for (guint t = 0; t < workers->len; t++)
    g_thread_join (workers->pdata[t]);
  wall = (g_get_monotonic_time () - e.t0) / 1e6;
  if (progress)
    fprintf (stderr, "\n");

  printf ("clips: %u, aligned %u, failed %u, without truth %u\n", e.clips->len,
          e.done - e.failed, e.failed, no_truth);
  if (e.phone_err->len > 0) {
    double *v = (double *) e.phone_err->data;
    guint n = e.phone_err->len;
    printf ("phoneme boundaries: %u, median %.1f ms, p90 %.1f ms (error against the "
            "phoneme truth)\n", n, th_align_quantile (v, n, 0.5), th_align_quantile (v, n, 0.9));
  }
  if (e.word_err->len > 0) {
    double *v = (double *) e.word_err->data;
    guint n = e.word_err->len;
    printf ("word boundaries: %u, median %.1f ms, p90 %.1f ms (starts and ends of the "
            "words, against the word truth)\n", n, th_align_quantile (v, n, 0.5),
            th_align_quantile (v, n, 0.9));
  }
  printf ("speed: %.1f s of audio in %.2f s wall (%u threads): %.1fx real time\n", e.audio_s,
          wall, MAX (threads, 1), wall > 0 ? e.audio_s / wall : 0.0);

  g_array_unref (e.word_err);
  g_array_unref (e.phone_err);
  g_ptr_array_unref (e.clips);
  g_mutex_clear (&e.lock);
  return e.failed > 0 ? 2 : 0;
}

/* ---- main ----------------------------------------------------------------- */

int
main (int argc, char **argv)
{
  g_autofree char *transcript = NULL, *transcripts = NULL, *words = NULL, *out = NULL;
  g_autofree char *eval = NULL, *voice = NULL, *format = NULL;
  int limit = 0, threads = 2, rate = 0;
  gboolean no_refine = FALSE, quiet = FALSE;
  GOptionEntry entries[] = {
    { "transcript", 't', 0, G_OPTION_ARG_STRING, &transcript, "What is said", "TEXT" },
    { "transcripts", 0, 0, G_OPTION_ARG_FILENAME, &transcripts,
      "id<TAB>text lines; the recording's file name (without extension) is the id", "TSV" },
    { "words", 'w', 0, G_OPTION_ARG_FILENAME, &words,
      "Word (or phoneme) timing of the recording: align inside the words", "FILE" },
    { "output", 'o', 0, G_OPTION_ARG_FILENAME, &out,
      "Write the alignment here (.TextGrid or .json; default: TextGrid on stdout)", "FILE" },
    { "format", 0, 0, G_OPTION_ARG_STRING, &format, "textgrid or json (default: by the name)",
      "FORMAT" },
    { "eval-dir", 0, 0, G_OPTION_ARG_FILENAME, &eval,
      "Align every clip of a recordings directory from its transcript and report the "
      "accuracy against align/ and the speed", "DIR" },
    { "limit", 0, 0, G_OPTION_ARG_INT, &limit, "Evaluate the first N clips only", "N" },
    { "threads", 0, 0, G_OPTION_ARG_INT, &threads, "Worker threads (default 2)", "N" },
    { "voice", 0, 0, G_OPTION_ARG_STRING, &voice, "espeak-ng voice of the reference (en)",
      "VOICE" },
    { "rate", 0, 0, G_OPTION_ARG_INT, &rate, "Reference speech rate, words per minute", "WPM" },
    { "no-refine", 0, 0, G_OPTION_ARG_NONE, &no_refine, "Skip the boundary refinement", NULL },
    { "quiet", 'q', 0, G_OPTION_ARG_NONE, &quiet, "No progress line", NULL },
    { NULL }
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("[RECORDING]");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) given = NULL;
  g_autoptr (ThTiming) result = NULL;
  g_autoptr (GHashTable) table = NULL;
  ThAlignOptions opts;
  const char *text;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_set_summary (ctx,
      "Aligns the phonemes of a transcript (espeak-ng) to a recording's audio and writes\n"
      "them as a TextGrid or JSON; or, with --eval-dir, measures the accuracy over a\n"
      "recordings directory.");
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    fprintf (stderr, "th-align: %s\n", error->message);
    return 1;
  }
  text = transcript;
  th_align_options_init (&opts);
  opts.tts.voice = voice;
  opts.tts.rate = rate;
  opts.refine = !no_refine;

  if (eval) {
    if (argc > 1) {
      fprintf (stderr, "th-align: --eval-dir takes no recording\n");
      return 1;
    }
    return eval_dir (eval, &opts, (guint) MAX (limit, 0), (guint) CLAMP (threads, 1, 64),
                     !quiet && isatty (2));
  }

  if (argc != 2) {
    fprintf (stderr, "th-align: give one recording (see --help)\n");
    return 1;
  }
  if (words) {
    given = th_timing_read_file (words, NULL, &error);
    if (given == NULL) {
      fprintf (stderr, "th-align: %s\n", error->message);
      return 1;
    }
  }
  if (transcripts) {
    g_autofree char *id = basename_id (argv[1]);
    table = th_recordings_read_transcripts (transcripts, NULL, &error);
    if (table == NULL) {
      fprintf (stderr, "th-align: %s\n", error->message);
      return 1;
    }
    text = g_hash_table_lookup (table, id);
    if (text == NULL && given == NULL) {
      fprintf (stderr, "th-align: %s has no transcript for \"%s\"\n", transcripts, id);
      return 1;
    }
  }
  if (text == NULL && given == NULL) {
    fprintf (stderr, "th-align: give --transcript, --transcripts or --words\n");
    return 1;
  }
  result = align_one (argv[1], text, given, &opts, NULL, &error);
  if (result == NULL) {
    fprintf (stderr, "th-align: %s: %s\n", argv[1], error->message);
    return 1;
  }
  if (out) {
    if (!th_timing_write_file (result, out, format, &error)) {
      fprintf (stderr, "th-align: %s\n", error->message);
      return 1;
    }
  } else {
    g_autofree char *s = format && g_ascii_strcasecmp (format, "json") == 0
                         ? th_timing_to_json (result) : th_timing_to_textgrid (result);
    fputs (s, stdout);
  }
  return 0;
}
