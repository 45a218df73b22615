/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-patch.c: the patch's box in the frame and its elliptical, feathered mask
 * (clipped by the face's outline where one is known). */
#include "th-patch.h"

#include <math.h>
#include <string.h>

void
th_patch_init (ThPatch *patch)
{
  memset (patch, 0, sizeof (*patch));
}

void
th_patch_clear (ThPatch *patch)
{
  g_free (patch->val);
  g_free (patch->alpha);
  g_free (patch->dist);
  g_free (patch->corr);
  g_free (patch->weight);
  g_free (patch->ring);
  g_free (patch->fit);
  g_free (patch->deep);
  th_patch_init (patch);
}

static void
patch_reserve (ThPatch *p, gsize n)
{
  if (n <= p->alloc)
    return;
  p->val = g_renew (float, p->val, n * 3);
  p->alpha = g_renew (float, p->alpha, n);
  p->dist = g_renew (float, p->dist, n);
  p->corr = g_renew (float, p->corr, n * 3);
  p->weight = g_renew (float, p->weight, n);
  p->alloc = n;
}

static inline float
smoothstep (float t)
{
  return t * t * (3.f - 2.f * t);
}

static void
append_index (gint **list, guint *n, guint *alloc, gint k)
{
  if (*n == *alloc) {
    *alloc = MAX (256, *alloc * 2);
    *list = g_renew (gint, *list, *alloc);
  }
  (*list)[(*n)++] = k;
}

static inline gboolean
in_mask (const ThPatch *p, gint i, gint j)
{
  return i >= 0 && j >= 0 && i < p->w && j < p->h && p->alpha[(gsize) j * p->w + i] > 0.f;
}

/* The fit's ring pixels and the deep runs of the rows, from alpha and dist. */
static void
lists (ThPatch *p, gint frame_w, gint frame_h)
{
  p->n_fit = 0;
  for (guint r = 0; r < p->n_ring; r++) {
    gint q = p->ring[r], i = q % p->w, j = q / p->w, x = p->x0 + i, y = p->y0 + j;
    if (in_mask (p, i - 1, j) && in_mask (p, i + 1, j) && in_mask (p, i, j - 1)
        && in_mask (p, i, j + 1) && x >= 1 && y >= 1 && x + 1 < frame_w && y + 1 < frame_h)
      append_index (&p->fit, &p->n_fit, &p->fit_alloc, q);
  }
  if (p->deep_alloc < (gsize) p->h * 2) {
    p->deep_alloc = (gsize) p->h * 2;
    p->deep = g_renew (gint, p->deep, p->deep_alloc);
  }
  for (gint j = 0; j < p->h; j++) {
    const float *dist = p->dist + (gsize) j * p->w;
    gint lo = 1, hi = p->w - 1;
    if (j == 0 || j + 1 >= p->h)
      lo = hi = 0;
    while (lo < hi && !(dist[lo] > 2.f))
      lo++;
    while (hi > lo && !(dist[hi - 1] > 2.f))
      hi--;
    for (gint i = lo; i < hi; i++)
      if (!(dist[i] > 2.f)) {
        lo = hi = -1;
        break;
      }
    p->deep[2 * j] = lo;
    p->deep[2 * j + 1] = hi;
  }
}

/* The face's outline as place() reads it, per segment of th_outline_at's
 * interpolation (0: above row 0's centre, held; k + 1: between rows k and
 * k + 1; TH_OUTLINE_ROWS: below the last row's centre, held): the edges as
 * lines in v, l = l0 + l1 v and r = r0 + r1 v, and 1 / |grad| of u - l and
 * r - u, so that their values are distances across the edge, not along the
 * row. The same interpolation as th_outline_at, without a call per pixel. */
typedef struct {
  float scale;            /* segment position per mouth pixel of v */
  float s, margin;        /* frame pixels per mouth pixel; the inset, frame pixels */
  float l0[TH_OUTLINE_ROWS + 1], l1[TH_OUTLINE_ROWS + 1], norm_l[TH_OUTLINE_ROWS + 1];
  float r0[TH_OUTLINE_ROWS + 1], r1[TH_OUTLINE_ROWS + 1], norm_r[TH_OUTLINE_ROWS + 1];
  gboolean known[TH_OUTLINE_ROWS + 1];
} Clip;

static void
clip_segment (Clip *c, guint seg, const float *edge, guint k0, guint k1, float *e0, float *e1,
              float *norm)
{
  float step = edge[k1] - edge[k0];

  /* edge (v) = edge[k0] + (v scale - 0.5 - k0) step */
  e0[seg] = edge[k0] - (k0 + 0.5f) * step;
  e1[seg] = step * c->scale;
  norm[seg] = 1.f / sqrtf (1.f + e1[seg] * e1[seg]);
  c->known[seg] = c->known[seg] && isfinite (edge[k0]) && isfinite (edge[k1]);
}

static void
clip_init (Clip *c, const ThOutline *outline, guint mh, float s, float feather)
{
  c->scale = (float) TH_OUTLINE_ROWS / mh;
  c->s = s;
  c->margin = TH_PATCH_OUTLINE_MARGIN + feather;
  for (guint seg = 0; seg <= TH_OUTLINE_ROWS; seg++) {
    guint k0 = seg == 0 ? 0 : MIN (seg - 1, TH_OUTLINE_ROWS - 1);
    guint k1 = MIN (seg, TH_OUTLINE_ROWS - 1);
    c->known[seg] = TRUE;
    clip_segment (c, seg, outline->left, k0, k1, c->l0, c->l1, c->norm_l);
    clip_segment (c, seg, outline->right, k0, k1, c->r0, c->r1, c->norm_r);
  }
}

/* The distance of mouth image point (U, V) to the outline inset by the margin,
 * frame pixels (first order, as the ellipse's), <= 0 outside; G_MAXFLOAT where
 * the outline is not known. Exact per pixel (v changes along a turned row),
 * only for the pixels inside the ellipse. */
static inline float
clip_distance (const Clip *c, float u, float v)
{
  float pos = v * c->scale - 0.5f;
  guint seg = pos > 0.f ? MIN ((guint) pos + 1, (guint) TH_OUTLINE_ROWS) : 0;

  if (!c->known[seg])
    return G_MAXFLOAT;
  return MIN ((u - c->l0[seg] - c->l1[seg] * v) * c->norm_l[seg],
              (c->r0[seg] + c->r1[seg] * v - u) * c->norm_r[seg]) * c->s - c->margin;
}

static gboolean place (ThPatch *p, const float affine[6], guint mw, guint mh, gint frame_w,
                       gint frame_h, float feather, gint align, const ThOutline *outline);

gboolean
th_patch_place (ThPatch *p, const float affine[6], guint mw, guint mh, gint frame_w,
                gint frame_h, float feather, gint align)
{
  return th_patch_place_clipped (p, affine, mw, mh, frame_w, frame_h, feather, align, NULL);
}

/* Whether OUTLINE comes near enough to the MW x MH ellipse to change any pixel
 * place() marks: inset by the margin, the feather, the matching's ring and a
 * pixel (REACH frame pixels; S frame pixels per mouth pixel), does it cut into
 * the ellipse on any of 4 samples per outline row? Most frames of a default
 * window never come near the jaw: they keep the unclipped mask, cached. */
static gboolean
outline_reaches (const ThOutline *outline, guint mw, guint mh, float s, float reach)
{
  float rx = mw / 2.f, ry = mh / 2.f, inset = reach / s;
  const guint n = 4 * TH_OUTLINE_ROWS;

  for (guint i = 0; i <= n; i++) {
    float v = (float) mh * i / n, dy = (v - ry) / ry, hw, l, r;
    if (!th_outline_at (outline, mh, v, &l, &r))
      continue;
    hw = dy * dy < 1.f ? rx * sqrtf (1.f - dy * dy) : 0.f;
    if (rx - hw < l + inset || rx + hw > r - inset)
      return TRUE;
  }
  return FALSE;
}

gboolean
th_patch_place_clipped (ThPatch *p, const float affine[6], guint mw, guint mh, gint frame_w,
                        gint frame_h, float feather, gint align, const ThOutline *outline)
{
  gboolean clipped;
  double det = (double) affine[0] * affine[4] - (double) affine[1] * affine[3];

  g_return_val_if_fail (mw > 0 && mh > 0 && align >= 1, FALSE);
  clipped = outline != NULL && th_outline_known (outline) && fabs (det) >= 1e-6
            && outline_reaches (outline, mw, mh, (float) sqrt (fabs (det)),
                                TH_PATCH_OUTLINE_MARGIN + feather + th_patch_ring_width (feather)
                                    + 1.f);
  if (p->placed.valid && memcmp (p->placed.affine, affine, sizeof (p->placed.affine)) == 0
      && p->placed.feather == feather && p->placed.mw == mw && p->placed.mh == mh
      && p->placed.frame_w == frame_w && p->placed.frame_h == frame_h
      && p->placed.align == align && p->placed.clipped == clipped
      && (!clipped || memcmp (&p->placed.outline, outline, sizeof (*outline)) == 0))
    return p->placed.result;
  p->placed.valid = TRUE;
  memcpy (p->placed.affine, affine, sizeof (p->placed.affine));
  p->placed.feather = feather;
  p->placed.mw = mw;
  p->placed.mh = mh;
  p->placed.frame_w = frame_w;
  p->placed.frame_h = frame_h;
  p->placed.align = align;
  p->placed.clipped = clipped;
  if (clipped)
    p->placed.outline = *outline;
  p->placed.result = place (p, affine, mw, mh, frame_w, frame_h, feather, align,
                            clipped ? outline : NULL);
  return p->placed.result;
}

/* The outline's distances in dist (0 outside) made true bounds: none farther
 * than a neighbour's plus the step to it (1, or sqrt 2 diagonally), by a
 * chamfer pass forth and back. The first-order distance is optimistic where the
 * outline bends (the chin's rows), and the steps rely on dist: a pixel deeper
 * than 2 has all 8 neighbours in the mask (th-sharpness reads them unchecked).
 * Beyond the box nothing is clipped. */
static void
bound_distances (ThPatch *p)
{
  const float diag = 1.41421356f;
  gint w = p->w, h = p->h;
#define D(i, j) ((i) < 0 || (j) < 0 || (i) >= w || (j) >= h ? G_MAXFLOAT \
                 : p->dist[(gsize) (j) * w + (i)])
  for (gint j = 0; j < h; j++)
    for (gint i = 0; i < w; i++) {
      float *d = &p->dist[(gsize) j * w + i];
      *d = MIN (*d, MIN (MIN (D (i - 1, j) + 1.f, D (i, j - 1) + 1.f),
                         MIN (D (i - 1, j - 1) + diag, D (i + 1, j - 1) + diag)));
    }
  for (gint j = h - 1; j >= 0; j--)
    for (gint i = w - 1; i >= 0; i--) {
      float *d = &p->dist[(gsize) j * w + i];
      *d = MIN (*d, MIN (MIN (D (i + 1, j) + 1.f, D (i, j + 1) + 1.f),
                         MIN (D (i + 1, j + 1) + diag, D (i - 1, j + 1) + diag)));
    }
#undef D
}

static gboolean
place (ThPatch *p, const float affine[6], guint mw, guint mh, gint frame_w, gint frame_h,
       float feather, gint align, const ThOutline *outline)
{
  Clip clip = { 0 };
  double det = (double) affine[0] * affine[4] - (double) affine[1] * affine[3];
  float i0, i1, i3, i4, s, rx, ry, r2_inner, ring_width = th_patch_ring_width (feather);
  float min_x = G_MAXFLOAT, max_x = -G_MAXFLOAT, min_y = G_MAXFLOAT, max_y = -G_MAXFLOAT;
  gint x0, x1, y0, y1;

  if (fabs (det) < 1e-6 || frame_w <= 0 || frame_h <= 0)
    return FALSE;
  for (guint k = 0; k < 4; k++) {
    float u = (k & 1) ? mw : 0, v = (k & 2) ? mh : 0;
    float X = affine[0] * u + affine[1] * v + affine[2];
    float Y = affine[3] * u + affine[4] * v + affine[5];
    min_x = MIN (min_x, X); max_x = MAX (max_x, X);
    min_y = MIN (min_y, Y); max_y = MAX (max_y, Y);
  }
  if (!(max_x > 0 && max_y > 0 && min_x < frame_w && min_y < frame_h))
    return FALSE; /* (NaN placements too) */
  x0 = MAX (0, (gint) floorf (min_x));
  y0 = MAX (0, (gint) floorf (min_y));
  x1 = MIN (frame_w, (gint) ceilf (MIN (max_x, (float) frame_w)));
  y1 = MIN (frame_h, (gint) ceilf (MIN (max_y, (float) frame_h)));
  x0 -= x0 % align;
  y0 -= y0 % align;
  x1 = MIN (frame_w, (x1 + align - 1) / align * align);
  y1 = MIN (frame_h, (y1 + align - 1) / align * align);
  if (x1 <= x0 || y1 <= y0)
    return FALSE;

  p->x0 = x0;
  p->y0 = y0;
  p->w = x1 - x0;
  p->h = y1 - y0;
  patch_reserve (p, (gsize) p->w * p->h);

  i0 = (float) (affine[4] / det);
  i1 = (float) (-affine[1] / det);
  i3 = (float) (-affine[3] / det);
  i4 = (float) (affine[0] / det);
  s = (float) sqrt (fabs (det)); /* frame pixels per mouth pixel */
  rx = mw / 2.f;
  ry = mh / 2.f;
  /* inside this the pixel is farther from the edge than the feather and the
   * matching's ring (|grad r| <= 1 / min (rx, ry)): no square roots there */
  {
    float inner = 1.f - (th_patch_ring_width (feather) + 1.f) / (MIN (rx, ry) * s);
    r2_inner = inner > 0.f ? inner * inner : 0.f;
  }
  if (outline) {
    /* the outline's distance at every pixel of the box, made a true bound */
    clip_init (&clip, outline, mh, s, feather);
    for (gint j = 0; j < p->h; j++) {
      float X = x0 + 0.5f - affine[2], Y = y0 + j + 0.5f - affine[5];
      float u = i0 * X + i1 * Y, v = i3 * X + i4 * Y;
      float *dist = p->dist + (gsize) j * p->w;
      for (gint i = 0; i < p->w; i++, u += i0, v += i3)
        dist[i] = MAX (clip_distance (&clip, u, v), 0.f);
    }
    bound_distances (p);
  }

  p->n_ring = 0;
  for (gint j = 0; j < p->h; j++) {
    float X = x0 + 0.5f - affine[2], Y = y0 + j + 0.5f - affine[5];
    float u = i0 * X + i1 * Y, v = i3 * X + i4 * Y;
    gsize row = (gsize) j * p->w;
    for (gint i = 0; i < p->w; i++, u += i0, v += i3) {
      gsize k = row + i;
      float dx = (u - rx) / rx, dy = (v - ry) / ry, r2 = dx * dx + dy * dy, d;

      if (r2 >= 1.f) {
        p->alpha[k] = 0.f;
        p->dist[k] = -1.f;
        continue;
      }
      /* distance to the ellipse, first order, in frame pixels */
      if (r2 < r2_inner || r2 <= 1e-8f) {
        d = G_MAXFLOAT;
      } else {
        float r = sqrtf (r2);
        float g = sqrtf ((dx / rx) * (dx / rx) + (dy / ry) * (dy / ry)) / r;
        d = (1.f - r) / g * s;
      }
      if (outline) {
        /* the mask ends inside the face too (dist holds the outline's
         * bounded distance, above) */
        d = MIN (d, p->dist[k]);
        if (!(d > 0.f)) {
          p->alpha[k] = 0.f;
          p->dist[k] = -1.f;
          continue;
        }
      }
      p->alpha[k] = feather > 0.f ? smoothstep (MIN (d / feather, 1.f)) : MIN (d + 0.5f, 1.f);
      p->dist[k] = d;
      if (d <= ring_width && p->alpha[k] > 0.f)
        append_index (&p->ring, &p->n_ring, &p->ring_alloc, (gint) k);
    }
  }
  lists (p, frame_w, frame_h);
  return TRUE;
}
