/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-color-match.h: the patch matched to the background, so that no seam shows. */
#pragma once

#include <glib.h>

#include "th-patch.h"

G_BEGIN_DECLS

/* Bounds of the contrast gain of th_color_match. */
#define TH_COLOR_MATCH_MIN_GAIN (2.f / 3.f)
#define TH_COLOR_MATCH_MAX_GAIN 1.5f

/* Pull-push (Gortler et al., "The Lumigraph"): fills the 3-channel field D
 * (W x H, row-major) where WT < 1 from where it is known (WT >= 1), smoothly,
 * through a pyramid of 2x2 weighted means: a membrane that interpolates what is
 * known. Partly known samples (0 < WT < 1) are mixed with the interpolation.
 * Afterwards WT is 1 everywhere. Nothing known at all leaves D and WT as they are. */
void th_pull_push (float *d, float *wt, gint w, gint h);

/* One row's pixels LO .. HI - 1 of a 3-component field V: (V - MEAN) GAIN +
 * MEAN, plus ADD (the same layout; NULL: nothing): the contrast step of
 * th_color_match, vectorized. */
void th_color_gain_row (float *v, const float *add, gint lo, gint hi, const float gain[3],
                        const float mean[3]);

/* Matches the patch's val (th_warp_patch) to the background in PLANES (the
 * frame's three colour components, before blending), per component: first the
 * contrast, by the ratio of the standard deviations of background and patch
 * over the border ring (th_patch_ring_width (FEATHER) of the mask's edge;
 * bounded to the gains above), then the difference that remains on the mask's
 * edge (its outer 1.5 pixels), interpolated into the patch by pull-push and
 * added: this matches the means, the shading the mouth image lacks, and even a
 * background that changes along the edge. Fewer than 8 ring pixels: nothing
 * changes. */
void th_color_match (ThPatch *patch, const ThPlane planes[3], float feather);

G_END_DECLS
