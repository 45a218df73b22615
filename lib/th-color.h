/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-color.h: R'G'B' to the colour components of a video format. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* component c = m[c][0] R + m[c][1] G + m[c][2] B + off[c], R G B in 0 .. 255 */
typedef struct {
  float m[3][3];
  float off[3];
} ThColorTransform;

/* R G B themselves (RGB formats). */
void th_color_transform_identity (ThColorTransform *ct);
/* Y' Cb Cr of the matrix KR, KB (BT.601: 0.299, 0.114; BT.709: 0.2126, 0.0722),
 * component c = OFFSET[c] + SCALE[c] x (its value in 0 .. 1, or -0.5 .. 0.5):
 * limited range is offsets 16, 128, 128 and scales 219, 224, 224. */
void th_color_transform_ycbcr (ThColorTransform *ct, double kr, double kb, const int offset[3],
                               const int scale[3]);

static inline void
th_color_transform_apply (const ThColorTransform *ct, const float rgb[3], float out[3])
{
  for (guint c = 0; c < 3; c++)
    out[c] = ct->m[c][0] * rgb[0] + ct->m[c][1] * rgb[1] + ct->m[c][2] * rgb[2] + ct->off[c];
}

G_END_DECLS
