/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-bench: speed and search quality of unit selection on random unit tables.
 *
 * Prints, for tables of 1k, 10k and 100k units (15 visemes, 24 feature
 * dimensions): frames per second (of this thread's CPU time, fastest run) of the batch search with all candidates and with
 * K = 100 and 200 (and the factor over real time at 25 fps), the path-cost gap of
 * pruning against no pruning, and the gap of the incremental search against the
 * batch search for lookaheads L (0 .. 48), each with the latency it gives
 * ((L + n) frames at 25 fps). Single-threaded: one core.
 *
 *   th-bench [--sizes 1000,10000,100000] [--frames 1500] [--utterances 20] [--seed 1]
 *            [--candidates 0,100,200] (0: all) [--lookaheads 0,2,4,8,16,24,32,48]
 *            [--wtraj W] (the trajectory term, 0 = off)
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "th-search.h"
#include "th-units-random.h"

static double
now (void)
{
  return g_get_monotonic_time () / 1e6;
}

/* CPU seconds of this thread: on a shared machine wall time counts the other
 * processes too, and the figures are those of one core. */
static double
cpu_now (void)
{
  struct timespec ts;
  clock_gettime (CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec / 1e9;
}

typedef struct {
  double fps;
  double pc;
} Run;

/* Frames per CPU second of the batch search over TARGETS: the fastest of the
 * runs in at least 1.5 s of CPU (on a shared machine the other processes slow some
 * runs down through the caches; the fastest is the search's own speed). */
static Run
time_batch (const ThUnitTable *t, const ThCostParams *p, const guint8 *targets, guint n,
            guint k)
{
  Run run = { 0 };
  double start = cpu_now (), fastest = G_MAXDOUBLE;

  do {
    double t0 = cpu_now ();
    g_autoptr (ThPath) path = th_viterbi_search (t, p, targets, n, k, NULL);
    fastest = MIN (fastest, cpu_now () - t0);
    run.pc = path->pc;
  } while (cpu_now () - start < 1.5);
  run.fps = n / MAX (fastest, 1e-9);
  return run;
}

static ThCostParams bench_params;
static guint lags[64];
static guint n_lags;
static guint ks[16];
static guint n_ks;

static void
bench_size (guint n_units, guint n_frames, guint n_utterances, guint32 seed)
{
  g_autoptr (ThUnitTable) t = th_unit_table_new_random (n_units, seed);
  g_autofree guint8 *targets = th_random_targets (n_frames, seed + 1);
  ThCostParams p;
  Run runs[G_N_ELEMENTS (ks)];
  guint frames_all = n_frames;

  p = bench_params;
  th_cost_params_resolve (&p, t);
  /* without pruning the largest table takes long: fewer frames */
  if (n_units >= 50000)
    frames_all = MIN (n_frames, 250u);

  printf ("\n%u units, %u sequences, %u frames of targets\n", n_units,
          th_unit_table_unit (t, n_units - 1)->sequence + 1, n_frames);
  for (guint i = 0; i < n_ks; i++) {
    guint n = ks[i] ? n_frames : frames_all;
    char name[16] = "all";
    fprintf (stderr, "  batch K=%u ...\r", ks[i]);
    runs[i] = time_batch (t, &p, targets, n, ks[i]);
    if (ks[i] == 0 && n != n_frames)
      runs[i].pc = -1;  /* not comparable: computed on fewer frames */
    if (ks[i])
      g_snprintf (name, sizeof name, "%u", ks[i]);
    printf ("  batch   K=%-4s %10.0f frames/s  %8.0fx real time at 25 fps\n", name, runs[i].fps,
            runs[i].fps / 25.0);
  }
  /* pruning gap on the frames that the unpruned search covered */
  if (ks[0] == 0) {
    g_autoptr (ThPath) all = th_viterbi_search (t, &p, targets, frames_all, 0, NULL);
    for (guint i = 1; i < n_ks; i++) {
      g_autoptr (ThPath) pruned = th_viterbi_search (t, &p, targets, frames_all, ks[i], NULL);
      printf ("  pruning gap K=%u: %+.4f%% of the path cost (over %u frames)\n", ks[i],
              100.0 * (pruned->pc - all->pc) / all->pc, frames_all);
    }
  }
  /* incremental against batch, K = 200, over utterances of 2-10 s */
  for (guint l = 0; l < n_lags; l++) {
    double gap_sum = 0.0, gap_max = 0.0, start = now ();
    guint frames = 0;
    for (guint u = 0; u < n_utterances; u++) {
      guint len = 50 + (u * 37) % 200;
      g_autofree guint8 *utt = th_random_targets (len, seed * 1000 + u);
      g_autoptr (ThPath) batch = th_viterbi_search (t, &p, utt, len, 200, NULL);
      g_autoptr (ThPath) inc = th_search_run (t, &p, utt, len, 200, lags[l], NULL);
      double gap = (inc->pc - batch->pc) / batch->pc;
      gap_sum += gap;
      gap_max = MAX (gap_max, gap);
      frames += len;
      fprintf (stderr, "  incremental L=%u: %u/%u\r", lags[l], u + 1, n_utterances);
    }
    printf ("  incremental L=%-2u K=200: gap %+.4f%% mean, %+.4f%% max over %u utterances;"
            " latency %u frames = %u ms (batch + incremental %0.f frames/s)\n",
            lags[l], 100.0 * gap_sum / n_utterances, 100.0 * gap_max, n_utterances,
            lags[l] + p.n, (lags[l] + p.n) * 40, frames / (now () - start));
  }
}

int
main (int argc, char **argv)
{
  g_autofree char *sizes = g_strdup ("1000,10000,100000");
  g_autofree char *lookaheads = g_strdup ("0,2,4,8,16,24,32,48");
  g_autofree char *candidates = g_strdup ("0,100,200");
  g_auto (GStrv) lag_list = NULL, k_list = NULL;
  int frames = 1500, utterances = 20, seed = 1, p = TH_COST_DEFAULT_P;
  double wtc = TH_COST_DEFAULT_WTC, wcc = TH_COST_DEFAULT_WEIGHT;
  double wccf = TH_COST_DEFAULT_WEIGHT, wccg = TH_COST_DEFAULT_WEIGHT, wtraj = TH_COST_DEFAULT_WTRAJ;
  double beta2 = TH_COST_DEFAULT_BETA2;
  GOptionEntry entries[] = {
    { "wtc", 0, 0, G_OPTION_ARG_DOUBLE, &wtc, "Weight of the target cost", "W" },
    { "wcc", 0, 0, G_OPTION_ARG_DOUBLE, &wcc, "Weight of the concatenation cost", "W" },
    { "wccf", 0, 0, G_OPTION_ARG_DOUBLE, &wccf, "Weight of the visual cost", "W" },
    { "wccg", 0, 0, G_OPTION_ARG_DOUBLE, &wccg, "Weight of the skip cost", "W" },
    { "wtraj", 0, 0, G_OPTION_ARG_DOUBLE, &wtraj,
      "Weight of the trajectory term (random tables carry a predictor; default 0: off)", "W" },
    { "beta2", 0, 0, G_OPTION_ARG_DOUBLE, &beta2, "Skip cost growth", "B" },
    { "p", 0, 0, G_OPTION_ARG_INT, &p, "Skip cost saturation (frames)", "P" },
    { "sizes", 0, 0, G_OPTION_ARG_STRING, &sizes, "Table sizes, comma separated", "N,N" },
    { "candidates", 0, 0, G_OPTION_ARG_STRING, &candidates,
      "K of the batch timings, comma separated (0: all; the pruning gaps need 0 first)", "K,K" },
    { "lookaheads", 0, 0, G_OPTION_ARG_STRING, &lookaheads,
      "Lookaheads L of the incremental search, comma separated", "L,L" },
    { "frames", 0, 0, G_OPTION_ARG_INT, &frames, "Target frames per timing run", "N" },
    { "utterances", 0, 0, G_OPTION_ARG_INT, &utterances, "Utterances for the lookahead gaps", "N" },
    { "seed", 0, 0, G_OPTION_ARG_INT, &seed, "Random seed", "N" },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("- unit selection benchmark");
  g_autoptr (GError) error = NULL;
  g_auto (GStrv) list = NULL;

  g_option_context_add_main_entries (ctx, entries, NULL);
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    fprintf (stderr, "th-bench: %s\n", error->message);
    return 2;
  }
  if (frames < 10 || utterances < 1) {
    fprintf (stderr, "th-bench: --frames must be >= 10 and --utterances >= 1\n");
    return 2;
  }
  lag_list = g_strsplit (lookaheads, ",", -1);
  for (int i = 0; lag_list[i] && *lag_list[i]; i++) {
    guint64 l = g_ascii_strtoull (lag_list[i], NULL, 10);
    if (n_lags == G_N_ELEMENTS (lags) || l > 1000) {
      fprintf (stderr, "th-bench: --lookaheads: at most 64 values of 0 .. 1000\n");
      return 2;
    }
    lags[n_lags++] = (guint) l;
  }
  k_list = g_strsplit (candidates, ",", -1);
  for (int i = 0; k_list[i] && *k_list[i]; i++) {
    guint64 k = g_ascii_strtoull (k_list[i], NULL, 10);
    if (n_ks == G_N_ELEMENTS (ks) || k > 100000) {
      fprintf (stderr, "th-bench: --candidates: at most 16 values of 0 .. 100000\n");
      return 2;
    }
    ks[n_ks++] = (guint) k;
  }
  if (n_ks == 0) {
    fprintf (stderr, "th-bench: --candidates needs at least one K\n");
    return 2;
  }
  th_cost_params_init (&bench_params);
  bench_params.wtc = wtc;
  bench_params.wcc = wcc;
  bench_params.wccf = wccf;
  bench_params.wccg = wccg;
  bench_params.wtraj = wtraj;
  bench_params.beta2 = beta2;
  bench_params.p = p;
  if (!th_cost_params_validate (&bench_params, NULL, &error)) {
    fprintf (stderr, "th-bench: %s\n", error->message);
    return 2;
  }
  printf ("th-bench: unit selection on random tables (one thread); wtc %g wcc %g wccf %g"
          " wccg %g wtraj %g beta2 %g p %d\n", wtc, wcc, wccf, wccg, wtraj, beta2, p);
  list = g_strsplit (sizes, ",", -1);
  for (int i = 0; list[i]; i++) {
    guint64 n = g_ascii_strtoull (list[i], NULL, 10);
    if (n < 100 || n > 10000000) {
      fprintf (stderr, "th-bench: table size %s out of range (100 .. 10^7)\n", list[i]);
      return 2;
    }
    bench_size (n, frames, utterances, seed);
  }
  return 0;
}
