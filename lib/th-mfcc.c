/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mfcc.c: MFCC features with a radix-2 FFT of our own. */
#include "th-mfcc.h"

#include <math.h>
#include <string.h>

G_DEFINE_QUARK (th-mfcc-error-quark, th_mfcc_error)

void
th_mfcc_options_init (ThMfccOptions *o)
{
  g_return_if_fail (o != NULL);
  o->frame_ms = 25.0;
  o->hop_ms = 5.0;
  o->fmin = 60.0;
  o->fmax = 7600.0;
  o->n_mels = 26;
  o->n_ceps = 13;
  o->floor_db = 50.0;
  o->preemphasis = 0.97;
  o->deltas = TRUE;
  o->cmn = TRUE;
  o->cvn = FALSE;
  o->speech_db = 30.0;
}

double
th_hz_to_mel (double hz)
{
  return 2595.0 * log10 (1.0 + hz / 700.0);
}

double
th_mel_to_hz (double mel)
{
  return 700.0 * (pow (10.0, mel / 2595.0) - 1.0);
}

/* ---- FFT ---------------------------------------------------------------- */

typedef struct {
  guint n;
  float *cos_t, *sin_t; /* n / 2 twiddles */
  guint *rev;           /* bit reversal permutation */
} FftPlan;

static void
fft_plan_init (FftPlan *p, guint n)
{
  guint bits = 0;

  while ((1u << bits) < n)
    bits++;
  p->n = n;
  p->cos_t = g_new (float, MAX (n / 2, 1));
  p->sin_t = g_new (float, MAX (n / 2, 1));
  p->rev = g_new (guint, n);
  for (guint k = 0; k < n / 2; k++) {
    double a = -2.0 * G_PI * k / n;
    p->cos_t[k] = (float) cos (a);
    p->sin_t[k] = (float) sin (a);
  }
  for (guint i = 0; i < n; i++) {
    guint r = 0;
    for (guint b = 0; b < bits; b++)
      if (i & (1u << b))
        r |= 1u << (bits - 1 - b);
    p->rev[i] = r;
  }
}

static void
fft_plan_clear (FftPlan *p)
{
  g_free (p->cos_t);
  g_free (p->sin_t);
  g_free (p->rev);
}

static void
fft_run (const FftPlan *p, float *re, float *im)
{
  guint n = p->n;

  for (guint i = 0; i < n; i++) {
    guint r = p->rev[i];
    if (r > i) {
      float t = re[i]; re[i] = re[r]; re[r] = t;
      t = im[i]; im[i] = im[r]; im[r] = t;
    }
  }
  for (guint len = 2; len <= n; len <<= 1) {
    guint half = len / 2, step = n / len;
    for (guint i = 0; i < n; i += len) {
      for (guint k = 0; k < half; k++) {
        float wr = p->cos_t[k * step], wi = p->sin_t[k * step];
        guint a = i + k, b = a + half;
        float xr = re[b] * wr - im[b] * wi;
        float xi = re[b] * wi + im[b] * wr;
        re[b] = re[a] - xr;
        im[b] = im[a] - xi;
        re[a] += xr;
        im[a] += xi;
      }
    }
  }
}

void
th_fft (float *re, float *im, guint n)
{
  FftPlan p;

  g_return_if_fail (n > 0 && (n & (n - 1)) == 0);
  fft_plan_init (&p, n);
  fft_run (&p, re, im);
  fft_plan_clear (&p);
}

/* ---- features ----------------------------------------------------------- */

void
th_features_free (ThFeatures *f)
{
  if (f == NULL)
    return;
  g_free (f->data);
  g_free (f->energy_db);
  g_free (f);
}

static gboolean
check_options (const ThMfccOptions *o, guint rate, GError **error)
{
  if (rate < 4000 || rate > 384000) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION,
                 "sample rate %u Hz is outside 4000..384000", rate);
    return FALSE;
  }
  if (!(o->frame_ms >= 5.0 && o->frame_ms <= 200.0) ||
      !(o->hop_ms >= 1.0 && o->hop_ms <= o->frame_ms)) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION,
                 "frame %g ms / hop %g ms: the frame must be 5..200 ms and the hop "
                 "1 ms .. the frame", o->frame_ms, o->hop_ms);
    return FALSE;
  }
  if (o->n_mels < 4 || o->n_mels > 128 || o->n_ceps < 2 || o->n_ceps > o->n_mels) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION,
                 "%u mel filters and %u coefficients: need 4..128 filters and "
                 "2..filters coefficients", o->n_mels, o->n_ceps);
    return FALSE;
  }
  if (!(o->fmin >= 0.0 && o->fmin < MIN (o->fmax, rate / 2.0) - 100.0)) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION,
                 "filterbank %g..%g Hz does not fit below the Nyquist frequency %g Hz",
                 o->fmin, o->fmax, rate / 2.0);
    return FALSE;
  }
  if (!(o->floor_db > 0.0 && o->floor_db <= 200.0) ||
      !(o->speech_db > 0.0 && o->speech_db <= 200.0) ||
      !(o->preemphasis >= 0.0 && o->preemphasis < 1.0)) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION,
                 "floor %g dB, speech %g dB or pre-emphasis %g out of range",
                 o->floor_db, o->speech_db, o->preemphasis);
    return FALSE;
  }
  return TRUE;
}

/* Triangular filters on the FFT bins: weights n_mels x (nfft / 2 + 1). */
static float *
mel_filterbank (const ThMfccOptions *o, guint rate, guint nfft)
{
  guint nbins = nfft / 2 + 1;
  float *w = g_new0 (float, (gsize) o->n_mels * nbins);
  double fmax = MIN (o->fmax, rate / 2.0);
  double mlo = th_hz_to_mel (o->fmin), mhi = th_hz_to_mel (fmax);

  for (guint m = 0; m < o->n_mels; m++) {
    double lo = th_mel_to_hz (mlo + (mhi - mlo) * m / (o->n_mels + 1));
    double mid = th_mel_to_hz (mlo + (mhi - mlo) * (m + 1) / (o->n_mels + 1));
    double hi = th_mel_to_hz (mlo + (mhi - mlo) * (m + 2) / (o->n_mels + 1));
    double sum = 0;
    for (guint k = 0; k < nbins; k++) {
      double f = (double) k * rate / nfft, v = 0;
      if (f > lo && f <= mid)
        v = (f - lo) / (mid - lo);
      else if (f > mid && f < hi)
        v = (hi - f) / (hi - mid);
      w[(gsize) m * nbins + k] = (float) v;
      sum += v;
    }
    /* a filter narrower than a bin still gets the bin nearest its centre */
    if (sum == 0) {
      guint k = MIN ((guint) lround (mid * nfft / rate), nbins - 1);
      w[(gsize) m * nbins + k] = 1.f;
    }
  }
  return w;
}

static void
normalize (ThFeatures *f, const ThMfccOptions *o, guint n_ceps)
{
  guint dim = f->dim;
  g_autofree double *sum = g_new0 (double, dim);
  g_autofree double *sq = g_new0 (double, dim);
  guint n = 0;

  for (guint i = 0; i < f->n_frames; i++) {
    const float *x = f->data + (gsize) i * dim;
    if (f->energy_db[i] < -o->speech_db)
      continue;
    n++;
    for (guint d = 0; d < dim; d++) {
      sum[d] += x[d];
      sq[d] += (double) x[d] * x[d];
    }
  }
  if (n < 2)
    return;
  for (guint d = 0; d < dim; d++) {
    double mean = sum[d] / n;
    double sd = sqrt (MAX (sq[d] / n - mean * mean, 1e-12));
    /* c0 is already relative to the loudest frame; deltas have no offset */
    gboolean sub = o->cmn && d > 0 && d < n_ceps;
    gboolean div = o->cvn && d != 0 && d != n_ceps;
    for (guint i = 0; i < f->n_frames; i++) {
      float *x = f->data + (gsize) i * dim + d;
      double v = *x;
      if (sub)
        v -= mean;
      if (div)
        v /= sd;
      *x = (float) v;
    }
  }
}

ThFeatures *
th_mfcc_compute (const ThMfccOptions *opts, const float *samples, gsize n_samples, guint rate,
                 GError **error)
{
  ThMfccOptions defaults;
  const ThMfccOptions *o = opts;
  guint flen, hop, nfft, nbins, n_ceps;
  gsize n_frames;
  FftPlan plan;
  g_autofree float *window = NULL, *fb = NULL, *re = NULL, *im = NULL, *dct = NULL;
  g_autofree float *mel = NULL; /* n_frames x n_mels, linear energies */
  g_autofree double *energy = NULL;
  double max_energy = 0, max_mel = 0, mel_floor, e_floor;
  ThFeatures *f;

  g_return_val_if_fail (samples != NULL || n_samples == 0, NULL);
  if (o == NULL) {
    th_mfcc_options_init (&defaults);
    o = &defaults;
  }
  if (!check_options (o, rate, error))
    return NULL;

  flen = (guint) lround (o->frame_ms * rate / 1000.0);
  hop = MAX ((guint) lround (o->hop_ms * rate / 1000.0), 1);
  if (n_samples < flen) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_SHORT,
                 "%" G_GSIZE_FORMAT " samples are shorter than one %g ms frame",
                 n_samples, o->frame_ms);
    return NULL;
  }
  for (nfft = 16; nfft < flen; nfft <<= 1)
    ;
  nbins = nfft / 2 + 1;
  n_frames = (n_samples + hop - 1) / hop;
  if (n_frames > G_MAXUINT / 64) {
    g_set_error (error, TH_MFCC_ERROR, TH_MFCC_ERROR_OPTION, "the audio is too long");
    return NULL;
  }
  n_ceps = o->n_ceps;

  window = g_new (float, flen);
  for (guint i = 0; i < flen; i++)
    window[i] = (float) (0.54 - 0.46 * cos (2.0 * G_PI * i / (flen - 1)));
  fb = mel_filterbank (o, rate, nfft);
  dct = g_new (float, (gsize) n_ceps * o->n_mels);
  for (guint c = 0; c < n_ceps; c++)
    for (guint m = 0; m < o->n_mels; m++)
      dct[c * o->n_mels + m] = (float) (sqrt (2.0 / o->n_mels) *
                                        cos (G_PI * c * (m + 0.5) / o->n_mels));
  re = g_new (float, nfft);
  im = g_new (float, nfft);
  mel = g_new (float, n_frames * o->n_mels);
  energy = g_new (double, n_frames);
  fft_plan_init (&plan, nfft);

  for (gsize i = 0; i < n_frames; i++) {
    /* centred at (i + 0.5) * hop */
    gint64 first = (gint64) (i * hop) + hop / 2 - flen / 2;
    double e = 0;
    for (guint k = 0; k < flen; k++) {
      gint64 s = first + k;
      double x = 0;
      if (s >= 0 && (gsize) s < n_samples) {
        x = samples[s];
        if (o->preemphasis > 0)
          x -= o->preemphasis * (s > 0 ? samples[s - 1] : 0.f);
      }
      re[k] = (float) (x * window[k]);
      e += (double) re[k] * re[k];
    }
    memset (re + flen, 0, (nfft - flen) * sizeof (float));
    memset (im, 0, nfft * sizeof (float));
    fft_run (&plan, re, im);
    for (guint k = 0; k < nbins; k++)
      re[k] = re[k] * re[k] + im[k] * im[k];
    for (guint m = 0; m < o->n_mels; m++) {
      const float *w = fb + (gsize) m * nbins;
      double acc = 0;
      for (guint k = 0; k < nbins; k++)
        acc += (double) w[k] * re[k];
      mel[i * o->n_mels + m] = (float) acc;
      max_mel = MAX (max_mel, acc);
    }
    energy[i] = e;
    max_energy = MAX (max_energy, e);
  }
  fft_plan_clear (&plan);

  f = g_new0 (ThFeatures, 1);
  f->n_frames = (guint) n_frames;
  f->dim = o->deltas ? 2 * n_ceps : n_ceps;
  f->hop_s = (double) hop / rate;
  f->frame_s = (double) flen / rate;
  f->data = g_new0 (float, n_frames * f->dim);
  f->energy_db = g_new (float, n_frames);

  /* floors relative to the loudest: digital silence and noise look alike */
  mel_floor = MAX (max_mel, 1e-30) * pow (10.0, -o->floor_db / 10.0);
  e_floor = MAX (max_energy, 1e-30) * pow (10.0, -o->floor_db / 10.0);
  for (gsize i = 0; i < n_frames; i++) {
    float *x = f->data + i * f->dim;
    float logmel[128];
    double edb = 10.0 * log10 (MAX (energy[i], e_floor) / MAX (max_energy, 1e-30));
    for (guint m = 0; m < o->n_mels; m++)
      logmel[m] = (float) log (MAX (mel[i * o->n_mels + m], mel_floor) / mel_floor);
    for (guint c = 1; c < n_ceps; c++) {
      double acc = 0;
      for (guint m = 0; m < o->n_mels; m++)
        acc += dct[c * o->n_mels + m] * logmel[m];
      x[c] = (float) acc;
    }
    x[0] = (float) (edb / 10.0);
    f->energy_db[i] = (float) edb;
  }

  if (o->deltas) {
    int K = MAX (1, (int) lround (20.0 / (f->hop_s * 1000.0)));
    double denom = 0;
    for (int k = 1; k <= K; k++)
      denom += 2.0 * k * k;
    for (gsize i = 0; i < n_frames; i++) {
      float *d = f->data + i * f->dim + n_ceps;
      for (guint c = 0; c < n_ceps; c++) {
        double acc = 0;
        for (int k = 1; k <= K; k++) {
          gsize a = (gsize) MIN ((gint64) (n_frames - 1), (gint64) i + k);
          gsize b = (gsize) MAX ((gint64) 0, (gint64) i - k);
          acc += k * (f->data[a * f->dim + c] - f->data[b * f->dim + c]);
        }
        d[c] = (float) (acc / denom);
      }
    }
  }
  if (o->cmn || o->cvn)
    normalize (f, o, n_ceps);
  return f;
}

ThFeatures *
th_mfcc_compute_s16 (const ThMfccOptions *opts, const gint16 *samples, gsize n_samples,
                     guint rate, GError **error)
{
  g_autofree float *x = g_new (float, MAX (n_samples, 1));

  g_return_val_if_fail (samples != NULL || n_samples == 0, NULL);
  for (gsize i = 0; i < n_samples; i++)
    x[i] = samples[i] / 32768.f;
  return th_mfcc_compute (opts, x, n_samples, rate, error);
}
