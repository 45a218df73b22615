/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-color.c: R'G'B' to the colour components of a video format. */
#include "th-color.h"

#include <string.h>

void
th_color_transform_identity (ThColorTransform *ct)
{
  memset (ct, 0, sizeof (*ct));
  ct->m[0][0] = ct->m[1][1] = ct->m[2][2] = 1.f;
}

void
th_color_transform_ycbcr (ThColorTransform *ct, double kr, double kb, const int offset[3],
                          const int scale[3])
{
  double kg = 1.0 - kr - kb;

  memset (ct, 0, sizeof (*ct));
  ct->m[0][0] = (float) (scale[0] * kr / 255.0);
  ct->m[0][1] = (float) (scale[0] * kg / 255.0);
  ct->m[0][2] = (float) (scale[0] * kb / 255.0);
  ct->m[1][0] = (float) (scale[1] * -kr / (2.0 * (1.0 - kb)) / 255.0);
  ct->m[1][1] = (float) (scale[1] * -kg / (2.0 * (1.0 - kb)) / 255.0);
  ct->m[1][2] = (float) (scale[1] * 0.5 / 255.0);
  ct->m[2][0] = (float) (scale[2] * 0.5 / 255.0);
  ct->m[2][1] = (float) (scale[2] * -kg / (2.0 * (1.0 - kr)) / 255.0);
  ct->m[2][2] = (float) (scale[2] * -kb / (2.0 * (1.0 - kr)) / 255.0);
  for (guint c = 0; c < 3; c++)
    ct->off[c] = (float) offset[c];
}
