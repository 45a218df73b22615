/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-png.h: PNG output and a tiny bitmap font for th-db (RGB24 images). */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* Writes a W x H RGB24 image (rows of 3 W bytes) as PNG. */
gboolean th_db_png_write (const char *path, const guint8 *rgb, guint width, guint height,
                          GError **error);

/* Draws TEXT (A-Z, a-z as capitals, 0-9, '_', '-', ' ') with a 3x5 pixel font,
 * SCALE pixels per font pixel, top-left at X, Y, clipped to the image. */
void th_db_draw_text (guint8 *rgb, guint width, guint height, int x, int y, guint scale,
                      const char *text, const guint8 color[3]);
/* Width in pixels of TEXT at SCALE. */
guint th_db_text_width (const char *text, guint scale);

G_END_DECLS
