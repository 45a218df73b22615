/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-record-synthetic: records the synthetic speaker reading a corpus.
 *
 * Writes the recording layout of DESIGN.md: OUT/ID.mkv (FFV1 + FLAC in
 * Matroska), OUT/transcripts.tsv, OUT/align/ID.TextGrid (the true phoneme
 * timings) and OUT/truth/ID.json (per-frame ground truth). Sentences render in
 * worker threads, each with its own OSMesa context; every take depends only on
 * its text, its index and the seed, so the output is the same for the same seed.
 */
#include <errno.h>
#include <gio/gio.h>
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "th-corpus.h"
#include "th-atomic-file.h"
#include "th-head-render.h"
#include "th-image.h"
#include "th-mkv-writer.h"
#include "th-synth-take.h"

/* The embedded default speaker's recording: the first sentences of the corpus,
 * small enough to render in under two minutes on two cores. */
#define DEFAULT_SENTENCES 40
#define STAMP_NAME "complete.stamp"
#define STAMP_VERSION "th-record-synthetic model " G_STRINGIFY (TH_SYNTH_MODEL_VERSION)

typedef struct {
  char *out;
  GPtrArray *sentences;   /* ThSentence, the ones to record */
  ThSynthTake **takes;    /* per sentence, synthesized up front */
  const char *voice;
  guint64 seed;
  guint width, height;
  int fps_n, fps_d;
  /* shared by the workers */
  gint next;              /* atomic: next sentence to take */
  gint frames_done;       /* atomic */
  gint takes_done;        /* atomic */
  gint failed;            /* atomic: stop early */
  GMutex lock;
  GError *error;          /* the first failure, under lock */
  double audio_seconds;   /* under lock */
} Job;

static void
job_fail (Job *job, GError *error)
{
  g_mutex_lock (&job->lock);
  if (job->error == NULL)
    job->error = error;
  else
    g_error_free (error);
  g_mutex_unlock (&job->lock);
  g_atomic_int_set (&job->failed, 1);
}

static guint64
take_seed (const Job *job, guint index)
{
  return job->seed * G_GUINT64_CONSTANT (1000003) + index;
}

static gboolean
record_one (Job *job, ThHeadRenderer *renderer, guint index, GError **error)
{
  const ThSentence *s = g_ptr_array_index (job->sentences, index);
  g_autoptr (ThSynthTake) take = NULL;
  g_autofree ThRenderTruth *truths = NULL;
  g_autofree guint8 *frame = NULL;
  g_autofree char *mkv = NULL, *grid = NULL, *json_path = NULL, *json = NULL;
  ThMkvWriter *writer;
  guint64 vhash = TH_SYNTH_HASH_INIT, ahash = TH_SYNTH_HASH_INIT;
  gsize frame_size = (gsize) job->width * job->height * 4;

  take = g_steal_pointer (&job->takes[index]);
  mkv = g_strdup_printf ("%s/%s.mkv", job->out, s->id);
  writer = th_mkv_writer_new (mkv, job->width, job->height, job->fps_n, job->fps_d,
                              th_tts_sample_rate (), error);
  if (writer == NULL)
    return FALSE;

  truths = g_new0 (ThRenderTruth, take->n_frames);
  frame = g_malloc (frame_size);
  for (guint64 i = 0; i < take->n_frames; i++) {
    ThFaceState state;
    ThHeadPose pose;
    /* the audio of this frame's interval, on the exact frame grid */
    gsize a0 = (gsize) ((th_frame_time (i, job->fps_n, job->fps_d) * th_tts_sample_rate () + TH_SECOND / 2) / TH_SECOND);
    gsize a1 = (gsize) ((th_frame_time (i + 1, job->fps_n, job->fps_d) * th_tts_sample_rate () + TH_SECOND / 2) / TH_SECOND);

    if (g_atomic_int_get (&job->failed)) {
      th_mkv_writer_free (writer);
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_CANCELLED, "cancelled");
      return FALSE;
    }
    a1 = MIN (a1, take->n_samples);
    th_synth_take_frame (take, i, &state, &pose);
    th_head_renderer_draw (renderer, &state, &pose, frame, &truths[i]);
    vhash = th_synth_hash (vhash, frame, frame_size);
    if (!th_mkv_writer_push (writer, frame, take->samples + a0, a1 > a0 ? a1 - a0 : 0, error)) {
      th_mkv_writer_free (writer);
      g_prefix_error (error, "%s: ", mkv);
      return FALSE;
    }
    g_atomic_int_inc (&job->frames_done);
  }
  if (!th_mkv_writer_finish (writer, error)) {
    g_prefix_error (error, "%s: ", mkv);
    return FALSE;
  }
  ahash = th_synth_hash (ahash, take->samples, take->n_samples * sizeof (gint16));

  grid = g_strdup_printf ("%s/align/%s.TextGrid", job->out, s->id);
  if (!th_timing_write_file (take->timing, grid, "textgrid", error))
    return FALSE;
  json_path = g_strdup_printf ("%s/truth/%s.json", job->out, s->id);
  json = th_synth_take_truth_json (take, s->id, job->width, job->height, truths, vhash, ahash);
  if (!th_atomic_file_set_contents (json_path, json, -1, error))
    return FALSE;

  g_mutex_lock (&job->lock);
  job->audio_seconds += (double) take->n_samples / th_tts_sample_rate ();
  g_mutex_unlock (&job->lock);
  return TRUE;
}

static gpointer
worker (gpointer data)
{
  Job *job = data;
  GError *error = NULL;
  g_autoptr (ThHeadRenderer) renderer = th_head_renderer_new (job->width, job->height, &error);

  if (renderer == NULL) {
    job_fail (job, error);
    return NULL;
  }
  for (;;) {
    guint index = g_atomic_int_add (&job->next, 1);
    if (index >= job->sentences->len || g_atomic_int_get (&job->failed))
      break;
    if (!record_one (job, renderer, index, &error)) {
      job_fail (job, error);
      break;
    }
    g_atomic_int_inc (&job->takes_done);
  }
  return NULL;
}

static gboolean
write_transcripts (const Job *job, GError **error)
{
  g_autoptr (GString) tsv = g_string_new (NULL);
  g_autofree char *path = g_strdup_printf ("%s/transcripts.tsv", job->out);
  for (guint i = 0; i < job->sentences->len; i++) {
    const ThSentence *s = g_ptr_array_index (job->sentences, i);
    g_string_append_printf (tsv, "%s\t%s\n", s->id, s->text);
  }
  return th_atomic_file_set_contents (path, tsv->str, (gssize) tsv->len, error);
}

static gboolean
prepare_out (const char *out, GError **error)
{
  const char *subs[] = { "", "/align", "/truth" };
  for (guint i = 0; i < G_N_ELEMENTS (subs); i++) {
    g_autofree char *dir = g_strconcat (out, subs[i], NULL);
    g_autofree char *probe = g_strconcat (dir, "/.th-write-test", NULL);
    if (g_mkdir_with_parents (dir, 0755) != 0 || !g_file_set_contents (probe, "", 0, NULL)) {
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_PERMISSION_DENIED,
                   "cannot write to the output directory %s: %s", dir, g_strerror (errno));
      return FALSE;
    }
    g_unlink (probe);
  }
  return TRUE;
}

static void
free_takes (Job *job)
{
  for (guint i = 0; job->takes && i < job->sentences->len; i++)
    th_synth_take_free (job->takes[i]);
  g_clear_pointer (&job->takes, g_free);
}

static gboolean
record_all (Job *job, int n_threads, gboolean progress, GError **error)
{
  GThread *threads[16];
  gint64 t0 = g_get_monotonic_time ();
  int n = CLAMP (n_threads, 1, (int) G_N_ELEMENTS (threads));

  if (!prepare_out (job->out, error) || !write_transcripts (job, error))
    return FALSE;
  /* GStreamer only when there is something to encode (main deinitializes it) */
  gst_init (NULL, NULL);
  /* speech first, in order, in this thread: espeak-ng's output depends a little
   * on what it spoke before, so a fixed order keeps the audio reproducible */
  job->takes = g_new0 (ThSynthTake *, job->sentences->len);
  for (guint i = 0; i < job->sentences->len; i++) {
    const ThSentence *s = g_ptr_array_index (job->sentences, i);
    ThTtsOptions tts;
    th_synth_voice_for (job->seed, i, job->voice, &tts);
    job->takes[i] = th_synth_take_new (s->text, &tts, job->fps_n, job->fps_d,
                                       take_seed (job, i), error);
    if (job->takes[i] == NULL) {
      g_prefix_error (error, "sentence %s: ", s->id);
      free_takes (job);
      return FALSE;
    }
  }
  n = MIN (n, (int) job->sentences->len);
  for (int i = 0; i < n; i++)
    threads[i] = g_thread_new ("th-record", worker, job);
  for (;;) {
    int done = g_atomic_int_get (&job->takes_done);
    if (progress)
      fprintf (stderr, "\rrecording: %d/%u sentences, %d frames, %.1f s", done,
               job->sentences->len, g_atomic_int_get (&job->frames_done),
               (g_get_monotonic_time () - t0) / 1e6);
    if (done >= (int) job->sentences->len || g_atomic_int_get (&job->failed))
      break;
    g_usleep (G_USEC_PER_SEC / 5);
  }
  for (int i = 0; i < n; i++)
    g_thread_join (threads[i]);
  free_takes (job);
  if (progress)
    fprintf (stderr, "\n");
  if (job->error) {
    g_propagate_error (error, job->error);
    job->error = NULL;
    return FALSE;
  }
  printf ("recorded %u sentences (%d frames, %.1f s of audio) into %s in %.1f s\n",
          job->sentences->len, g_atomic_int_get (&job->frames_done), job->audio_seconds,
          job->out, (g_get_monotonic_time () - t0) / 1e6);
  return TRUE;
}

/* A sheet of the frames in the middle of each phoneme of sentence INDEX, labelled. */
static gboolean
contact_sheet (const Job *job, guint index, const char *path, GError **error)
{
  const ThSentence *s = g_ptr_array_index (job->sentences, index);
  const guint cols = 6, max_tiles = 36;
  guint tw = job->width / 3, th = job->height / 3, n = 0, rows, sw, sh;
  ThTtsOptions tts;
  g_autoptr (ThSynthTake) take = NULL;
  g_autoptr (ThHeadRenderer) renderer = NULL;
  g_autofree guint8 *frame = NULL, *sheet = NULL;
  guint64 picks[36];
  const char *labels[36];

  th_synth_voice_for (job->seed, index, job->voice, &tts);
  take = th_synth_take_new (s->text, &tts, job->fps_n, job->fps_d, take_seed (job, index), error);
  if (take == NULL || !(renderer = th_head_renderer_new (job->width, job->height, error)))
    return FALSE;
  for (guint i = 0; i < th_timing_n_segments (take->timing) && n < max_tiles; i++) {
    const ThSegment *seg = th_timing_segment (take->timing, i);
    guint64 f = th_frame_count (seg->start + seg->duration / 2, job->fps_n, job->fps_d);
    if (seg->flags & TH_SEGMENT_PAUSE || f >= take->n_frames || (n && picks[n - 1] == f))
      continue;
    picks[n] = f;
    labels[n++] = th_phoneme_name (seg->phoneme);
  }
  rows = MAX ((n + cols - 1) / cols, 1);
  sw = cols * tw;
  sh = rows * th;
  sheet = g_malloc0 ((gsize) sw * sh * 4);
  frame = g_malloc ((gsize) job->width * job->height * 4);
  for (guint k = 0; k < n; k++) {
    ThFaceState st;
    ThHeadPose pose;
    guint x = (k % cols) * tw, y = (k / cols) * th;
    g_autofree char *label = g_strdup_printf ("%" G_GUINT64_FORMAT " %s", picks[k], labels[k]);
    th_synth_take_frame (take, picks[k], &st, &pose);
    th_head_renderer_draw (renderer, &st, &pose, frame, NULL);
    th_image_scale (frame, job->width, job->height, job->width * 4,
                    sheet + (gsize) y * sw * 4 + x * 4, tw, th, (gsize) sw * 4);
    th_image_draw_text (sheet, sw, sh, (gsize) sw * 4, x + 4, y + 4, MAX (1, (int) th / 80),
                        label, 0xffff40);
  }
  return th_image_write_png (path, sheet, sw, sh, (gsize) sw * 4, error);
}

static char *
cache_dir (void)
{
  const char *env = g_getenv ("TH_CACHE_DIR");
  if (env && *env)
    return g_build_filename (env, "default-speaker", NULL);
  return g_build_filename (g_get_user_cache_dir (), "talkinghead", "default-speaker", NULL);
}

static char *
stamp_text (const Job *job)
{
  return g_strdup_printf ("%s\nsentences %u\nseed %" G_GUINT64_FORMAT "\nsize %ux%u\nfps %d/%d\n",
                          STAMP_VERSION, job->sentences->len, job->seed, job->width,
                          job->height, job->fps_n, job->fps_d);
}

int
main (int argc, char **argv)
{
  g_autofree char *out = NULL, *corpus = NULL, *voice = NULL, *fps = NULL, *sheet = NULL;
  g_autofree char *select_pool = NULL, *count = NULL;
  g_auto (GStrv) texts = NULL;
  int sentences = -1, width = 640, height = 480, threads = 2, sheet_index = 0;
  gint64 seed = 1;
  gboolean coverage = FALSE, default_speaker = FALSE, quiet = FALSE;
  const GOptionEntry entries[] = {
    { "out", 'o', 0, G_OPTION_ARG_FILENAME, &out, "Output directory", "DIR" },
    { "corpus", 'c', 0, G_OPTION_ARG_FILENAME, &corpus, "Sentences, one a line or ID<TAB>text (default: the embedded English corpus)", "FILE" },
    { "text", 't', 0, G_OPTION_ARG_STRING_ARRAY, &texts, "A sentence to record (repeatable; instead of a corpus)", "TEXT" },
    { "sentences", 'n', 0, G_OPTION_ARG_INT, &sentences, "Record the first N sentences, 0 = all (default: 40 of the embedded corpus, all of a file)", "N" },
    { "seed", 's', 0, G_OPTION_ARG_INT64, &seed, "Seed of voice variation and head motion (default 1)", "SEED" },
    { "width", 'W', 0, G_OPTION_ARG_INT, &width, "Frame width (default 640)", "PX" },
    { "height", 'H', 0, G_OPTION_ARG_INT, &height, "Frame height (default 480)", "PX" },
    { "fps", 'f', 0, G_OPTION_ARG_STRING, &fps, "Frame rate N or N/D (default 25)", "RATE" },
    { "voice", 'v', 0, G_OPTION_ARG_STRING, &voice, "espeak-ng voice of the recording (default en-us+m3)", "VOICE" },
    { "threads", 'j', 0, G_OPTION_ARG_INT, &threads, "Worker threads (default 2)", "N" },
    { "contact-sheet", 0, 0, G_OPTION_ARG_FILENAME, &sheet, "Write a PNG of one sentence's phoneme frames", "PNG" },
    { "contact-sentence", 0, 0, G_OPTION_ARG_INT, &sheet_index, "Which sentence the contact sheet shows (from 0)", "I" },
    { "coverage", 0, 0, G_OPTION_ARG_NONE, &coverage, "Report phoneme and diphone coverage of the sentences and exit", NULL },
    { "select", 0, 0, G_OPTION_ARG_FILENAME, &select_pool, "Pick --sentences sentences of POOL greedily for coverage, print them", "POOL" },
    { "default-speaker", 0, 0, G_OPTION_ARG_NONE, &default_speaker, "Make the embedded default speaker's recording in the cache unless there; print its path", NULL },
    { "count", 0, 0, G_OPTION_ARG_FILENAME, &count, "Decode a recording and print its video frames and audio samples", "MKV" },
    { "quiet", 'q', 0, G_OPTION_ARG_NONE, &quiet, "No progress line", NULL },
    { NULL }
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("- record the synthetic speaker");
  g_autoptr (GError) error = NULL;
  g_autoptr (GPtrArray) all = NULL;
  Job job = { 0 };
  guint limit;

  g_option_context_add_main_entries (ctx, entries, NULL);
  if (!g_option_context_parse (ctx, &argc, &argv, &error))
    goto fail;
  /* interrupted, it leaves every file whole or absent (a clip being written is removed) */
  th_atomic_file_cleanup_on_signals ();
  job.fps_n = 25;
  job.fps_d = 1;
  if (fps && !th_frame_rate_parse (fps, &job.fps_n, &job.fps_d)) {
    g_set_error (&error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE, "bad frame rate \"%s\"", fps);
    goto fail;
  }
  if (width < 16 || height < 16 || width > 4096 || height > 4096 || threads < 1) {
    g_set_error (&error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                 "bad size %dx%d or thread count %d", width, height, threads);
    goto fail;
  }

  if (count) {
    guint64 frames = 0, samples = 0;
    gst_init (NULL, NULL);
    if (!th_mkv_count (count, &frames, &samples, &error))
      goto fail;
    printf ("frames %" G_GUINT64_FORMAT " samples %" G_GUINT64_FORMAT "\n", frames, samples);
    gst_deinit ();
    return EXIT_SUCCESS;
  }

  if (select_pool) {
    g_autoptr (GPtrArray) pool = th_corpus_load (select_pool, &error);
    g_autoptr (GPtrArray) picked = NULL;
    if (pool == NULL || !(picked = th_corpus_select (pool, sentences > 0 ? (guint) sentences : pool->len, voice ? voice : "en-us", &error)))
      goto fail;
    for (guint i = 0; i < picked->len; i++)
      printf ("%s\n", ((ThSentence *) g_ptr_array_index (picked, i))->text);
    return EXIT_SUCCESS;
  }

  if (texts) {
    all = g_ptr_array_new_with_free_func (th_sentence_free);
    for (guint i = 0; texts[i]; i++) {
      g_autofree char *id = g_strdup_printf ("s%03u", i + 1);
      g_ptr_array_add (all, th_sentence_new (id, texts[i]));
    }
  } else if (!(all = th_corpus_load (corpus, &error))) {
    goto fail;
  }
  limit = sentences < 0 ? (corpus || texts ? all->len : DEFAULT_SENTENCES)
        : sentences == 0 ? all->len : (guint) sentences;
  if (default_speaker)
    limit = MIN (DEFAULT_SENTENCES, all->len);
  g_ptr_array_set_size (all, MIN (limit, all->len));
  if (all->len == 0) {
    g_set_error (&error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE, "no sentences to record");
    goto fail;
  }
  for (guint i = 0; i < all->len; i++) {
    ThSentence *s = g_ptr_array_index (all, i);
    if (*g_strstrip (s->text) == '\0') {
      g_set_error (&error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                   "sentence %u (%s) is empty", i + 1, s->id);
      goto fail;
    }
  }
  if (voice && !th_tts_voice_exists (voice, &error))
    goto fail;

  if (coverage) {
    ThCoverage cov;
    if (!th_corpus_coverage (all, all->len, voice ? voice : "en-us", &cov, &error))
      goto fail;
    printf ("%u sentences: phonemes %u of %u (%.1f%%)%s%s, diphones %u distinct "
            "(of %u ordered pairs incl. silence)\n",
            all->len, cov.n_phonemes, cov.n_phonemes_total,
            100.0 * cov.n_phonemes / cov.n_phonemes_total, *cov.missing ? ", missing " : "",
            cov.missing, cov.n_diphones, TH_N_PHONEMES * TH_N_PHONEMES);
    th_coverage_clear (&cov);
    return EXIT_SUCCESS;
  }

  job.sentences = all;
  job.voice = voice;
  job.seed = (guint64) seed;
  job.width = width;
  job.height = height;
  g_mutex_init (&job.lock);

  if (default_speaker) {
    g_autofree char *dir = cache_dir ();
    g_autofree char *stamp = g_build_filename (dir, STAMP_NAME, NULL);
    g_autofree char *want = stamp_text (&job), *have = NULL;
    if (!(g_file_get_contents (stamp, &have, NULL, NULL) && g_str_equal (have, want))) {
      g_unlink (stamp);
      job.out = dir;
      if (!record_all (&job, threads, !quiet, &error))
        goto fail;
      /* last: a stamp means every file before it is complete */
      if (!th_atomic_file_set_contents (stamp, want, -1, &error))
        goto fail;
    }
    printf ("%s\n", dir);
    if (gst_is_initialized ())
      gst_deinit ();
    return EXIT_SUCCESS;
  }

  if (out == NULL && sheet == NULL) {
    g_set_error (&error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                 "--out DIR is required (or --contact-sheet, --coverage, --default-speaker)");
    goto fail;
  }
  if (out) {
    job.out = out;
    if (!record_all (&job, threads, !quiet, &error))
      goto fail;
  }
  if (sheet) {
    if (sheet_index < 0 || (guint) sheet_index >= all->len) {
      g_set_error (&error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                   "--contact-sentence %d is not one of the %u sentences", sheet_index, all->len);
      goto fail;
    }
    if (!contact_sheet (&job, sheet_index, sheet, &error))
      goto fail;
  }
  if (gst_is_initialized ())
    gst_deinit ();
  return EXIT_SUCCESS;

fail:
  fprintf (stderr, "th-record-synthetic: %s\n", error ? error->message : "failed");
  if (gst_is_initialized ())
    gst_deinit ();
  return EXIT_FAILURE;
}
