/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-bench-select: unit selection on a speaker database, as unitselect runs it.
 *
 * For the database's held-out sentences (never offered as units) it takes the
 * phoneme of every recorded frame from the first sound on as the target (the
 * leading silence gets the rest mouth in unitselect, unsearched) and prints:
 * - the path-cost gap of the incremental search against the batch search for
 *   each lookahead L, with the latency it gives ((L + n) frames);
 * - frames per second and CPU use of the unitselect element itself, in a
 *   pipeline phonemesrc location=... ! unitselect ! fakesink over the same
 *   sentences (the batch search's speed alongside, from the same run).
 *
 *   th-bench-select speaker.thdb [--lookaheads 2,4,8,16,24,32,48] [--candidates 200] [--repeat 3]
 */
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <stdio.h>
#include <sys/resource.h>

#include "th-db.h"
#include "th-search.h"
#include "th-timing.h"

static double
now (void)
{
  return g_get_monotonic_time () / 1e6;
}

static double
cpu_seconds (void)
{
  struct rusage ru;
  getrusage (RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

typedef struct {
  char *name;
  guint8 *targets;
  guint n_frames;
} Sentence;

static GPtrArray *
held_out_sentences (ThDb *db)
{
  GPtrArray *out = g_ptr_array_new ();
  for (guint s = 0; s < th_db_n_sequences (db); s++) {
    guint first, n;
    Sentence *sen;
    if (!th_db_sequence_held_out (db, s))
      continue;
    th_db_sequence_units (db, s, &first, &n);
    sen = g_new0 (Sentence, 1);
    sen->name = g_strdup (th_db_sequence_name (db, s));
    sen->targets = g_new (guint8, MAX (n, 1));
    sen->n_frames = 0;
    for (guint i = 0; i < n; i++) {
      ThDbUnit unit;
      th_db_get_unit (db, first + i, &unit);
      /* unitselect gives the frames before an utterance's first sound the rest
       * mouth without searching them: so does the comparison */
      if (sen->n_frames == 0 && unit.phoneme == TH_PH_SIL)
        continue;
      sen->targets[sen->n_frames++] = unit.phoneme;
    }
    if (sen->n_frames == 0) {
      g_free (sen->name);
      g_free (sen->targets);
      g_free (sen);
      continue;
    }
    g_ptr_array_add (out, sen);
  }
  return out;
}

/* The sentences one after the other, with a second of silence between them, as a
 * timing file that phonemesrc reads. Returns the total duration. */
static gint64
write_timing (GPtrArray *sentences, guint fps_n, guint fps_d, const char *path, GError **error)
{
  g_autoptr (ThTiming) timing = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_INTERNAL);
  guint64 frame = 0;

  for (guint s = 0; s < sentences->len; s++) {
    Sentence *sen = g_ptr_array_index (sentences, s);
    for (guint i = 0; i < sen->n_frames;) {
      guint j = i;
      gint64 start;
      while (j < sen->n_frames && sen->targets[j] == sen->targets[i])
        j++;
      start = th_frame_time (frame + i, fps_n, fps_d);
      if (sen->targets[i] != TH_PH_SIL
          && !th_timing_append (timing, start, th_frame_time (frame + j, fps_n, fps_d) - start,
                                th_phoneme_name (sen->targets[i]), 0, error))
        return -1;
      i = j;
    }
    frame += sen->n_frames + fps_n / MAX (fps_d, 1);
  }
  if (!th_timing_write_file (timing, path, "json", error))
    return -1;
  return th_frame_time (frame, fps_n, fps_d);
}

static gboolean
bench_element (const char *db_path, const char *timing_path, guint k, guint lag, gint64 duration,
               guint fps_n, guint fps_d)
{
  g_autoptr (GError) error = NULL;
  g_autofree char *desc = g_strdup_printf (
      "phonemesrc location=\"%s\" name=s s.phonemes ! unitselect database=\"%s\" candidates=%u"
      " lookahead=%u ! fakesink sync=false s.audio ! fakesink sync=false",
      timing_path, db_path, k, lag);
  /* fatal errors: a missing element must not leave a pipeline that never ends */
  GstElement *pipeline = gst_parse_launch_full (desc, NULL, GST_PARSE_FLAG_FATAL_ERRORS, &error);
  GstBus *bus;
  GstMessage *msg;
  double wall, cpu, frames = (double) duration * fps_n / fps_d / 1e9;

  if (!pipeline) {
    fprintf (stderr, "th-bench-select: %s\n", error->message);
    return FALSE;
  }
  bus = gst_element_get_bus (pipeline);
  wall = now ();
  cpu = cpu_seconds ();
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  wall = now () - wall;
  cpu = cpu_seconds () - cpu;
  if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    gst_message_parse_error (msg, &error, NULL);
    fprintf (stderr, "th-bench-select: %s\n", error->message);
  } else {
    printf ("  unitselect element, L=%u K=%u: %.0f frames/s (%.0fx real time), CPU %.0f%% of one core\n",
            lag, k, frames / wall, frames / wall * fps_d / fps_n, 100.0 * cpu / wall);
  }
  gst_message_unref (msg);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
  return error == NULL;
}

int
main (int argc, char **argv)
{
  g_autofree char *lookaheads = g_strdup ("2,4,8,16,24,32,48");
  int k = 200;
  GOptionEntry entries[] = {
    { "lookaheads", 0, 0, G_OPTION_ARG_STRING, &lookaheads, "Lookaheads L to compare", "L,L" },
    { "candidates", 0, 0, G_OPTION_ARG_INT, &k, "K, candidates per frame", "K" },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("DATABASE - unit selection figures");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = NULL;
  g_autoptr (ThUnitTable) table = NULL;
  g_auto (GStrv) lags = NULL;
  g_autofree char *tmpdir = NULL, *timing_path = NULL;
  GPtrArray *sentences;
  ThCostParams params;
  guint fps_n, fps_d, total = 0;
  double t0;
  gint64 duration;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error) || argc != 2 || k < 0) {
    fprintf (stderr, "th-bench-select: %s\n", error ? error->message : "give one database");
    return 2;
  }
  t0 = now ();
  db = th_db_open (argv[1], &error);
  if (!db) {
    fprintf (stderr, "th-bench-select: %s\n", error->message);
    return 1;
  }
  table = th_db_unit_table (db);
  th_db_get_weights (db, &params);
  th_cost_params_resolve (&params, table);
  th_db_fps (db, &fps_n, &fps_d);
  sentences = held_out_sentences (db);
  for (guint s = 0; s < sentences->len; s++)
    total += ((Sentence *) g_ptr_array_index (sentences, s))->n_frames;
  printf ("th-bench-select: %s: %u units, %u held-out sentences (%u frames), opened in %.3f s\n",
          argv[1], th_unit_table_size (table), sentences->len, total, now () - t0);
  if (sentences->len == 0) {
    fprintf (stderr, "th-bench-select: the database has no held-out sentences to test with\n");
    return 1;
  }

  /* batch speed and the optimum */
  {
    double start = now ();
    for (guint s = 0; s < sentences->len; s++) {
      Sentence *sen = g_ptr_array_index (sentences, s);
      g_autoptr (ThPath) p = th_viterbi_search (table, &params, sen->targets, sen->n_frames, k, NULL);
      g_assert (p != NULL);
    }
    printf ("  batch search K=%d: %.0f frames/s\n", k, total / (now () - start));
  }
  lags = g_strsplit (lookaheads, ",", -1);
  for (int l = 0; lags[l]; l++) {
    guint lag = (guint) g_ascii_strtoull (lags[l], NULL, 10);
    double gap_sum = 0.0, gap_max = 0.0;
    for (guint s = 0; s < sentences->len; s++) {
      Sentence *sen = g_ptr_array_index (sentences, s);
      g_autoptr (ThPath) batch = th_viterbi_search (table, &params, sen->targets, sen->n_frames, k, NULL);
      g_autoptr (ThPath) inc = th_search_run (table, &params, sen->targets, sen->n_frames, k, lag, NULL);
      double gap = batch->pc > 0 ? (inc->pc - batch->pc) / batch->pc : 0.0;
      gap_sum += gap;
      gap_max = MAX (gap_max, gap);
      fprintf (stderr, "  L=%u: %u/%u\r", lag, s + 1, sentences->len);
    }
    printf ("  incremental L=%-2u: path-cost gap %+.3f%% mean, %+.3f%% max; latency %u frames = %.0f ms\n",
            lag, 100.0 * gap_sum / sentences->len, 100.0 * gap_max, lag + params.n,
            (lag + params.n) * 1000.0 * fps_d / fps_n);
  }

  tmpdir = g_dir_make_tmp ("th-bench-select-XXXXXX", &error);
  timing_path = g_build_filename (tmpdir, "held-out.json", NULL);
  duration = write_timing (sentences, fps_n, fps_d, timing_path, &error);
  if (duration < 0) {
    fprintf (stderr, "th-bench-select: %s\n", error->message);
    return 1;
  }
  bench_element (argv[1], timing_path, k, 8, duration, fps_n, fps_d);
  g_unlink (timing_path);
  g_rmdir (tmpdir);
  return 0;
}
