/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-warp.h: the mouth image resampled into the patch, in one step.
 *
 * Each patch pixel's centre is mapped back into the mouth image through the
 * inverse of the placement and the image is sampled there with a separable
 * interpolation kernel (edge pixels repeated beyond the image). Interpolating
 * kernels reproduce the image exactly where a pixel centre lands on a mouth
 * pixel centre, so a 1:1 placement at a whole-pixel offset is an exact copy.
 * When the placement shrinks the image the kernel is widened by the shrink
 * factor (at most 8), so that it also low-pass filters (no aliasing). */
#pragma once

#include <glib.h>

#include "th-color.h"
#include "th-patch.h"

G_BEGIN_DECLS

typedef enum {
  TH_WARP_BILINEAR,  /* triangle, 2 taps: soft (a half-pixel shift halves fine detail) */
  TH_WARP_BICUBIC,   /* Catmull-Rom (Keys a = -0.5), 4 taps */
  TH_WARP_LANCZOS3,  /* windowed sinc, 6 taps: the sharpest */
} ThWarpKernel;

/* "bilinear", "bicubic", "lanczos3" */
const char *th_warp_kernel_name (ThWarpKernel kernel);

/* The kernel's value at X source pixels from the sample point (unnormalized;
 * 1 at 0, 0 at the other whole numbers). */
float th_warp_kernel_weight (ThWarpKernel kernel, float x);

/* Fills patch->val where patch->alpha > 0 (th_patch_place first): the MW x MH
 * RGB24 image RGB (rows of 3 MW bytes) sampled at the patch's pixel centres
 * mapped back through AFFINE (mouth image -> frame) with KERNEL, converted into
 * the output's colour components by CT. Values may overshoot 0 .. 255 slightly
 * (the kernels' negative lobes); the blend clamps. FALSE when AFFINE is singular. */
gboolean th_warp_patch (ThPatch *patch, const guint8 *rgb, guint mw, guint mh,
                        const float affine[6], ThWarpKernel kernel, const ThColorTransform *ct);

G_END_DECLS
