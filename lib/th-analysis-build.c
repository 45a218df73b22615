/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-build.c: the analysis run's clips, options and lifetime
 * (th-analysis-build.h). */
#include "th-analysis-build-private.h"

void
th_analysis_options_init (ThAnalysisOptions *opts)
{
  g_return_if_fail (opts != NULL);
  *opts = (ThAnalysisOptions) { 0 };
  th_mouth_track_params_init (&opts->track);
  opts->window_aspect = 0.75;
  opts->placement_smoothing = TH_ANALYSIS_DEFAULT_SMOOTHING;
  opts->texture_factor = 2;
  opts->variance = 0.9;
}

ThAnalysisBuild *
th_analysis_build_new (const ThAnalysisOptions *opts, const ThAnalysisMedia *media,
                       gpointer media_data, const ThRecordings *recordings)
{
  ThAnalysisBuild *b;

  g_return_val_if_fail (opts != NULL && media != NULL && recordings != NULL, NULL);
  g_return_val_if_fail (media->decode_audio != NULL && media->foreach_frame != NULL, NULL);
  b = g_new0 (ThAnalysisBuild, 1);
  b->priv = g_new0 (ThAnalysisBuildPrivate, 1);
  b->opts = *opts;
  b->opts.shape_model = g_strdup (opts->shape_model);
  b->priv->media = *media;
  b->priv->media_data = media_data;
  th_align_options_init (&b->priv->align);
  g_mutex_init (&b->priv->lock);
  g_cond_init (&b->priv->done_cond);
  b->ref_index = G_MAXUINT;
  b->rest.clip = G_MAXUINT;
  b->priv->rest_candidates = g_array_new (FALSE, FALSE, sizeof (ThAnalysisRestCandidate));
  /* the size given, until the reference sets it from the recording */
  b->mouth_w = opts->track.mouth_width;
  b->mouth_h = opts->track.mouth_height;
  b->texture_dim = th_mouth_texture_dim (b->mouth_w, b->mouth_h, opts->texture_factor);

  b->n_clips = recordings->items->len;
  b->clips = g_new0 (ThAnalysisClip, b->n_clips);
  for (guint i = 0; i < b->n_clips; i++) {
    const ThRecording *rec = recordings->items->pdata[i];
    ThAnalysisClip *c = &b->clips[i];
    c->id = g_strdup (rec->id);
    c->video = g_strdup (rec->media);
    c->align = g_strdup (rec->align);
    c->truth_path = g_strdup (rec->truth);
    c->transcript = g_strdup (rec->transcript);
  }
  return b;
}

static void
clip_clear (ThAnalysisClip *c)
{
  g_free (c->id);
  g_free (c->video);
  g_free (c->align);
  g_free (c->truth_path);
  g_free (c->transcript);
  g_free (c->error);
  g_free (c->phonemes);
  g_free (c->mouths);
  g_free (c->texture);
  g_free (c->geometry);
  g_free (c->placements);
  g_free (c->outlines);
  g_free (c->openings);
  g_free (c->lip_cheek_ratio);
  g_free (c->frames);
  if (c->timing)
    th_timing_free (c->timing);
  th_synth_truth_clear (&c->truth);
}

void
th_analysis_build_free (ThAnalysisBuild *b)
{
  if (b == NULL)
    return;
  for (guint i = 0; i < b->n_clips; i++)
    clip_clear (&b->clips[i]);
  g_free (b->clips);
  if (b->ref != NULL)
    th_mouth_reference_unref (b->ref);
  g_free (b->rest.frames);
  g_free (b->rest.placements);
  g_free (b->rest.outlines);
  g_array_unref (b->priv->rest_candidates);
  th_pca_free (b->pca);
  g_free (b->features);
  g_free (b->unit_offset);
  g_free ((char *) b->opts.shape_model);
  g_mutex_clear (&b->priv->lock);
  g_cond_clear (&b->priv->done_cond);
  g_free (b->priv);
  g_free (b);
}
