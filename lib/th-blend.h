/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-blend.h: the patch blended into the frame's planes. */
#pragma once

#include <glib.h>

#include "th-patch.h"

G_BEGIN_DECLS

/* Blends the patch's val into PLANES (three colour components) under its
 * mask: out = bg + alpha (val - bg), rounded and clamped to 0 .. 255. A
 * subsampled component gets, per sample, the mean mask and the mean
 * premultiplied patch value of the frame pixels it covers (so a chroma sample
 * half inside the mouth is half the mouth's colour). */
void th_blend_patch (const ThPatch *patch, const ThPlane planes[3]);

/* The mask as an alpha plane: 0 everywhere, the patch's alpha x 255 on it
 * (PATCH NULL: all transparent). ALPHA must be a full-resolution plane. */
void th_blend_write_alpha (const ThPatch *patch, const ThPlane *alpha);

/* A = (1 - W) A + W B over N bytes (8-bit images of the same size), rounded. */
void th_blend_mix_images (guint8 *a, const guint8 *b, gsize n, float w);

G_END_DECLS
