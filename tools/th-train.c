/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-train: Pareto optimization of the unit-selection weights on a speaker
 * database's held-out sentences (paper section 3, Fig. 4 and 5).
 *
 *   th-train DB [-o front.csv] [--json front.json] [--plot front.png] [--store]
 *               [--seed S] [--state state.json] [--jobs 2] [--max-generations G]
 *               [--children N] [--grid N] [--grid-span X] [--trajectory-grid N]
 *               [--validation-every N]
 *               [--max-sentences N] [--candidates K] [--fps N/D] [-q]
 *
 * Generation 0 evaluates the grid of th-pareto.h (ten settings per weight,
 * canonicalised: wtc = 10, wcc = 1; each with the trajectory weight wtraj 0 and 10),
 * every later one `children` combinations bred
 * from the front, each on every training sentence (th-eval.h: the held-out
 * sentences but every 4th), until the front's hypervolume is stable. Then the front
 * goes to CSV and JSON, its 2-D projections (VC_avg, SL_avg and similarity against
 * TC_avg, as the paper's Fig. 5) to a PNG, the chosen point and the default weights
 * are evaluated on the validation sentences, and --store writes the chosen weights
 * into the database (unitselect then uses them by default).
 *
 * --state FILE keeps every evaluated combination: written atomically after each
 * generation, and read back (resumed) when FILE exists; a resumed run gives what
 * the uninterrupted one gives. Progress goes to stderr.
 */
#include <glib/gstdio.h>
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "th-eval.h"
#include "th-atomic-file.h"
#include "th-timing.h"
#include "th-pareto.h"
#include "th-plot.h"

static char *opt_csv = NULL;
static char *opt_json = NULL;
static char *opt_plot = NULL;
static char *opt_state = NULL;
static char *opt_fps = NULL;
static gboolean opt_store = FALSE;
static gboolean opt_quiet = FALSE;
static int opt_seed = 1;
static int opt_jobs = 2;
static int opt_max_generations = -1;
static int opt_children = -1;
static int opt_grid = -1;
static double opt_grid_span = NAN;
static int opt_traj_grid = -1;
static int opt_every = TH_EVAL_DEFAULT_VALIDATION_EVERY;
static int opt_max_sentences = 0;
static int opt_k = TH_EVAL_DEFAULT_K;

static GOptionEntry entries[] = {
  { "output", 'o', 0, G_OPTION_ARG_FILENAME, &opt_csv, "Write the front as CSV", "FILE" },
  { "json", 0, 0, G_OPTION_ARG_FILENAME, &opt_json, "Write the front, choice and validation as JSON", "FILE" },
  { "plot", 0, 0, G_OPTION_ARG_FILENAME, &opt_plot, "Write the front's 2-D projections as PNG", "FILE" },
  { "store", 0, 0, G_OPTION_ARG_NONE, &opt_store, "Store the chosen weights in the database", NULL },
  { "seed", 0, 0, G_OPTION_ARG_INT, &opt_seed, "Seed of the generation operator (default 1)", "S" },
  { "state", 0, 0, G_OPTION_ARG_FILENAME, &opt_state,
    "Keep the state here after each generation; resume from it when it exists", "FILE" },
  { "jobs", 'j', 0, G_OPTION_ARG_INT, &opt_jobs, "Threads (default 2)", "N" },
  { "max-generations", 0, 0, G_OPTION_ARG_INT, &opt_max_generations,
    "Stop after G generations, the grid included (default 25)", "G" },
  { "children", 0, 0, G_OPTION_ARG_INT, &opt_children, "Combinations per generation (default 32)", "N" },
  { "grid", 0, 0, G_OPTION_ARG_INT, &opt_grid, "Settings per weight in the grid (default 10)", "N" },
  { "grid-span", 0, 0, G_OPTION_ARG_DOUBLE, &opt_grid_span,
    "Grid settings from 1/X to X times the default (default 4)", "X" },
  { "trajectory-grid", 0, 0, G_OPTION_ARG_INT, &opt_traj_grid,
    "Trajectory weights in the grid, 0 included (default 2: 0 and 10; 1: the term stays off)", "N" },
  { "validation-every", 0, 0, G_OPTION_ARG_INT, &opt_every,
    "Every Nth held-out sentence is for validation (default 4)", "N" },
  { "max-sentences", 0, 0, G_OPTION_ARG_INT, &opt_max_sentences,
    "Train on the first N training sentences only", "N" },
  { "candidates", 'k', 0, G_OPTION_ARG_INT, &opt_k, "Candidates per frame K (default 200)", "K" },
  { "fps", 0, 0, G_OPTION_ARG_STRING, &opt_fps,
    "The frame rate expected (an error if the database's differs)", "N/D" },
  { "quiet", 'q', 0, G_OPTION_ARG_NONE, &opt_quiet, "No progress line", NULL },
  { NULL }
};

/* ---- parallel evaluation -------------------------------------------------- */

typedef struct {
  const ThEvaluator *ev;
  const double *w;      /* n x TH_PARETO_N_WEIGHTS */
  double *obj;          /* n x 4 */
  double *motion;       /* n x 2: the motion distances of th_pareto_set_motion */
  guint n;
  gint next;            /* atomic */
  gint done;            /* atomic */
  GMutex lock;
  GError *error;
} Batch;

static gpointer
worker (gpointer data)
{
  Batch *b = data;
  for (;;) {
    guint i = g_atomic_int_add (&b->next, 1);
    ThCostParams params;
    ThEvalResult mean;
    GError *error = NULL;
    const double *w;
    if (i >= b->n)
      break;
    w = b->w + (gsize) TH_PARETO_N_WEIGHTS * i;
    th_evaluator_params_with_weights (b->ev, w[0], w[1], w[2], w[3], &params);
    params.wtraj = w[4];
    if (!th_evaluator_run (b->ev, &params, NULL, &mean, &error)) {
      g_mutex_lock (&b->lock);
      if (!b->error)
        b->error = error;
      else
        g_error_free (error);
      g_mutex_unlock (&b->lock);
      mean.tc_avg = mean.vc_avg = mean.sl_avg = mean.similarity = NAN;
    }
    b->obj[4 * i + TH_PARETO_TC] = mean.tc_avg;
    b->obj[4 * i + TH_PARETO_VC] = mean.vc_avg;
    b->obj[4 * i + TH_PARETO_SL] = mean.sl_avg;
    b->obj[4 * i + TH_PARETO_SIM] = mean.similarity;
    b->motion[2 * i] = fabs (log (mean.jerk / mean.jerk_real));
    b->motion[2 * i + 1] = fabs (log (mean.jump_rate / mean.jump_rate_real));
    g_atomic_int_inc (&b->done);
  }
  return NULL;
}

static guint64 total_evals = 0;
static double total_eval_seconds = 0;

static gboolean
evaluate_all (const ThEvaluator *ev, const double *w, double *obj, double *motion, guint n,
              guint jobs, guint generation, const ThPareto *pareto, GError **error)
{
  Batch b = { ev, w, obj, motion, n, 0, 0, { 0 }, NULL };
  GThread *threads[64];
  gint64 t0 = g_get_monotonic_time ();
  guint n_threads = MIN (jobs, MAX (n, 1));

  g_mutex_init (&b.lock);
  for (guint t = 0; t < n_threads; t++)
    threads[t] = g_thread_new ("th-train", worker, &b);
  while ((guint) g_atomic_int_get (&b.done) < n) {
    g_usleep (200000);
    if (!opt_quiet) {
      double s = (g_get_monotonic_time () - t0) / 1e6;
      guint done = g_atomic_int_get (&b.done);
      g_printerr ("\rgeneration %u: %u/%u evaluated, %.1f evals/s, %llu evaluated in all%s",
                  generation, done, n, s > 0 ? done / s : 0.0,
                  (unsigned long long) (th_pareto_n_points (pareto) + done),
                  generation > 0 ? "" : " (grid)");
    }
  }
  for (guint t = 0; t < n_threads; t++)
    g_thread_join (threads[t]);
  g_mutex_clear (&b.lock);
  total_evals += n;
  total_eval_seconds += (g_get_monotonic_time () - t0) / 1e6;
  if (b.error) {
    g_propagate_error (error, b.error);
    return FALSE;
  }
  return TRUE;
}

/* ---- output ----------------------------------------------------------------- */

static gboolean
write_csv (const char *path, const ThPareto *p, const guint *front, guint n, gint chosen,
           GError **error)
{
  GString *s = g_string_new ("index,generation,wtc,wcc,wccf,wccg,wtraj,tc_avg,vc_avg,sl_avg,similarity,chosen\n");
  gboolean ok;
  for (guint i = 0; i < n; i++) {
    const ThParetoPoint *pt = th_pareto_point (p, front[i]);
    char buf[10][G_ASCII_DTOSTR_BUF_SIZE];
    g_string_append_printf (s, "%u,%u,%s,%s,%s,%s,%s,%s,%s,%s,%s,%d\n", front[i], pt->generation,
                            g_ascii_dtostr (buf[0], sizeof buf[0], pt->w[0]),
                            g_ascii_dtostr (buf[1], sizeof buf[1], pt->w[1]),
                            g_ascii_dtostr (buf[2], sizeof buf[2], pt->w[2]),
                            g_ascii_dtostr (buf[3], sizeof buf[3], pt->w[3]),
                            g_ascii_dtostr (buf[8], sizeof buf[8], pt->w[4]),
                            g_ascii_dtostr (buf[4], sizeof buf[4], pt->obj[0]),
                            g_ascii_dtostr (buf[5], sizeof buf[5], pt->obj[1]),
                            g_ascii_dtostr (buf[6], sizeof buf[6], pt->obj[2]),
                            g_ascii_dtostr (buf[7], sizeof buf[7], pt->obj[3]),
                            (gint) front[i] == chosen);
  }
  ok = th_atomic_file_set_contents (path, s->str, (gssize) s->len, error);
  g_string_free (s, TRUE);
  return ok;
}

static void
json_weights (JsonBuilder *b, const double *w)
{
  static const char *const names[TH_PARETO_N_WEIGHTS] = { "wtc", "wcc", "wccf", "wccg", "wtraj" };
  json_builder_begin_object (b);
  for (guint k = 0; k < TH_PARETO_N_WEIGHTS; k++) {
    json_builder_set_member_name (b, names[k]);
    json_builder_add_double_value (b, w[k]);
  }
  json_builder_end_object (b);
}

static void
json_objectives (JsonBuilder *b, const double *o)
{
  static const char *const names[4] = { "tc_avg", "vc_avg", "sl_avg", "similarity" };
  json_builder_begin_object (b);
  for (guint k = 0; k < 4; k++) {
    json_builder_set_member_name (b, names[k]);
    json_builder_add_double_value (b, o[k]);
  }
  json_builder_end_object (b);
}

static void
json_eval (JsonBuilder *b, const ThEvalResult *r)
{
  const double v[10] = { r->tc_avg, r->vc_avg, r->sl_avg, r->similarity, r->opening_rmse,
                         r->closed_share, r->opening_corr, r->jerk, r->jump_rate, r->tj_avg };
  static const char *const names[10] = { "tc_avg", "vc_avg", "sl_avg", "similarity", "opening_rmse",
                                         "closed_share", "opening_corr", "jerk", "jump_rate",
                                         "tj_avg" };
  json_builder_begin_object (b);
  for (guint k = 0; k < 10; k++) {
    json_builder_set_member_name (b, names[k]);
    if (isfinite (v[k]))
      json_builder_add_double_value (b, v[k]);
    else
      json_builder_add_null_value (b);
  }
  json_builder_end_object (b);
}

typedef struct {
  const char *db_path;
  const ThEvaluator *train, *val;
  const ThPareto *pareto;
  const guint *front;
  guint n_front;
  gint chosen;
  const ThEvalResult *chosen_val, *default_val;
  const double *default_w;
  double wall, evals_per_s;
} Summary;

static gboolean
write_json (const char *path, const Summary *s, GError **error)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;
  const ThParetoOptions *o = th_pareto_options (s->pareto);
  const ThParetoPoint *ch = th_pareto_point (s->pareto, s->chosen);

  json_builder_begin_object (b);
  json_builder_set_member_name (b, "database");
  json_builder_add_string_value (b, s->db_path);
  json_builder_set_member_name (b, "training_sentences");
  json_builder_begin_array (b);
  for (guint i = 0; i < th_evaluator_n_sentences (s->train); i++)
    json_builder_add_string_value (b, th_evaluator_sentence_name (s->train, i));
  json_builder_end_array (b);
  json_builder_set_member_name (b, "validation_sentences");
  json_builder_begin_array (b);
  for (guint i = 0; i < th_evaluator_n_sentences (s->val); i++)
    json_builder_add_string_value (b, th_evaluator_sentence_name (s->val, i));
  json_builder_end_array (b);
  json_builder_set_member_name (b, "seed");
  json_builder_add_int_value (b, o->seed);
  json_builder_set_member_name (b, "generations");
  json_builder_add_int_value (b, th_pareto_generation (s->pareto));
  json_builder_set_member_name (b, "stable");
  json_builder_add_boolean_value (b, th_pareto_stable (s->pareto));
  json_builder_set_member_name (b, "hypervolume");
  json_builder_begin_array (b);
  for (guint g = 0; g < th_pareto_generation (s->pareto); g++)
    json_builder_add_double_value (b, th_pareto_hypervolume_at (s->pareto, g));
  json_builder_end_array (b);
  json_builder_set_member_name (b, "evaluations");
  json_builder_add_int_value (b, th_pareto_n_points (s->pareto));
  json_builder_set_member_name (b, "evaluations_per_second");
  json_builder_add_double_value (b, s->evals_per_s);
  json_builder_set_member_name (b, "wall_seconds");
  json_builder_add_double_value (b, s->wall);
  json_builder_set_member_name (b, "front");
  json_builder_begin_array (b);
  for (guint i = 0; i < s->n_front; i++) {
    const ThParetoPoint *pt = th_pareto_point (s->pareto, s->front[i]);
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "index");
    json_builder_add_int_value (b, s->front[i]);
    json_builder_set_member_name (b, "generation");
    json_builder_add_int_value (b, pt->generation);
    json_builder_set_member_name (b, "weights");
    json_weights (b, pt->w);
    json_builder_set_member_name (b, "objectives");
    json_objectives (b, pt->obj);
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_set_member_name (b, "chosen");
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "rule");
  json_builder_add_string_value (b, "highest training similarity; within the choice tolerance of "
                                    "it the lowest TC_avg; only among points whose jerk and jump "
                                    "rate are each no further from the recordings' than the "
                                    "default weights'");
  json_builder_set_member_name (b, "index");
  json_builder_add_int_value (b, s->chosen);
  json_builder_set_member_name (b, "weights");
  json_weights (b, ch->w);
  json_builder_set_member_name (b, "training");
  json_objectives (b, ch->obj);
  json_builder_set_member_name (b, "validation");
  json_eval (b, s->chosen_val);
  json_builder_end_object (b);
  json_builder_set_member_name (b, "default");
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "weights");
  json_weights (b, s->default_w);
  json_builder_set_member_name (b, "validation");
  json_eval (b, s->default_val);
  json_builder_end_object (b);
  json_builder_end_object (b);
  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, TRUE);
  return json_generator_to_file (gen, path, error);
}

/* Fig. 5: VC_avg, SL_avg and similarity against TC_avg; every evaluated point grey,
 * the front blue, the chosen point red, the defaults green. */
static gboolean
write_plot (const char *path, const ThPareto *p, const guint *front, guint n_front, gint chosen,
            GError **error)
{
  static const guint8 grey[3] = { 190, 190, 190 }, blue[3] = { 30, 60, 200 },
                      red[3] = { 220, 20, 20 }, green[3] = { 20, 160, 40 };
  static const int ys[3] = { TH_PARETO_VC, TH_PARETO_SL, TH_PARETO_SIM };
  static const char *const ynames[3] = { "VC_AVG", "SL_AVG", "SIMILARITY" };
  const int pw = 360, ph = 320;
  g_autoptr (ThCanvas) c = th_canvas_new (3 * pw, ph + 40);
  const guint n = th_pareto_n_points (p);

  th_canvas_text (c, 10, 6, 2, "PARETO FRONT", blue);
  th_canvas_text (c, 10 + th_canvas_text_width ("PARETO FRONT  ", 2), 6, 2, "ALL", grey);
  th_canvas_text (c, 10 + th_canvas_text_width ("PARETO FRONT  ALL  ", 2), 6, 2, "CHOSEN", red);
  th_canvas_text (c, 10 + th_canvas_text_width ("PARETO FRONT  ALL  CHOSEN  ", 2), 6, 2, "DEFAULT",
                  green);
  for (guint k = 0; k < 3; k++) {
    ThPlotArea a = { k * pw + 60, 70, (k + 1) * pw - 20, ph + 40 - 30, INFINITY, -INFINITY,
                     INFINITY, -INFINITY };
    /* the range of the front (the rest may lie far off: it is clipped) */
    for (guint i = 0; i < n_front; i++) {
      const ThParetoPoint *pt = th_pareto_point (p, front[i]);
      a.xmin = MIN (a.xmin, pt->obj[TH_PARETO_TC]);
      a.xmax = MAX (a.xmax, pt->obj[TH_PARETO_TC]);
      a.ymin = MIN (a.ymin, pt->obj[ys[k]]);
      a.ymax = MAX (a.ymax, pt->obj[ys[k]]);
    }
    th_plot_area_pad (&a, 0.08);
    th_plot_axes (c, &a, "TC_AVG", ynames[k], NULL);
    for (guint i = 0; i < n; i++) {
      const ThParetoPoint *pt = th_pareto_point (p, i);
      int px, py;
      th_plot_map (&a, pt->obj[TH_PARETO_TC], pt->obj[ys[k]], &px, &py);
      if (px >= a.x0 && px <= a.x1 && py >= a.y0 && py <= a.y1)
        th_canvas_box (c, px - 1, py - 1, 3, 3, grey);
    }
    for (guint i = 0; i < n_front; i++) {
      const ThParetoPoint *pt = th_pareto_point (p, front[i]);
      th_plot_point (c, &a, pt->obj[TH_PARETO_TC], pt->obj[ys[k]], 2, blue);
    }
    /* point 0 is the defaults (th-pareto.h's generation 0 puts them first) */
    if (n > 0)
      th_plot_point (c, &a, th_pareto_point (p, 0)->obj[TH_PARETO_TC],
                     th_pareto_point (p, 0)->obj[ys[k]], 3, green);
    if (chosen >= 0)
      th_plot_point (c, &a, th_pareto_point (p, chosen)->obj[TH_PARETO_TC],
                     th_pareto_point (p, chosen)->obj[ys[k]], 3, red);
  }
  return th_canvas_write_png (c, path, error);
}

/* What the points are measured on: a state from other data must not be resumed. */
static char *
context_string (const ThEvaluator *ev, const ThCostParams *base)
{
  GString *s = g_string_new (NULL);
  ThDb *db = th_evaluator_db (ev);
  guint fps_n, fps_d;

  th_db_fps (db, &fps_n, &fps_d);
  g_string_append_printf (s, "fps=%u/%u units=%u k=%u n=%u beta1=%g beta2=%g p=%u kd=", fps_n,
                          fps_d, th_db_n_selectable_units (db), th_evaluator_k (ev), base->n,
                          base->beta1, base->beta2, base->p);
  for (guint g = 0; g < base->n_groups; g++)
    g_string_append_printf (s, "%s%.6g", g ? "," : "", base->k[g]);
  g_string_append (s, " training=");
  for (guint i = 0; i < th_evaluator_n_sentences (ev); i++)
    g_string_append_printf (s, "%s%s", i ? "," : "", th_evaluator_sentence_name (ev, i));
  return g_string_free (s, FALSE);
}

int
main (int argc, char **argv)
{
  g_autoptr (GOptionContext) octx = g_option_context_new ("DB - train the unit-selection weights (Pareto)");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = NULL;
  g_autoptr (ThEvaluator) train = NULL;
  g_autoptr (ThEvaluator) val = NULL;
  g_autoptr (ThPareto) pareto = NULL;
  g_autofree char *context = NULL;
  g_autofree guint *front = NULL;
  ThEvalOptions eo;
  ThParetoOptions po;
  ThCostParams base, chosen_p, default_p;
  ThEvalResult chosen_val, default_val;
  double default_w[TH_PARETO_N_WEIGHTS] = { TH_COST_DEFAULT_WTC, TH_COST_DEFAULT_WEIGHT,
                                            TH_COST_DEFAULT_WEIGHT, TH_COST_DEFAULT_WEIGHT,
                                            TH_COST_DEFAULT_WTRAJ };
  gint64 t_start = g_get_monotonic_time ();
  gboolean resumed = FALSE;
  guint n_front;
  gint chosen;

  g_option_context_add_main_entries (octx, entries, NULL);
  /* interrupted, --store leaves the database as it was and no temporary beside it */
  th_atomic_file_cleanup_on_signals ();
  if (!g_option_context_parse (octx, &argc, &argv, &error)) {
    g_printerr ("th-train: %s\n", error->message);
    return 2;
  }
  if (argc != 2) {
    g_printerr ("th-train: give one database (th-train --help)\n");
    return 2;
  }
  th_pareto_options_init (&po);
  po.seed = (guint32) opt_seed;
  if (opt_max_generations >= 0)
    po.max_generations = opt_max_generations;
  if (opt_children >= 0)
    po.children = opt_children;
  if (opt_grid >= 0)
    po.grid_settings = opt_grid;
  if (!isnan (opt_grid_span))
    po.grid_span = opt_grid_span;
  if (opt_traj_grid >= 0)
    po.traj_settings = opt_traj_grid;
  if (opt_jobs < 1 || opt_jobs > 64 || opt_every < 2 || opt_k < 1 || opt_max_sentences < 0) {
    g_printerr ("th-train: --jobs must lie in 1 .. 64, --validation-every >= 2, --candidates >= 1\n");
    return 2;
  }
  th_eval_options_init (&eo);
  if (opt_fps) {
    int fps_n, fps_d;
    if (!th_frame_rate_parse (opt_fps, &fps_n, &fps_d)) {
      g_printerr ("th-train: --fps must be N or N/D (got \"%s\")\n", opt_fps);
      return 2;
    }
    eo.fps_n = fps_n;
    eo.fps_d = fps_d;
  }
  /* checks the options before any work */
  pareto = th_pareto_new (&po, &error);
  if (!pareto) {
    g_printerr ("th-train: %s\n", error->message);
    return 2;
  }

  db = th_db_open (argv[1], &error);
  if (!db) {
    g_printerr ("th-train: %s\n", error->message);
    return 1;
  }
  eo.validation_every = opt_every;
  eo.k = opt_k;
  eo.set = TH_EVAL_SET_TRAINING;
  eo.max_sentences = opt_max_sentences;
  train = th_evaluator_new (db, &eo, &error);
  if (train) {
    eo.set = TH_EVAL_SET_VALIDATION;
    eo.max_sentences = 0;
    val = th_evaluator_new (db, &eo, &error);
  }
  if (!train || !val) {
    g_printerr ("th-train: %s: %s\n", argv[1], error->message);
    return 1;
  }
  th_evaluator_base_params (train, &base);
  context = context_string (train, &base);

  if (opt_state && g_file_test (opt_state, G_FILE_TEST_EXISTS)) {
    th_pareto_free (pareto);
    pareto = th_pareto_load (opt_state, &po, context, &error);
    if (!pareto) {
      g_printerr ("th-train: %s\n", error->message);
      return 1;
    }
    resumed = TRUE;
    if (!opt_quiet)
      g_printerr ("th-train: resuming %s after generation %u (%u combinations evaluated)\n",
                  opt_state, th_pareto_generation (pareto), th_pareto_n_points (pareto));
  }
  if (!opt_quiet)
    g_printerr ("th-train: %u training and %u validation sentences, %u selectable units, K %u\n",
                th_evaluator_n_sentences (train), th_evaluator_n_sentences (val),
                th_db_n_selectable_units (db), th_evaluator_k (train));

  while (!th_pareto_done (pareto)) {
    guint n, g = th_pareto_generation (pareto);
    g_autofree double *w = th_pareto_propose (pareto, &n);
    g_autofree double *obj = NULL;
    g_autofree double *motion = NULL;
    guint first = th_pareto_n_points (pareto);
    if (n == 0)
      break;
    obj = g_new (double, 4 * (gsize) n);
    motion = g_new (double, 2 * (gsize) n);
    if (!evaluate_all (train, w, obj, motion, n, opt_jobs, g, pareto, &error)
        || !th_pareto_complete (pareto, w, obj, n, &error)) {
      g_printerr ("\nth-train: %s\n", error->message);
      return 1;
    }
    for (guint i = 0; i < n; i++)
      th_pareto_set_motion (pareto, first + i, motion + 2 * i);
    if (opt_state && !th_pareto_save (pareto, context, opt_state, &error)) {
      g_printerr ("\nth-train: %s\n", error->message);
      return 1;
    }
    if (!opt_quiet) {
      guint nf;
      g_autofree guint *f = th_pareto_front (pareto, &nf);
      g_printerr ("\rgeneration %u: %u evaluated, front %u, hypervolume %.5f, %.1f evals/s%20s\n", g,
                  n, nf, th_pareto_hypervolume_at (pareto, g),
                  total_eval_seconds > 0 ? total_evals / total_eval_seconds : 0.0, "");
    }
  }
  if (th_pareto_n_points (pareto) == 0) {
    g_printerr ("th-train: nothing was evaluated\n");
    return 1;
  }

  front = th_pareto_front (pareto, &n_front);
  chosen = th_pareto_choose (pareto);
  {
    const ThParetoPoint *ch = th_pareto_point (pareto, chosen);
    th_evaluator_params_with_weights (val, ch->w[0], ch->w[1], ch->w[2], ch->w[3], &chosen_p);
    chosen_p.wtraj = ch->w[4];
    th_evaluator_params_with_weights (val, default_w[0], default_w[1], default_w[2], default_w[3],
                                      &default_p);
    default_p.wtraj = default_w[4];
    if (!th_evaluator_run (val, &chosen_p, NULL, &chosen_val, &error)
        || !th_evaluator_run (val, &default_p, NULL, &default_val, &error)) {
      g_printerr ("th-train: %s\n", error->message);
      return 1;
    }
    printf ("%s: %u generations%s, %u combinations evaluated, front of %u\n", argv[1],
            th_pareto_generation (pareto), th_pareto_stable (pareto) ? " (front stable)" : " (max generations)",
            th_pareto_n_points (pareto), n_front);
    if (total_evals > 0)
      printf ("speed: %llu evaluations on %u training sentences in %.1f s: %.2f evaluations/s "
              "(%d jobs)%s\n",
              (unsigned long long) total_evals, th_evaluator_n_sentences (train), total_eval_seconds,
              total_evals / total_eval_seconds, opt_jobs, resumed ? " (this session)" : "");
    printf ("chosen: wtc %.6g wcc %.6g wccf %.6g wccg %.6g wtraj %.6g (point %d, generation %u)\n",
            ch->w[0], ch->w[1], ch->w[2], ch->w[3], ch->w[4], chosen, ch->generation);
    printf ("  motion guard (|ln| of jerk and jump rate against the recordings', training): "
            "chosen %.3f %.3f, default %.3f %.3f\n", ch->motion[0], ch->motion[1],
            th_pareto_point (pareto, 0)->motion[0], th_pareto_point (pareto, 0)->motion[1]);
    printf ("  training:   TC_avg %.4f VC_avg %.4f SL_avg %.2f similarity %.4f\n",
            ch->obj[0], ch->obj[1], ch->obj[2], ch->obj[3]);
    printf ("  validation: TC_avg %.4f VC_avg %.4f SL_avg %.2f similarity %.4f\n",
            chosen_val.tc_avg, chosen_val.vc_avg, chosen_val.sl_avg, chosen_val.similarity);
    printf ("default: wtc %g wcc %g wccf %g wccg %g wtraj %g\n", default_w[0], default_w[1],
            default_w[2], default_w[3], default_w[4]);
    printf ("  training:   TC_avg %.4f VC_avg %.4f SL_avg %.2f similarity %.4f\n",
            th_pareto_point (pareto, 0)->obj[0], th_pareto_point (pareto, 0)->obj[1],
            th_pareto_point (pareto, 0)->obj[2], th_pareto_point (pareto, 0)->obj[3]);
    printf ("  validation: TC_avg %.4f VC_avg %.4f SL_avg %.2f similarity %.4f\n",
            default_val.tc_avg, default_val.vc_avg, default_val.sl_avg, default_val.similarity);
    printf ("validation similarity: chosen %.4f, default %.4f (%+.4f)\n", chosen_val.similarity,
            default_val.similarity, chosen_val.similarity - default_val.similarity);
    printf ("validation motion (chosen / default / real): opening correlation %.4f / %.4f, jerk "
            "%.3f / %.3f / %.3f px, jumps %.3f / %.3f / %.3f\n",
            chosen_val.opening_corr, default_val.opening_corr, chosen_val.jerk, default_val.jerk,
            chosen_val.jerk_real, chosen_val.jump_rate, default_val.jump_rate,
            chosen_val.jump_rate_real);
  }

  if (opt_csv && !write_csv (opt_csv, pareto, front, n_front, chosen, &error)) {
    g_printerr ("th-train: %s\n", error->message);
    return 1;
  }
  if (opt_plot && !write_plot (opt_plot, pareto, front, n_front, chosen, &error)) {
    g_printerr ("th-train: %s\n", error->message);
    return 1;
  }
  if (opt_json) {
    Summary s = { argv[1], train, val, pareto, front, n_front, chosen, &chosen_val, &default_val,
                  default_w, (g_get_monotonic_time () - t_start) / 1e6,
                  total_eval_seconds > 0 ? total_evals / total_eval_seconds : 0.0 };
    if (!write_json (opt_json, &s, &error)) {
      g_printerr ("th-train: %s\n", error->message);
      return 1;
    }
  }
  if (opt_store) {
    if (!th_db_store_weights (argv[1], &chosen_p, &error)) {
      g_printerr ("th-train: %s\n", error->message);
      return 1;
    }
    printf ("stored the chosen weights in %s\n", argv[1]);
  }
  printf ("wall time %.1f s\n", (g_get_monotonic_time () - t_start) / 1e6);
  return 0;
}
