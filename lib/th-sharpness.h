/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-sharpness.h: fine detail of the patch matched to the background's, and
 * the sharpness measure it is judged by.
 *
 * Every resampling between the recording and the output (the analysis'
 * normalization, the compositor's warp) loses some of the finest detail, and a
 * soft mouth in a sharp face gives an animation away. th_sharpness_match puts
 * back what was lost, measured where patch and background show the same kind
 * of thing: the skin of the border ring around the mouth. */
#pragma once

#include <glib.h>

#include "th-patch.h"

G_BEGIN_DECLS

/* The most th_sharpness_match amplifies the detail layer: at most 1 + this. */
#define TH_SHARPNESS_MAX_AMOUNT 1.5f

/* An unsharp mask on the patch's val (all three components alike), its amount
 * k chosen so that the energy of the 4-neighbour Laplacian of the luma (LUMA:
 * its weights of the three components, e.g. 1, 0, 0 for Y'CbCr or 0.299,
 * 0.587, 0.114 for RGB) over the border ring (th_patch_ring_width (FEATHER))
 * equals the background's there: val += k (val - blur (val)), blur the 1-2-1
 * binomial over the mask's pixels. The patch is never blurred (k >= 0) and k is
 * at most MAX_AMOUNT (sharpening beyond that only amplifies noise). A ring of
 * fewer than 8 measurable pixels, or a background no sharper than the patch,
 * leaves it unchanged. Uses patch->corr and patch->weight as scratch. Returns k.
 * Run it before th_color_match: the membrane makes the ring's edge equal to the
 * background, grain included, and the detail would then be matched short. */
float th_sharpness_match (ThPatch *patch, const ThPlane planes[3], float feather,
                          const float luma[3], float max_amount);

/* The variance of the 4-neighbour Laplacian of PLANE (a full-resolution
 * component, e.g. luma) over the samples where MASK (PLANE's width x height,
 * rows of MASK_STRIDE bytes; NULL: everywhere) is non-zero and that have all
 * four neighbours in the plane: the usual focus measure. *N (may be NULL) gets
 * the number of samples; 0 samples give 0. */
double th_laplacian_variance (const ThPlane *plane, const guint8 *mask, gsize mask_stride,
                              guint *n);

G_END_DECLS
