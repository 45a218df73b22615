/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-realism.c: realism measures on video frames (see th-realism.h). */
#include "th-realism.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "th-metrics.h"
#include "th-phoneme.h"

/* Cheek boxes: centred this many lip widths beside and above the mouth centre,
 * this many lip widths square. mouthcompositor's mask reaches 0.8 widths sideways
 * (1.6-width window) and 0.6 up; 1.05 sideways and 0.35 up is on the cheek just
 * outside it, below the cheek bone and clear of the nose and the face's outline. */
#define CHEEK_SIDE 1.05f
#define CHEEK_UP 0.35f
#define CHEEK_SIZE 0.3f
/* ... but never nearer the face's outline (the jaw line, landmarks 2-3 and 13-14,
 * at about that height) than this many pixels: on GRID s1, whose face is about 2.1
 * lip widths wide at the mouth, a box 1.05 widths out fell half on the blue
 * background once the head turned a little, and read the outline's edge and the
 * head's motion against the background instead of the skin. */
#define CHEEK_OUTLINE_MARGIN 1.5f
/* The seam rings: the compositor's mask ellipse has semi-axes 0.8 and 0.6 lip
 * widths; rings from 0.85 to 1.45 of it, 0.05 apart. */
#define SEAM_AX 0.8f
#define SEAM_AY 0.6f
#define SEAM_R0 0.85f
#define SEAM_R1 1.45f
#define SEAM_STEP 0.05f
#define SEAM_N_RINGS 13

typedef struct {
  int x0, y0, x1, y1; /* [x0, x1) x [y0, y1), inside the image by one pixel */
} Box;

static inline float
luma (const guint8 *p)
{
  return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
}

static gboolean
box_clip (float cx, float cy, float hw, float hh, guint width, guint height, Box *b)
{
  b->x0 = MAX (1, (int) floorf (cx - hw));
  b->y0 = MAX (1, (int) floorf (cy - hh));
  b->x1 = MIN ((int) width - 1, (int) ceilf (cx + hw));
  b->y1 = MIN ((int) height - 1, (int) ceilf (cy + hh));
  return b->x1 - b->x0 >= 3 && b->y1 - b->y0 >= 3;
}

/* Sums of the 4-neighbour Laplacian of the luma over B: adds to *S and *SS, *N. */
static void
laplacian_sums (const guint8 *rgb, guint width, const Box *b, double *s, double *ss, double *n)
{
  gsize stride = (gsize) width * 3;
  for (int y = b->y0; y < b->y1; y++) {
    const guint8 *row = rgb + y * stride;
    for (int x = b->x0; x < b->x1; x++) {
      const guint8 *p = row + x * 3;
      float l = luma (p - 3) + luma (p + 3) + luma (p - stride) + luma (p + stride) - 4.f * luma (p);
      *s += l;
      *ss += (double) l * l;
      *n += 1;
    }
  }
}

static float
variance (double s, double ss, double n)
{
  double m;
  if (n < 2)
    return NAN;
  m = s / n;
  return (float) MAX (0.0, ss / n - m * m);
}

static float
mean_abs_diff (const guint8 *a, const guint8 *b, guint width, const Box *box, double *n_out)
{
  gsize stride = (gsize) width * 3;
  double s = 0, n = 0;
  for (int y = box->y0; y < box->y1; y++)
    for (int x = box->x0; x < box->x1; x++) {
      gsize k = y * stride + x * 3;
      s += fabsf (luma (a + k) - luma (b + k));
      n++;
    }
  *n_out = n;
  return n > 0 ? (float) (s / n) : NAN;
}

/* The radial gradient energy per ring (see th-realism.h), and the seam from it. */
static float
seam_strength (const guint8 *rgb, guint width, guint height, float cx, float cy, float angle,
               float w)
{
  double e[SEAM_N_RINGS] = { 0 }, cnt[SEAM_N_RINGS] = { 0 }, ring_e[SEAM_N_RINGS], peak = 0, med;
  guint n_rings = 0;
  float ax = SEAM_AX * w, ay = SEAM_AY * w;
  float ca = cosf (angle), sa = sinf (angle);
  float reach = SEAM_R1 * ax + 2.f;
  Box b;
  gsize stride = (gsize) width * 3;

  if (!box_clip (cx, cy, reach, reach, width, height, &b))
    return NAN;
  for (int y = b.y0; y < b.y1; y++)
    for (int x = b.x0; x < b.x1; x++) {
      float dx = x + 0.5f - cx, dy = y + 0.5f - cy;
      /* the ellipse's own frame: u along the lip line */
      float u = (ca * dx + sa * dy) / ax, v = (-sa * dx + ca * dy) / ay;
      float r = sqrtf (u * u + v * v);
      int ring = (int) floorf ((r - SEAM_R0) / SEAM_STEP + 0.5f);
      const guint8 *p = rgb + y * stride + x * 3;
      float gx, gy, nu, nv, nx, ny, nn, g;
      if (r < 1e-6f || ring < 0 || ring >= SEAM_N_RINGS)
        continue;
      gx = 0.5f * (luma (p + 3) - luma (p - 3));
      gy = 0.5f * (luma (p + stride) - luma (p - stride));
      /* the normal of the ellipse at (u, v), in image axes */
      nu = u / ax;
      nv = v / ay;
      nx = ca * nu - sa * nv;
      ny = sa * nu + ca * nv;
      nn = sqrtf (nx * nx + ny * ny);
      g = (gx * nx + gy * ny) / nn;
      e[ring] += (double) g * g;
      cnt[ring] += 1;
    }
  for (guint i = 0; i < SEAM_N_RINGS; i++)
    if (cnt[i] >= 8) {
      ring_e[n_rings] = e[i] / cnt[i];
      peak = MAX (peak, ring_e[n_rings]);
      n_rings++;
    }
  if (n_rings < 5)
    return NAN;
  med = th_quantile (ring_e, n_rings, 0.5);
  return med > 1e-9 ? (float) (peak / med) : NAN;
}

void
th_frame_measure_invalid (ThFrameMeasure *m)
{
  m->valid = FALSE;
  m->opening = m->width = m->mouth_sharpness = m->cheek_sharpness = m->seam = NAN;
  m->mouth_change = m->face_change = NAN;
}

void
th_realism_measure_frame (const guint8 *rgb, const guint8 *prev_rgb, guint width, guint height,
                          const float *lx, const float *ly, ThFrameMeasure *m)
{
  float minx = G_MAXFLOAT, maxx = -G_MAXFLOAT, miny = G_MAXFLOAT, maxy = -G_MAXFLOAT;
  float cx = 0, cy = 0, w, angle, ux, uy;
  double s = 0, ss = 0, n = 0, nd;
  Box lip, cheek[2];
  gboolean have_cheek[2];

  g_return_if_fail (rgb && lx && ly && m);
  th_frame_measure_invalid (m);

  for (int i = 48; i < 68; i++) {
    cx += lx[i];
    cy += ly[i];
    if (i < 60) {
      minx = MIN (minx, lx[i]); maxx = MAX (maxx, lx[i]);
      miny = MIN (miny, ly[i]); maxy = MAX (maxy, ly[i]);
    }
  }
  cx /= 20.f;
  cy /= 20.f;
  w = hypotf (lx[54] - lx[48], ly[54] - ly[48]);
  if (!(w > 4.f) || !isfinite (cx) || !isfinite (cy))
    return;
  angle = atan2f (ly[54] - ly[48], lx[54] - lx[48]);
  m->valid = TRUE;
  m->width = w;
  m->opening = (hypotf (lx[61] - lx[67], ly[61] - ly[67]) + hypotf (lx[62] - lx[66], ly[62] - ly[66])
                + hypotf (lx[63] - lx[65], ly[63] - ly[65])) / 3.f;

  if (box_clip (0.5f * (minx + maxx), 0.5f * (miny + maxy), 0.5f * (maxx - minx),
                0.5f * (maxy - miny), width, height, &lip)) {
    laplacian_sums (rgb, width, &lip, &s, &ss, &n);
    m->mouth_sharpness = variance (s, ss, n);
  }

  /* the cheeks: beside the mouth along the lip line, a little up (against it) */
  ux = cosf (angle);
  uy = sinf (angle);
  s = ss = n = 0;
  for (int k = 0; k < 2; k++) {
    float side = k == 0 ? -1.f : 1.f;
    /* the outline at the cheek's height: its distance beside the mouth centre */
    int a = k == 0 ? 2 : 13, b = k == 0 ? 3 : 14;
    float ox = 0.5f * (lx[a] + lx[b]) - cx, oy = 0.5f * (ly[a] + ly[b]) - cy;
    float outline = fabsf (ox * ux + oy * uy);
    float reach = MIN (CHEEK_SIDE * w, outline - 0.5f * CHEEK_SIZE * w - CHEEK_OUTLINE_MARGIN);
    float px = cx + side * reach * ux + CHEEK_UP * w * uy;
    float py = cy + side * reach * uy - CHEEK_UP * w * ux;
    have_cheek[k] = box_clip (px, py, 0.5f * CHEEK_SIZE * w, 0.5f * CHEEK_SIZE * w, width, height,
                              &cheek[k]);
    if (have_cheek[k])
      laplacian_sums (rgb, width, &cheek[k], &s, &ss, &n);
  }
  m->cheek_sharpness = variance (s, ss, n);
  m->seam = seam_strength (rgb, width, height, cx, cy, angle, w);

  if (prev_rgb) {
    double sum = 0, cnt = 0;
    m->mouth_change = mean_abs_diff (rgb, prev_rgb, width, &lip, &nd);
    for (int k = 0; k < 2; k++)
      if (have_cheek[k]) {
        float d = mean_abs_diff (rgb, prev_rgb, width, &cheek[k], &nd);
        sum += d * nd;
        cnt += nd;
      }
    m->face_change = cnt > 0 ? (float) (sum / cnt) : NAN;
  }
}

static int
cmp_double (const void *a, const void *b)
{
  double x = *(const double *) a, y = *(const double *) b;
  return (x > y) - (x < y);
}

double
th_quantile (const double *v, guint n, double q)
{
  g_autofree double *s = g_new (double, MAX (n, 1));
  guint m = 0, lo, hi;
  double pos;
  for (guint i = 0; i < n; i++)
    if (isfinite (v[i]))
      s[m++] = v[i];
  if (m == 0)
    return NAN;
  qsort (s, m, sizeof *s, cmp_double);
  pos = q * (m - 1);
  lo = (guint) floor (pos);
  hi = MIN (lo + 1, m - 1);
  return s[lo] + (pos - lo) * (s[hi] - s[lo]);
}

const char *
th_realism_cue_name (ThRealismCue cue)
{
  static const char *const names[TH_N_CUES] = {
    "sharpness", "seam", "jerk", "jumps", "motion", "range", "stillness",
  };
  g_return_val_if_fail (cue < TH_N_CUES, NULL);
  return names[cue];
}

/* One field of the valid frames, as doubles. */
static guint
field (const ThFrameMeasure *m, guint n, gsize offset, double *out)
{
  guint k = 0;
  for (guint i = 0; i < n; i++)
    if (m[i].valid)
      out[k++] = *(const float *) ((const char *) &m[i] + offset);
  return k;
}

gboolean
th_realism_clip_cues (const ThFrameMeasure *m, guint n, double cues[TH_N_CUES])
{
  g_autofree double *a = g_new (double, MAX (n, 1));
  g_autofree double *b = g_new (double, MAX (n, 1));
  guint k, valid = 0;

  for (guint c = 0; c < TH_N_CUES; c++)
    cues[c] = NAN;
  for (guint i = 0; i < n; i++)
    valid += m[i].valid;
  if (valid < 8)
    return FALSE;

  k = field (m, n, G_STRUCT_OFFSET (ThFrameMeasure, mouth_sharpness), a);
  field (m, n, G_STRUCT_OFFSET (ThFrameMeasure, cheek_sharpness), b);
  cues[TH_CUE_SHARPNESS] = log (th_quantile (a, k, 0.5) / th_quantile (b, k, 0.5));
  field (m, n, G_STRUCT_OFFSET (ThFrameMeasure, seam), a);
  cues[TH_CUE_SEAM] = th_quantile (a, k, 0.5);

  /* jerk on consecutive valid frames of the opening */
  {
    double d1 = 0, d3 = 0;
    guint n1 = 0, n3 = 0;
    for (guint i = 1; i < n; i++)
      if (m[i].valid && m[i - 1].valid) {
        d1 += fabs (m[i].opening - m[i - 1].opening);
        n1++;
      }
    for (guint i = 3; i < n; i++)
      if (m[i].valid && m[i - 1].valid && m[i - 2].valid && m[i - 3].valid) {
        d3 += fabs (m[i].opening - 3 * m[i - 1].opening + 3 * m[i - 2].opening - m[i - 3].opening);
        n3++;
      }
    if (n1 > 0 && n3 > 0 && d1 > 0)
      cues[TH_CUE_JERK] = (d3 / n3) / (d1 / n1);
  }

  /* the image changes of the mouth against those of the cheeks */
  {
    guint nc = 0, still = 0;
    for (guint i = 0; i < n; i++)
      if (m[i].valid && isfinite (m[i].mouth_change) && isfinite (m[i].face_change)) {
        a[nc] = m[i].mouth_change - m[i].face_change;
        b[nc] = m[i].mouth_change / MAX (m[i].face_change, 1e-3f);
        still += m[i].mouth_change <= m[i].face_change;
        nc++;
      }
    if (nc >= 4) {
      double med = th_quantile (a, nc, 0.5);
      cues[TH_CUE_JUMPS] = th_quantile (a, nc, 0.95) / MAX (fabs (med), 0.05);
      cues[TH_CUE_MOTION] = log (MAX (th_quantile (b, nc, 0.5), 1e-3));
      cues[TH_CUE_STILLNESS] = (double) still / nc;
    }
  }

  k = field (m, n, G_STRUCT_OFFSET (ThFrameMeasure, opening), a);
  field (m, n, G_STRUCT_OFFSET (ThFrameMeasure, width), b);
  cues[TH_CUE_RANGE] = (th_quantile (a, k, 0.95) - th_quantile (a, k, 0.05)) / th_quantile (b, k, 0.5);
  return TRUE;
}

gboolean
th_realism_is_closed (const ThFrameMeasure *m)
{
  return m->valid && m->opening <= TH_REALISM_CLOSED_RATIO * m->width;
}

guint8 *
th_realism_frame_kinds (const guint8 *phonemes, guint n)
{
  guint8 *kinds = g_new (guint8, MAX (n, 1));
  for (guint i = 0; i < n; i++) {
    ThPhoneme ph = phonemes[i];
    if (ph == TH_PH_P || ph == TH_PH_B || ph == TH_PH_M) {
      kinds[i] = TH_REALISM_FRAME_CLOSURE;
    } else if (ph != TH_PH_SIL) {
      kinds[i] = TH_REALISM_FRAME_SPEECH;
    } else {
      gboolean near = FALSE;
      for (guint j = i >= TH_REALISM_REST_MARGIN ? i - TH_REALISM_REST_MARGIN : 0;
           j <= i + TH_REALISM_REST_MARGIN && j < n; j++)
        near |= phonemes[j] != TH_PH_SIL;
      kinds[i] = near ? TH_REALISM_FRAME_NEAR_SILENCE : TH_REALISM_FRAME_SILENCE;
    }
  }
  return kinds;
}

void
th_realism_compare (const ThFrameMeasure *clip, const ThFrameMeasure *real, const guint8 *kinds,
                    guint n, ThRealismCompare *out)
{
  g_autofree double *a = g_new (double, MAX (n, 1));
  g_autofree double *b = g_new (double, MAX (n, 1));
  guint k = 0;

  memset (out, 0, sizeof *out);

  /* the opening over speech, where both have landmarks */
  for (guint i = 0; i < n; i++)
    if (clip[i].valid && real[i].valid
        && (kinds[i] == TH_REALISM_FRAME_SPEECH || kinds[i] == TH_REALISM_FRAME_CLOSURE)) {
      a[k] = clip[i].opening;
      b[k] = real[i].opening;
      k++;
    }
  out->opening_r = k >= 4 ? th_pearson (a, b, k) : NAN;

  k = field (clip, n, G_STRUCT_OFFSET (ThFrameMeasure, opening), a);
  {
    guint kr = field (real, n, G_STRUCT_OFFSET (ThFrameMeasure, opening), b);
    double range_real = th_quantile (b, kr, 0.95) - th_quantile (b, kr, 0.05);
    out->range_ratio = (th_quantile (a, k, 0.95) - th_quantile (a, k, 0.05)) / range_real;
  }

  {
    double cs[2], seam[2];
    const ThFrameMeasure *which[2] = { clip, real };
    for (int w = 0; w < 2; w++) {
      guint km = field (which[w], n, G_STRUCT_OFFSET (ThFrameMeasure, mouth_sharpness), a);
      field (which[w], n, G_STRUCT_OFFSET (ThFrameMeasure, cheek_sharpness), b);
      cs[w] = th_quantile (a, km, 0.5) / th_quantile (b, km, 0.5);
      field (which[w], n, G_STRUCT_OFFSET (ThFrameMeasure, seam), a);
      seam[w] = th_quantile (a, km, 0.5);
    }
    out->sharpness_ratio = cs[0] / cs[1];
    out->seam = seam[0];
    out->seam_real = seam[1];
  }

  /* closures: runs of /p b m/ frames */
  for (guint i = 0; i < n;) {
    guint j = i;
    gboolean real_closes = FALSE, clip_closes = FALSE;
    if (kinds[i] != TH_REALISM_FRAME_CLOSURE) {
      i++;
      continue;
    }
    while (j < n && kinds[j] == TH_REALISM_FRAME_CLOSURE)
      j++;
    /* one frame either side: word alignments place phoneme edges to a frame or so */
    for (guint f = i > 0 ? i - 1 : 0; f < MIN (j + 1, n); f++) {
      real_closes |= th_realism_is_closed (&real[f]);
      clip_closes |= th_realism_is_closed (&clip[f]);
    }
    if (real_closes) {
      out->closures++;
      out->closures_closed += clip_closes;
    }
    i = j;
  }

  for (guint i = 0; i < n; i++)
    if (kinds[i] == TH_REALISM_FRAME_SILENCE) {
      out->silence_frames++;
      out->silence_closed += th_realism_is_closed (&clip[i]);
    }
}
