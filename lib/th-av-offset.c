/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-av-offset.c: A/V offset from a mouth-opening signal and the audio envelope
 * (see th-av-offset.h). */
#include "th-av-offset.h"

#include <gio/gio.h>
#include <math.h>
#include <string.h>

#include "th-metrics.h"

void
th_av_offset_params_init (ThAvOffsetParams *params)
{
  params->max_lag_s = 0.4;
  params->step_s = 0.001;
  params->smooth_s = 0.12;
  params->detrend_s = 0.0;
}

/* An odd window of about SECONDS at frame period T, at least 1. */
static guint
window_frames (double seconds, double T)
{
  long w = lround (seconds / T);
  if (w < 1)
    return 1;
  return (guint) (w | 1);
}

/* OUT = the centred moving average of X over W frames (truncated at the ends). */
static void
moving_average (const double *x, guint n, guint w, double *prefix, double *out)
{
  guint half = w / 2;
  prefix[0] = 0.0;
  for (guint i = 0; i < n; i++)
    prefix[i + 1] = prefix[i] + x[i];
  for (guint i = 0; i < n; i++) {
    guint a = i >= half ? i - half : 0, b = MIN (n, i + half + 1);
    out[i] = (prefix[b] - prefix[a]) / (b - a);
  }
}

typedef struct {
  guint smooth_w, detrend_w;
  double *prefix, *smooth, *trend;   /* n + 1, n, n */
} Filter;

/* X smoothed, minus its trend when detrending, in place. */
static void
filter_apply (Filter *f, double *x, guint n)
{
  moving_average (x, n, f->smooth_w, f->prefix, f->smooth);
  if (f->detrend_w > 1)
    moving_average (x, n, f->detrend_w, f->prefix, f->trend);
  for (guint i = 0; i < n; i++)
    x[i] = f->smooth[i] - (f->detrend_w > 1 ? f->trend[i] : 0.0);
}

static gboolean
is_constant (const double *x, guint n)
{
  for (guint i = 1; i < n; i++)
    if (x[i] != x[0])
      return FALSE;
  return TRUE;
}

/* RMS amplitude of the samples shown in [T0, T1) (seconds on the video clock), from
 * the running sum of squares PREFIX; no samples there count as silence. */
static double
window_rms (const double *prefix, gsize n_samples, guint rate, double audio_start_s, double t0,
            double t1)
{
  double fa = (t0 - audio_start_s) * rate, fb = (t1 - audio_start_s) * rate;
  gsize a = fa <= 0 ? 0 : MIN (n_samples, (gsize) llround (fa));
  gsize b = fb <= 0 ? 0 : MIN (n_samples, (gsize) llround (fb));
  if (b <= a)
    return 0.0;
  return sqrt (MAX (0.0, prefix[b] - prefix[a]) / (double) (b - a));
}

/* The peak of R's curve, and the best value 3 frames or more away from it. */
static void
find_peak (ThAvOffset *r)
{
  guint best_i = 0;
  for (guint i = 1; i < r->n_lags; i++)
    if (r->curve[i] > r->curve[best_i])
      best_i = i;
  r->offset_s = r->first_lag_s + best_i * r->step_s;
  r->peak = r->curve[best_i];
  r->second = -1.0;
  for (guint i = 0; i < r->n_lags; i++)
    if (fabs ((double) i - best_i) * r->step_s >= 3 * r->frame_s - 1e-9)
      r->second = MAX (r->second, r->curve[i]);
}

gboolean
th_av_offset_estimate (const float *opening, guint n_frames, int fps_n, int fps_d,
                       const float *audio, gsize n_samples, guint rate, double audio_start_s,
                       const ThAvOffsetParams *params, ThAvOffset *out, GError **error)
{
  ThAvOffsetParams defaults;
  Filter filter;
  double T;
  long max_steps;
  g_autofree double *prefix = NULL, *video = NULL, *env = NULL;
  g_autofree double *f_prefix = NULL, *f_smooth = NULL, *f_trend = NULL;

  if (params == NULL) {
    th_av_offset_params_init (&defaults);
    params = &defaults;
  }
  *out = (ThAvOffset) { 0 };
  if (fps_n <= 0 || fps_d <= 0 || rate == 0 || !(params->step_s > 0) ||
      !(params->max_lag_s >= 0) || params->max_lag_s / params->step_s > 1e6) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_ARGUMENT,
                 "A/V offset: bad frame rate, sample rate or lag range");
    return FALSE;
  }
  T = (double) fps_d / fps_n;
  if (n_frames < 8 || params->max_lag_s > 0.5 * n_frames * T) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "A/V offset: %u frames are too few for lags of +-%.0f ms", n_frames,
                 params->max_lag_s * 1000.0);
    return FALSE;
  }
  filter.smooth_w = params->smooth_s > 0 ? window_frames (params->smooth_s, T) : 1;
  filter.detrend_w = params->detrend_s > 0 ? window_frames (params->detrend_s, T) : 1;
  filter.prefix = f_prefix = g_new (double, n_frames + 1);
  filter.smooth = f_smooth = g_new (double, n_frames);
  filter.trend = f_trend = g_new (double, n_frames);

  video = g_new (double, n_frames);
  for (guint k = 0; k < n_frames; k++)
    video[k] = opening[k];
  if (is_constant (video, n_frames)) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "A/V offset: the mouth opening does not change");
    return FALSE;
  }
  filter_apply (&filter, video, n_frames);

  prefix = g_new (double, n_samples + 1);
  prefix[0] = 0.0;
  for (gsize i = 0; i < n_samples; i++)
    prefix[i + 1] = prefix[i] + (double) audio[i] * audio[i];
  if (prefix[n_samples] <= 0.0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "A/V offset: the audio is silent");
    return FALSE;
  }

  max_steps = lround (params->max_lag_s / params->step_s);
  out->n_lags = (guint) (2 * max_steps + 1);
  out->step_s = params->step_s;
  out->first_lag_s = -max_steps * params->step_s;
  out->frame_s = T;
  out->n_clips = 1;
  out->curve = g_new (double, out->n_lags);
  env = g_new (double, n_frames);
  for (guint i = 0; i < out->n_lags; i++) {
    /* video late by D: the sound of what frame k shows came D earlier */
    double d = out->first_lag_s + i * params->step_s;
    for (guint k = 0; k < n_frames; k++)
      env[k] = window_rms (prefix, n_samples, rate, audio_start_s, k * T - d, (k + 1) * T - d);
    filter_apply (&filter, env, n_frames);
    out->curve[i] = th_pearson (env, video, n_frames);
  }
  find_peak (out);
  return TRUE;
}

gboolean
th_av_offset_pool (ThAvOffset *pooled, const ThAvOffset *clip, GError **error)
{
  g_return_val_if_fail (clip->curve != NULL, FALSE);
  if (pooled->curve == NULL) {
    *pooled = *clip;
    pooled->curve = g_memdup2 (clip->curve, clip->n_lags * sizeof (double));
    pooled->n_clips = 0;
    memset (pooled->curve, 0, clip->n_lags * sizeof (double));
  } else if (pooled->n_lags != clip->n_lags || fabs (pooled->step_s - clip->step_s) > 1e-12 ||
             fabs (pooled->first_lag_s - clip->first_lag_s) > 1e-9 ||
             fabs (pooled->frame_s - clip->frame_s) > 1e-9) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "A/V offset: clips at %.3f and %.3f fps, or on other lags, cannot be pooled",
                 1.0 / pooled->frame_s, 1.0 / clip->frame_s);
    return FALSE;
  }
  /* the running mean of the curves */
  pooled->n_clips++;
  for (guint i = 0; i < pooled->n_lags; i++)
    pooled->curve[i] += (clip->curve[i] - pooled->curve[i]) / pooled->n_clips;
  find_peak (pooled);
  return TRUE;
}

void
th_av_offset_clear (ThAvOffset *result)
{
  g_clear_pointer (&result->curve, g_free);
  result->n_lags = 0;
  result->n_clips = 0;
}
