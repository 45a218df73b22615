/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-build-db-report.c: th-build-db's summary (th-build-db-report.h). */
#include "th-build-db-report.h"

#include <stdio.h>

#include "th-metrics.h"

static void
report_clips (const ThAnalysisBuild *b)
{
  guint n_held = 0, lost = 0;

  g_print ("clips: %u ok, %u failed (of %u)\n", b->n_ok, b->n_clips - b->n_ok, b->n_clips);
  for (guint i = 0; i < b->n_clips; i++)
    if (!b->clips[i].ok)
      g_print ("  failed %s: %s\n", b->clips[i].id, b->clips[i].error);
  for (guint i = 0; i < b->n_clips; i++)
    if (b->clips[i].ok) {
      n_held += b->clips[i].held_out;
      lost += b->clips[i].lost;
    }
  if (b->n_proportional > 0)
    g_print ("alignment: th-align could not refine the words of %d clips: their "
             "phonemes are spread over the word intervals\n", b->n_proportional);
  g_print ("units: %u (%u sequences, %u held out), %u background frames, "
           "%u frames with failed registration\n",
           b->n_units, b->n_ok, n_held, b->n_background, lost);
}

/* the /p b m/ closures of the stored opening and of each candidate, so that the
 * choice of TH_DB_GEOMETRY_OPENING can be checked on every run */
static void
report_lips (const ThAnalysisBuild *b)
{
  static const char *const names[] = { "inner-lip gap", "outer-lip height", "their mean",
                                        "mouth image" };
  ThClosure cl = { 0 };
  double scale = 0;
  guint lm_fail = 0;
  g_autofree char *fail_s = NULL;
  GString *line;

  for (guint i = 0; i < b->n_clips; i++)
    if (b->clips[i].ok) {
      th_analysis_bilabial_closure (b->clips[i].phonemes,
                                    b->clips[i].geometry + TH_DB_GEOMETRY_OPENING,
                                    TH_ANALYSIS_N_GEOMETRY, b->clips[i].n_frames,
                                    TH_ANALYSIS_CLOSED_FRACTION, &cl);
      scale += b->clips[i].scale / b->n_ok;
      lm_fail += b->clips[i].landmark_failures;
    }
  if (b->use_rest)
    g_print ("background: %s frames %u-%u (%u frames: silent, mouth closed; %s %.3g, the "
             "clips' median %.3g)\n",
             b->clips[b->rest.clip].id, b->rest.first, b->rest.first + b->rest.n - 1, b->rest.n,
             b->opts.shape_model ? "lips over cheeks sharpness" : "skin detail", b->rest.detail,
             b->rest.typical_detail);
  else if (!b->opts.background_given)
    g_print ("background: %s, all frames (no silent run with the mouth closed of %d "
             "frames or more)\n", b->clips[b->ref_index].id, TH_ANALYSIS_MIN_REST_FRAMES);
  if (lm_fail)
    fail_s = g_strdup_printf (" (%u frames on the image: landmarks failed)", lm_fail);
  g_print ("lips: %s%s; /p b m/ closed on %u of %u interior frames (%.1f%%; closed = "
           "at most %.0f%% of the clip's opening range)\n",
           b->opts.shape_model ? "width from the 68-point landmarks, opening from the mouth image"
                               : "mouth image (darkness threshold)",
           fail_s ? fail_s : "", cl.closed, cl.frames,
           cl.frames ? 100.0 * cl.closed / cl.frames : 0, 100 * TH_ANALYSIS_CLOSED_FRACTION);
  line = g_string_new ("closure by opening:");
  for (int kind = 0; kind < TH_ANALYSIS_N_OPENINGS; kind++) {
    ThClosure ck = { 0 };
    for (guint i = 0; i < b->n_clips; i++)
      if (b->clips[i].ok)
        th_analysis_bilabial_closure (b->clips[i].phonemes, b->clips[i].openings + kind,
                                      TH_ANALYSIS_N_OPENINGS, b->clips[i].n_frames,
                                      TH_ANALYSIS_CLOSED_FRACTION, &ck);
    g_string_append_printf (line, "%s %s %.1f%%", kind ? "," : "", names[kind],
                            ck.frames ? 100.0 * ck.closed / ck.frames : 0);
  }
  g_print ("%s\n", line->str);
  g_string_free (line, TRUE);
  g_print ("mouth scale: %.3f recording pixels per mouth-image pixel\n", scale);
}

static void
report_times (const ThAnalysisBuild *b, const ThBuildDbFigures *f)
{
  double align_s = 0, video_s = 0;

  for (guint i = 0; i < b->n_clips; i++)
    if (b->clips[i].ok) {
      align_s += b->clips[i].align_s;
      video_s += b->clips[i].video_s;
    }
  g_print ("time: analysis %.1f s (%.0f frames/s on %u threads; per thread: audio + "
           "alignment %.1f s, video + tracking + features %.1f s), PCA + k_d %.1f s, "
           "writing %.1f s, wall %.1f s: %.0f frames/s overall\n",
           f->analysis_s, b->n_units / f->analysis_s, f->jobs, align_s / f->jobs,
           video_s / f->jobs, f->pca_s, f->write_s, f->wall_s, b->n_units / f->wall_s);
}

/* the synthetic speaker: placement and opening against the truth (the reference
 * clip's truth is the reference frame's) */
static void
report_truth (const ThAnalysisBuild *b)
{
  const ThAnalysisClip *rc = &b->clips[b->ref_index];
  ThTruthMeasures m = { 0 };
  float refp[6];

  th_mouth_reference_placement (b->ref, refp);
  for (guint i = 0; i < b->n_clips; i++)
    if (b->clips[i].ok)
      th_truth_measure_clip (&rc->truth, refp, &b->clips[i].truth, b->clips[i].placements,
                             b->clips[i].geometry + TH_DB_GEOMETRY_OPENING,
                             TH_ANALYSIS_N_GEOMETRY, b->clips[i].n_frames, &m);
  if (m.n_err > 0) {
    double *e = (double *) m.err_all->data;
    g_print ("truth: mouth placement error mean %.3f px, 95%% %.3f px, max %.3f px over "
             "%u frames; opening correlation %.3f\n",
             m.err_sum / m.n_err, th_align_quantile (e, m.err_all->len, 0.95), m.err_max,
             m.n_err, th_pearson ((double *) m.est->data, (double *) m.truth->data, m.est->len));
  }
  th_truth_measures_clear (&m);
}

void
th_build_db_report (const ThAnalysisBuild *b, const ThBuildDbFigures *f)
{
  g_return_if_fail (b != NULL && b->pca != NULL && f != NULL);
  report_clips (b);
  report_lips (b);
  g_print ("mouth images: %ux%u; texture PCA on %u values (luma /%u): %u components keep "
           "%.1f%% of the variance\n",
           b->mouth_w, b->mouth_h, b->texture_dim, b->opts.texture_factor, b->pca->n_components,
           100 * b->pca->kept);
  g_print ("feature weights k_d: texture %.4g, geometry (opening, width, inner area) %.4g, "
           "teeth %.4g\n", b->k[0], b->k[1], b->k[2]);
  if (f->output != NULL)
    g_print ("database: %s, %.1f MB, %.0f bytes/unit, opens in %.1f ms\n", f->output,
             f->size_bytes / 1e6, b->n_units ? f->size_bytes / b->n_units : 0, f->load_ms);
  report_times (b, f);
  report_truth (b);
}
