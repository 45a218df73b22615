/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval: objective evaluation (the paper's FIDM, section 3) of unit selection on
 * a speaker database's held-out sentences.
 *
 *   th-eval DB [--wtc W] [--wcc W] [--wccf W] [--wccg W] [--wtraj W] [--sentences SET]
 *              [--validation-every N] [--candidates K] [--fps N/D]
 *              [--json out.json] [--plot out.png]
 *
 * The weights default to those the database stores (th_db_get_weights: the trained
 * ones, else the defaults); each option replaces one. SET is held-out (all),
 * training or validation (every Nth held-out sentence, N = 4: see th-eval.h). Prints
 * per sentence and the mean: TC_avg (7), VC_avg (8), SL_avg (9), similarity (the
 * cross-correlation of opening + 3 texture parameters, lag +-2 frames), its lag, the
 * opening RMSE (mouth-image pixels) and the share of closed mouths on /p b m/ frames
 * (animated / real). A second table says how the animated opening moves against the
 * recording's: its correlation (lag 0), jerk (mean |third difference|, px) and jump
 * rate (changes above the 95th percentile of the held-out recordings'), each beside
 * the recording's own, the mean trajectory distance TJ of the chosen units and the
 * correlation of the predicted trajectory (trajectory-guided selection, wtraj) with
 * the recording. --json writes the same for programs; --plot a PNG of the real
 * (black) against the animated (red) and the predicted (blue) mouth opening of every
 * sentence.
 */
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "th-eval.h"
#include "th-timing.h"
#include "th-plot.h"
#ifdef TH_HAVE_EVAL_VIDEO
#include <gst/gst.h>
#include "th-eval-video.h"
#include "th-own-plugins.h"
#endif

static double opt_w[5] = { NAN, NAN, NAN, NAN, NAN };
static char *opt_sentences = NULL;
static int opt_every = TH_EVAL_DEFAULT_VALIDATION_EVERY;
static int opt_k = TH_EVAL_DEFAULT_K;
static char *opt_fps = NULL;
static char *opt_json = NULL;
static char *opt_plot = NULL;
static int opt_max_sentences = 0;
static char *opt_video = NULL;
static char *opt_keep = NULL;
static char **opt_set = NULL;
static char *opt_landmark_model = NULL;

static GOptionEntry entries[] = {
  { "wtc", 0, 0, G_OPTION_ARG_DOUBLE, &opt_w[0], "Weight of the target cost", "W" },
  { "wcc", 0, 0, G_OPTION_ARG_DOUBLE, &opt_w[1], "Weight of the concatenation cost", "W" },
  { "wccf", 0, 0, G_OPTION_ARG_DOUBLE, &opt_w[2], "Weight of the visual cost in CC", "W" },
  { "wccg", 0, 0, G_OPTION_ARG_DOUBLE, &opt_w[3], "Weight of the skip cost in CC", "W" },
  { "wtraj", 0, 0, G_OPTION_ARG_DOUBLE, &opt_w[4],
    "Weight of the trajectory term in the target cost (0 = off)", "W" },
  { "sentences", 's', 0, G_OPTION_ARG_STRING, &opt_sentences,
    "held-out (default), training or validation", "SET" },
  { "validation-every", 0, 0, G_OPTION_ARG_INT, &opt_every,
    "Every Nth held-out sentence is a validation sentence (default 4)", "N" },
  { "max-sentences", 0, 0, G_OPTION_ARG_INT, &opt_max_sentences, "Use the first N of the set", "N" },
  { "candidates", 'k', 0, G_OPTION_ARG_INT, &opt_k, "Candidates per frame K (default 200)", "K" },
  { "fps", 0, 0, G_OPTION_ARG_STRING, &opt_fps,
    "The frame rate expected (an error if the database's differs)", "N/D" },
  { "json", 0, 0, G_OPTION_ARG_FILENAME, &opt_json, "Write the results as JSON", "FILE" },
  { "plot", 0, 0, G_OPTION_ARG_FILENAME, &opt_plot,
    "Write a PNG of the real against the animated mouth opening", "FILE" },
  { "video", 0, 0, G_OPTION_ARG_FILENAME, &opt_video,
    "Measure what the viewer sees: render each sentence through the elements and compare "
    "its frames with the sentence's recording in DIR (landmarks, sharpness, seams, closures, "
    "rest, machine Turing test)", "DIR" },
  { "keep", 0, 0, G_OPTION_ARG_FILENAME, &opt_keep,
    "With --video: keep the rendered videos in DIR", "DIR" },
  { "set", 0, 0, G_OPTION_ARG_STRING_ARRAY, &opt_set,
    "With --video: an element property of the rendering pipeline (unitselect, speakersrc, "
    "mouthcompositor, x264enc), e.g. mouthcompositor.feather=4; repeatable", "ELEMENT.PROP=VALUE" },
  { "landmark-model", 0, 0, G_OPTION_ARG_FILENAME, &opt_landmark_model,
    "With --video: dlib's 68-point shape predictor (default: libdlib-data's)", "FILE" },
  { NULL }
};

static void
add_result (JsonBuilder *b, const ThEvalResult *r)
{
#define MEMBER_D(name, v)                       \
  json_builder_set_member_name (b, name);       \
  if (isfinite (v))                             \
    json_builder_add_double_value (b, v);       \
  else                                          \
    json_builder_add_null_value (b);
  MEMBER_D ("tc_avg", r->tc_avg);
  MEMBER_D ("vc_avg", r->vc_avg);
  MEMBER_D ("sl_avg", r->sl_avg);
  MEMBER_D ("similarity", r->similarity);
  MEMBER_D ("opening_rmse", r->opening_rmse);
  MEMBER_D ("closed_share", r->closed_share);
  MEMBER_D ("closed_share_real", r->closed_share_real);
  MEMBER_D ("path_cost", r->pc);
  MEMBER_D ("opening_corr", r->opening_corr);
  MEMBER_D ("jerk", r->jerk);
  MEMBER_D ("jerk_real", r->jerk_real);
  MEMBER_D ("jump_rate", r->jump_rate);
  MEMBER_D ("jump_rate_real", r->jump_rate_real);
  MEMBER_D ("tj_avg", r->tj_avg);
  MEMBER_D ("predicted_corr", r->predicted_corr);
#undef MEMBER_D
  json_builder_set_member_name (b, "frames");
  json_builder_add_int_value (b, r->n_frames);
  json_builder_set_member_name (b, "closure_frames");
  json_builder_add_int_value (b, r->n_closure_frames);
}

static gboolean
write_json (const char *path, const char *db_path, const ThEvaluator *ev, const ThCostParams *p,
            ThEvalSet set, const ThEvalResult *rs, const ThEvalResult *mean, GError **error)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;
  guint fps_n, fps_d;
  char fps[32];
  double lo, hi, thr = th_evaluator_closed_threshold (ev, &lo, &hi);

  th_db_fps (th_evaluator_db (ev), &fps_n, &fps_d);
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "database");
  json_builder_add_string_value (b, db_path);
  json_builder_set_member_name (b, "fps");
  g_snprintf (fps, sizeof fps, "%u/%u", fps_n, fps_d);
  json_builder_add_string_value (b, fps);
  json_builder_set_member_name (b, "sentences_set");
  json_builder_add_string_value (b, th_eval_set_name (set));
  json_builder_set_member_name (b, "candidates");
  json_builder_add_int_value (b, th_evaluator_k (ev));
  json_builder_set_member_name (b, "weights");
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "wtc");
  json_builder_add_double_value (b, p->wtc);
  json_builder_set_member_name (b, "wcc");
  json_builder_add_double_value (b, p->wcc);
  json_builder_set_member_name (b, "wccf");
  json_builder_add_double_value (b, p->wccf);
  json_builder_set_member_name (b, "wccg");
  json_builder_add_double_value (b, p->wccg);
  json_builder_set_member_name (b, "wtraj");
  json_builder_add_double_value (b, p->wtraj);
  json_builder_end_object (b);
  json_builder_set_member_name (b, "jump_threshold");
  json_builder_add_double_value (b, th_evaluator_jump_threshold (ev));
  json_builder_set_member_name (b, "similarity");
  json_builder_add_string_value (b, "mean Pearson correlation of opening and texture parameters "
                                    "0..2 between animation and recording, best common lag in "
                                    "-2..2 frames");
  json_builder_set_member_name (b, "closed_threshold");
  json_builder_add_double_value (b, thr);
  json_builder_set_member_name (b, "opening_p5_p95");
  json_builder_begin_array (b);
  json_builder_add_double_value (b, lo);
  json_builder_add_double_value (b, hi);
  json_builder_end_array (b);
  json_builder_set_member_name (b, "per_sentence");
  json_builder_begin_array (b);
  for (guint i = 0; i < th_evaluator_n_sentences (ev); i++) {
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "name");
    json_builder_add_string_value (b, th_evaluator_sentence_name (ev, i));
    add_result (b, &rs[i]);
    json_builder_set_member_name (b, "lag");
    json_builder_add_int_value (b, rs[i].lag);
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_set_member_name (b, "mean");
  json_builder_begin_object (b);
  add_result (b, mean);
  json_builder_end_object (b);
  json_builder_end_object (b);
  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, TRUE);
  return json_generator_to_file (gen, path, error);
}

/* One panel per sentence (four columns): real opening black, animated red, the
 * predicted trajectory blue. */
static gboolean
write_plot (const char *path, const ThEvaluator *ev, float *const *anim, const ThEvalResult *rs,
            GError **error)
{
  static const guint8 black[3] = { 0, 0, 0 }, red[3] = { 220, 30, 30 }, blue[3] = { 40, 80, 220 };
  const guint n = th_evaluator_n_sentences (ev), cols = MIN (n, 4), rows = (n + cols - 1) / cols;
  const int pw = 300, ph = 150, top = 40;
  g_autoptr (ThCanvas) c = th_canvas_new (cols * pw, top + rows * ph);
  double ymax = 1.0;

  for (guint i = 0; i < n; i++) {
    const float *real = th_evaluator_sentence_opening (ev, i);
    for (guint f = 0; f < th_evaluator_sentence_frames (ev, i); f++)
      ymax = MAX (ymax, MAX (real[f], anim[i][f]));
  }
  th_canvas_text (c, 10, 8, 2, "MOUTH OPENING - REAL", black);
  th_canvas_text (c, 10 + th_canvas_text_width ("MOUTH OPENING - REAL ", 2), 8, 2, "BLACK", black);
  th_canvas_text (c, 10 + th_canvas_text_width ("MOUTH OPENING - REAL BLACK ", 2), 8, 2,
                  "ANIMATED RED", red);
  th_canvas_text (c, 10 + th_canvas_text_width ("MOUTH OPENING - REAL BLACK ANIMATED RED ", 2), 8,
                  2, "PREDICTED BLUE", blue);
  for (guint i = 0; i < n; i++) {
    guint nf = th_evaluator_sentence_frames (ev, i);
    g_autofree double *x = g_new (double, nf);
    g_autofree double *yr = g_new (double, nf);
    g_autofree double *ya = g_new (double, nf);
    const float *real = th_evaluator_sentence_opening (ev, i);
    int ox = (i % cols) * pw, oy = top + (i / cols) * ph;
    ThPlotArea a = { ox + 40, oy + 30, ox + pw - 10, oy + ph - 25, 0, MAX (nf, 2) - 1, 0, ymax };
    char title[96];
    for (guint f = 0; f < nf; f++) {
      x[f] = f;
      yr[f] = real[f];
      ya[f] = anim[i][f];
    }
    g_snprintf (title, sizeof title, "%s SIM %.3f", th_evaluator_sentence_name (ev, i),
                rs[i].similarity);
    th_plot_axes (c, &a, "FRAME", "PX", NULL);
    th_canvas_text (c, ox + 40, oy + 10, 1, title, black);
    th_plot_polyline (c, &a, x, yr, nf, black);
    th_plot_polyline (c, &a, x, ya, nf, red);
    if (th_evaluator_sentence_predicted_opening (ev, i)) {
      g_autofree double *yp = g_new (double, nf);
      for (guint f = 0; f < nf; f++)
        yp[f] = th_evaluator_sentence_predicted_opening (ev, i)[f];
      th_plot_polyline (c, &a, x, yp, nf, blue);
    }
  }
  return th_canvas_write_png (c, path, error);
}

/* --video: the figures on the rendered frames (th-eval-video.c) */
static int
run_video (const char *path, ThDb *db, const ThEvaluator *ev, const ThCostParams *params)
{
#ifdef TH_HAVE_EVAL_VIDEO
  static const char *const weight_names[4] = { "wtc", "wcc", "wccf", "wccg" };
  const double weights[4] = { params->wtc, params->wcc, params->wccf, params->wccg };
  g_autoptr (GPtrArray) props = g_ptr_array_new_with_free_func (g_free);
  g_autoptr (GPtrArray) names = g_ptr_array_new ();
  g_autoptr (GError) error = NULL;
  ThEvalVideoOptions o = { .database = path, .recordings = opt_video, .keep_dir = opt_keep,
                           .landmark_model = opt_landmark_model, .json = opt_json,
                           .plot = opt_plot };
  ThEvalVideoReport rep;
  guint fps_n, fps_d;

  gst_init (NULL, NULL);
  th_use_own_plugins ();
  th_db_fps (db, &fps_n, &fps_d);
  o.fps_n = fps_n;
  o.fps_d = fps_d;
  /* the weights as th-eval was given them (else the database's, unitselect's default) */
  for (guint w = 0; w < 4; w++)
    if (!isnan (opt_w[w]))
      g_ptr_array_add (props, g_strdup_printf ("unitselect.%s=%g", weight_names[w], weights[w]));
  for (guint i = 0; opt_set && opt_set[i]; i++)
    g_ptr_array_add (props, g_strdup (opt_set[i]));
  g_ptr_array_add (props, NULL);
  o.props = (const char *const *) props->pdata;
  for (guint i = 0; i < th_evaluator_n_sentences (ev); i++)
    g_ptr_array_add (names, (gpointer) th_evaluator_sentence_name (ev, i));
  printf ("%s: %u %s sentences rendered and measured against %s\n", path, names->len,
          th_eval_set_name (opt_sentences ? th_eval_set_from_name (opt_sentences)
                                          : TH_EVAL_SET_HELD_OUT), opt_video);
  if (!th_eval_video_run (&o, db, (const char *const *) names->pdata, names->len, &rep, &error)) {
    g_printerr ("th-eval: %s\n", error->message);
    return 1;
  }
  return 0;
#else
  (void) path; (void) db; (void) ev; (void) params;
  g_printerr ("th-eval: --video needs GStreamer and dlib, which this build was made without\n");
  return 1;
#endif
}

int
main (int argc, char **argv)
{
  g_autoptr (GOptionContext) octx = g_option_context_new ("DB - evaluate unit selection on held-out sentences");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = NULL;
  g_autoptr (ThEvaluator) ev = NULL;
  g_autofree ThEvalResult *rs = NULL;
  float **anim;
  ThEvalOptions eo;
  ThCostParams params;
  ThEvalResult mean = { 0 };
  int set;
  guint n;

  g_option_context_add_main_entries (octx, entries, NULL);
  if (!g_option_context_parse (octx, &argc, &argv, &error)) {
    g_printerr ("th-eval: %s\n", error->message);
    return 2;
  }
  if (argc != 2) {
    g_printerr ("th-eval: give one database (th-eval --help)\n");
    return 2;
  }
  th_eval_options_init (&eo);
  set = opt_sentences ? th_eval_set_from_name (opt_sentences) : TH_EVAL_SET_HELD_OUT;
  if (set < 0) {
    g_printerr ("th-eval: --sentences must be held-out, training or validation (got \"%s\")\n",
                opt_sentences);
    return 2;
  }
  if (opt_every < 2 || opt_k < 1 || opt_max_sentences < 0) {
    g_printerr ("th-eval: --validation-every must be >= 2, --candidates >= 1, --max-sentences >= 0\n");
    return 2;
  }
  if (opt_fps) {
    int fps_n, fps_d;
    if (!th_frame_rate_parse (opt_fps, &fps_n, &fps_d)) {
      g_printerr ("th-eval: --fps must be N or N/D (got \"%s\")\n", opt_fps);
      return 2;
    }
    eo.fps_n = fps_n;
    eo.fps_d = fps_d;
  }
  eo.set = set;
  eo.validation_every = opt_every;
  eo.k = opt_k;
  eo.max_sentences = opt_max_sentences;

  db = th_db_open (argv[1], &error);
  if (!db) {
    g_printerr ("th-eval: %s\n", error->message);
    return 1;
  }
  th_db_get_weights (db, &params);
  if (!isnan (opt_w[0]))
    params.wtc = opt_w[0];
  if (!isnan (opt_w[1]))
    params.wcc = opt_w[1];
  if (!isnan (opt_w[2]))
    params.wccf = opt_w[2];
  if (!isnan (opt_w[3]))
    params.wccg = opt_w[3];
  if (!isnan (opt_w[4]))
    params.wtraj = opt_w[4];
  if (!th_eval_check_weights (&params, &error)) {
    g_printerr ("th-eval: %s\n", error->message);
    return 2;
  }
  eo.base = &params;
  ev = th_evaluator_new (db, &eo, &error);
  if (!ev) {
    g_printerr ("th-eval: %s: %s\n", argv[1], error->message);
    return 1;
  }
  n = th_evaluator_n_sentences (ev);
  if (opt_video)
    return run_video (argv[1], db, ev, &params);
  rs = g_new0 (ThEvalResult, n);
  anim = g_new0 (float *, n);
  for (guint i = 0; i < n; i++) {
    anim[i] = g_new (float, th_evaluator_sentence_frames (ev, i));
    if (!th_evaluator_run_sentence (ev, i, &params, &rs[i], NULL, anim[i], &error)) {
      g_printerr ("th-eval: %s\n", error->message);
      return 1;
    }
  }
  th_eval_results_mean (rs, n, &mean);

  printf ("%s: %u %s sentences, weights wtc %g wcc %g wccf %g wccg %g wtraj %g, K %u\n", argv[1],
          n, th_eval_set_name (set), params.wtc, params.wcc, params.wccf, params.wccg, params.wtraj,
          th_evaluator_k (ev));
  printf ("%-12s %6s %8s %8s %7s %7s %4s %7s %13s\n", "sentence", "frames", "TC_avg", "VC_avg",
          "SL_avg", "sim", "lag", "rmse_px", "closed/real");
  for (guint i = 0; i < n; i++) {
    const ThEvalResult *r = &rs[i];
    printf ("%-12s %6u %8.4f %8.4f %7.2f %7.4f %4d %7.3f", th_evaluator_sentence_name (ev, i),
            r->n_frames, r->tc_avg, r->vc_avg, r->sl_avg, r->similarity, r->lag, r->opening_rmse);
    if (r->n_closure_frames)
      printf (" %6.2f/%-6.2f\n", r->closed_share, r->closed_share_real);
    else
      printf ("  %11s\n", "-");
  }
  printf ("%-12s %6u %8.4f %8.4f %7.2f %7.4f %4s %7.3f %6.2f/%-6.2f\n", "mean", mean.n_frames,
          mean.tc_avg, mean.vc_avg, mean.sl_avg, mean.similarity, "", mean.opening_rmse,
          mean.closed_share, mean.closed_share_real);
  {
    double lo, hi, thr = th_evaluator_closed_threshold (ev, &lo, &hi);
    printf ("closed: opening <= %.2f px (p5 %.2f + %.1f x (p95 %.2f - p5)); similarity: opening + "
            "%u texture parameters, lag +-%d frames\n",
            thr, lo, TH_EVAL_CLOSED_FRACTION, hi, TH_EVAL_N_TEXTURE, TH_EVAL_MAX_LAG);
  }

  printf ("\nmotion of the opening (animated / real): correlation at lag 0, jerk = mean |third "
          "difference| (px), jumps = share of changes > %.2f px (the held-out recordings' 95th "
          "percentile)\n", th_evaluator_jump_threshold (ev));
  printf ("%-12s %7s %15s %13s %7s %8s\n", "sentence", "corr", "jerk", "jumps", "TJ_avg",
          "pred_r");
  for (guint i = 0; i <= n; i++) {
    const ThEvalResult *r = i < n ? &rs[i] : &mean;
    printf ("%-12s %7.4f %7.3f/%-7.3f %6.3f/%-6.3f %7.4f %8.4f\n",
            i < n ? th_evaluator_sentence_name (ev, i) : "mean", r->opening_corr, r->jerk,
            r->jerk_real, r->jump_rate, r->jump_rate_real, r->tj_avg, r->predicted_corr);
  }

  if (opt_json && !write_json (opt_json, argv[1], ev, &params, set, rs, &mean, &error)) {
    g_printerr ("th-eval: %s\n", error->message);
    return 1;
  }
  if (opt_plot && !write_plot (opt_plot, ev, anim, rs, &error)) {
    g_printerr ("th-eval: %s\n", error->message);
    return 1;
  }
  for (guint i = 0; i < n; i++)
    g_free (anim[i]);
  g_free (anim);
  return 0;
}
