/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-patch.h: the mouth patch of one video frame, and the planes it goes into.
 *
 * The compositor's pixel path is plain C over planes (the element only maps its
 * frames into ThPlanes), one step per file:
 *
 *   th_patch_place      (here) the patch's box in the frame and its elliptical,
 *                       feathered mask
 *   th_warp_patch       (th-warp.h) the mouth image resampled into the patch, in
 *                       the frame's colour space, in one step
 *   th_sharpness_match  (th-sharpness.h) the patch's fine detail matched to the
 *                       background's in the border ring
 *   th_color_match      (th-color-match.h) contrast and a membrane matched to the
 *                       background under the mask's edge
 *   th_blend_patch      (th-blend.h) the patch blended into the planes, each
 *                       component on its own (subsampled) grid
 *
 * Coordinates: frame pixel (x, y) covers [x, x+1) x [y, y+1), its centre is at
 * (x + 0.5, y + 0.5); mouth image pixels likewise. An affine placement maps
 * mouth image coordinates into the frame: x' = a0 u + a1 v + a2, y' = a3 u + a4 v + a5.
 */
#pragma once

#include <glib.h>

#include "th-outline.h"

G_BEGIN_DECLS

/* On the steps' entry points: on x86-64 each is compiled twice, for AVX2 and
 * for the baseline, with everything it calls in this file inlined, and the
 * loader picks the one for the CPU (an ifunc). Twice as wide vectors in the
 * loops the compiler vectorizes, the same arithmetic (AVX2 without FMA: the
 * results stay bit for bit the same). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__)
#define TH_PIXEL_STEP __attribute__ ((target_clones ("avx2", "default"), flatten))
#else
#define TH_PIXEL_STEP
#endif

/* One 8-bit component of a frame (a plane, or one byte of packed pixels). */
typedef struct {
  guint8 *data;        /* sample (0, 0) */
  gsize stride;        /* bytes from one row of samples to the next */
  guint pstride;       /* bytes from one sample to the next in a row */
  gint width, height;  /* samples */
  guint ws, hs;        /* log2 subsampling: sample (sx, sy) covers frame pixels
                        * [sx << ws, (sx + 1) << ws) x [sy << hs, (sy + 1) << hs) */
} ThPlane;

/* The sample of PLANE that covers frame pixel (X, Y). */
static inline guint8 *
th_plane_at (const ThPlane *plane, gint x, gint y)
{
  return plane->data + (gsize) (y >> plane->hs) * plane->stride
         + (gsize) (x >> plane->ws) * plane->pstride;
}

/* The warped mouth of one frame, frame pixels x0 .. x0+w-1, y0 .. y0+h-1,
 * row-major. Buffers grow as needed and are kept for the next frame. */
typedef struct {
  gint x0, y0, w, h;
  float *val;     /* 3 per pixel: the output's colour components, 0 .. 255 */
  float *alpha;   /* per pixel: the mask, 0 .. 1 */
  float *dist;    /* per pixel: distance to the mask's edge, frame pixels; < 0
                   * outside, G_MAXFLOAT deeper than the feather and its ring */
  float *corr;    /* 3 per pixel: scratch of the colour matching (membrane) */
  float *weight;  /* per pixel: scratch (where the membrane is known; detail) */
  gsize alloc;    /* pixels allocated */
  gint *ring;     /* the pixels of the mask within th_patch_ring_width
                   * (placed.feather) of its edge, row-major indices */
  guint n_ring, ring_alloc;
  gint *fit;      /* those of them with their 4-neighbours in the mask and in
                   * the frame (the detail fit's Laplacians reach them) */
  guint n_fit, fit_alloc;
  gint *deep;     /* per row: the run [deep[2j], deep[2j+1]) of pixels with
                   * dist > 2 that are not on the patch's border, -1 -1 where
                   * they are not one run */
  gsize deep_alloc;
  /* the arguments of the last th_patch_place and its result: the same
   * placement again keeps the box and mask as they are */
  struct {
    gboolean valid, result;
    float affine[6], feather;
    guint mw, mh;
    gint frame_w, frame_h, align;
    gboolean clipped;     /* outline holds the outline it was clipped by */
    ThOutline outline;
  } placed;
} ThPatch;

/* An empty patch (all zero), and freeing its buffers (it stays usable). */
void th_patch_init (ThPatch *patch);
void th_patch_clear (ThPatch *patch);

/* Sets the patch to the bounding box of the MW x MH mouth image placed by
 * AFFINE in a FRAME_W x FRAME_H frame, its edges on multiples of ALIGN (the
 * chroma subsampling, so that every chroma sample is wholly in or out), and
 * fills alpha and dist: the ellipse inscribed in the mouth image, its edge
 * softened by a smoothstep FEATHER frame pixels wide (0: a hard edge,
 * antialiased over one pixel). val is not touched. Returns FALSE when AFFINE is
 * singular or nothing of the mouth lies in the frame. The mask is computed once
 * per placement: called again with the same arguments it returns at once
 * (the other steps never change alpha or dist; whoever does, th_patch_init
 * first). */
gboolean th_patch_place (ThPatch *patch, const float affine[6], guint mw, guint mh,
                         gint frame_w, gint frame_h, float feather, gint align);

/* How far inside the face's outline the mask ends, frame pixels, on top of
 * the feather: the outline is the jaw's edge (its antialiased pixel, the reach
 * of the warp's kernel and of the detail fit's Laplacians: about 1.5 pixels),
 * and the feathered band shows both recordings, so it keeps a feather's width
 * from the edge too: the pasted recording's own jaw line (its head turned a
 * little otherwise) may lie that far inside the background's unseen. */
#define TH_PATCH_OUTLINE_MARGIN 1.5f

/* th_patch_place with the mask also ending inside the background's face
 * OUTLINE (th-outline.h; rows of the MW x MH mouth image, the placement's
 * coordinates): the distance to the edge is the lesser of the ellipse's and
 * the outline's (inset by TH_PATCH_OUTLINE_MARGIN + FEATHER), so alpha, the
 * ring and the deep runs all end inside the face and a row below the chin
 * (no face) is all outside. OUTLINE NULL or unknown: exactly th_patch_place;
 * unknown rows do not clip. The same placement with another outline is
 * computed again. */
gboolean th_patch_place_clipped (ThPatch *patch, const float affine[6], guint mw, guint mh,
                                 gint frame_w, gint frame_h, float feather, gint align,
                                 const ThOutline *outline);

/* The pixels of row J with alpha > 0 all lie in [*LO, *HI) (LO == HI: none);
 * the mask is an ellipse, so in a row they are one run (clipped by an outline
 * whose edge is steeper than the row, a few: the span still holds them all). */
static inline void
th_patch_row_span (const ThPatch *patch, gint j, gint *lo, gint *hi)
{
  const float *a = patch->alpha + (gsize) j * patch->w;
  gint l = 0, h = patch->w;

  while (l < h && a[l] <= 0.f)
    l++;
  while (h > l && a[h - 1] <= 0.f)
    h--;
  *lo = l;
  *hi = h;
}

/* The ring pixels of the last placement when FEATHER is its feather (the
 * steps measure on them), else NULL (scan dist). */
static inline const gint *
th_patch_ring (const ThPatch *patch, float feather, guint *n)
{
  if (!patch->placed.valid || !patch->placed.result || patch->placed.feather != feather)
    return NULL;
  *n = patch->n_ring;
  return patch->ring;
}

/* The fit's pixels (see ThPatch.fit) of the last placement when FEATHER is
 * its feather and the frame FRAME_W x FRAME_H its frame, else NULL. */
static inline const gint *
th_patch_fit (const ThPatch *patch, float feather, gint frame_w, gint frame_h, guint *n)
{
  if (!patch->placed.valid || !patch->placed.result || patch->placed.feather != feather
      || patch->placed.frame_w != frame_w || patch->placed.frame_h != frame_h)
    return NULL;
  *n = patch->n_fit;
  return patch->fit;
}

/* The width of the border ring the matching steps measure on: the pixels of
 * the mask within this distance of its edge, frame pixels. */
static inline float
th_patch_ring_width (float feather)
{
  return MAX (feather, 2.f) + 1.f;
}

G_END_DECLS
