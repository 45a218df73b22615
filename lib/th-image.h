/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-image.h: the little image handling the synthetic speaker's tools need:
 * PNG writing (libpng), a built-in 5x7 bitmap font, box scaling. BGRA, top-down. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_IMAGE_ERROR (th_image_error_quark ())
GQuark th_image_error_quark (void);

typedef enum {
  TH_IMAGE_ERROR_IO,
} ThImageError;

/* Writes a BGRA image (STRIDE bytes per row) as an RGB PNG. */
gboolean th_image_write_png (const char *path, const guint8 *bgra, guint width,
                             guint height, gsize stride, GError **error);

/* Draws TEXT (ASCII; letters, digits and a few signs, others as boxes) at X, Y
 * with each font pixel SCALE pixels wide, in RGB, clipped to the image. */
void th_image_draw_text (guint8 *bgra, guint width, guint height, gsize stride, int x,
                         int y, int scale, const char *text, guint32 rgb);

/* Box-filters SRC (sw x sh) down (or nearest up) into DST (dw x dh). */
void th_image_scale (const guint8 *src, guint sw, guint sh, gsize sstride, guint8 *dst,
                     guint dw, guint dh, gsize dstride);

G_END_DECLS
