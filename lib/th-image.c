/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-image.c: PNG output, bitmap text and scaling for contact sheets. */
#include "th-image.h"

#include "th-atomic-file.h"

#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <string.h>

G_DEFINE_QUARK (th-image-error-quark, th_image_error)

/* 5x7 glyphs, one byte per row, bit 4 = leftmost pixel. */
typedef struct {
  char c;
  guint8 rows[7];
} Glyph;

static const Glyph font[] = {
  { 'A', { 0x0e, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11 } }, { 'B', { 0x1e, 0x11, 0x11, 0x1e, 0x11, 0x11, 0x1e } },
  { 'C', { 0x0e, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0e } }, { 'D', { 0x1e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1e } },
  { 'E', { 0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x1f } }, { 'F', { 0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x10 } },
  { 'G', { 0x0e, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0f } }, { 'H', { 0x11, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11 } },
  { 'I', { 0x0e, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e } }, { 'J', { 0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0c } },
  { 'K', { 0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11 } }, { 'L', { 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1f } },
  { 'M', { 0x11, 0x1b, 0x15, 0x15, 0x11, 0x11, 0x11 } }, { 'N', { 0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11 } },
  { 'O', { 0x0e, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e } }, { 'P', { 0x1e, 0x11, 0x11, 0x1e, 0x10, 0x10, 0x10 } },
  { 'Q', { 0x0e, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0d } }, { 'R', { 0x1e, 0x11, 0x11, 0x1e, 0x14, 0x12, 0x11 } },
  { 'S', { 0x0f, 0x10, 0x10, 0x0e, 0x01, 0x01, 0x1e } }, { 'T', { 0x1f, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04 } },
  { 'U', { 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0e } }, { 'V', { 0x11, 0x11, 0x11, 0x11, 0x11, 0x0a, 0x04 } },
  { 'W', { 0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a } }, { 'X', { 0x11, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x11 } },
  { 'Y', { 0x11, 0x11, 0x0a, 0x04, 0x04, 0x04, 0x04 } }, { 'Z', { 0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f } },
  { '0', { 0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e } }, { '1', { 0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e } },
  { '2', { 0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f } }, { '3', { 0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e } },
  { '4', { 0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02 } }, { '5', { 0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e } },
  { '6', { 0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e } }, { '7', { 0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08 } },
  { '8', { 0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e } }, { '9', { 0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c } },
  { '.', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c } }, { ':', { 0x00, 0x0c, 0x0c, 0x00, 0x0c, 0x0c, 0x00 } },
  { '-', { 0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00 } }, { '_', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f } },
  { '/', { 0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10 } }, { '=', { 0x00, 0x00, 0x1f, 0x00, 0x1f, 0x00, 0x00 } },
  { ' ', { 0, 0, 0, 0, 0, 0, 0 } },
};

static const guint8 *
glyph (char c)
{
  static const guint8 unknown[7] = { 0x1f, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1f };
  c = g_ascii_toupper (c);
  for (guint i = 0; i < G_N_ELEMENTS (font); i++)
    if (font[i].c == c)
      return font[i].rows;
  return unknown;
}

void
th_image_draw_text (guint8 *bgra, guint width, guint height, gsize stride, int x, int y,
                    int scale, const char *text, guint32 rgb)
{
  g_return_if_fail (bgra != NULL && text != NULL && scale > 0);

  for (const char *p = text; *p; p++, x += 6 * scale) {
    const guint8 *rows = glyph (*p);
    for (int gy = 0; gy < 7 * scale; gy++)
      for (int gx = 0; gx < 5 * scale; gx++) {
        int px = x + gx, py = y + gy;
        guint8 *o;
        if (!(rows[gy / scale] & (0x10 >> (gx / scale))))
          continue;
        if (px < 0 || py < 0 || px >= (int) width || py >= (int) height)
          continue;
        o = bgra + py * stride + px * 4;
        o[0] = rgb & 0xff;
        o[1] = (rgb >> 8) & 0xff;
        o[2] = (rgb >> 16) & 0xff;
        o[3] = 255;
      }
  }
}

void
th_image_scale (const guint8 *src, guint sw, guint sh, gsize sstride, guint8 *dst, guint dw,
                guint dh, gsize dstride)
{
  for (guint y = 0; y < dh; y++)
    for (guint x = 0; x < dw; x++) {
      guint x0 = x * sw / dw, x1 = MAX ((x + 1) * sw / dw, x0 + 1);
      guint y0 = y * sh / dh, y1 = MAX ((y + 1) * sh / dh, y0 + 1);
      guint sum[4] = { 0 }, n = 0;
      for (guint yy = y0; yy < y1 && yy < sh; yy++)
        for (guint xx = x0; xx < x1 && xx < sw; xx++, n++)
          for (int k = 0; k < 4; k++)
            sum[k] += src[yy * sstride + xx * 4 + k];
      for (int k = 0; k < 4; k++)
        dst[y * dstride + x * 4 + k] = n ? sum[k] / n : 0;
    }
}

gboolean
th_image_write_png (const char *path, const guint8 *bgra, guint width, guint height,
                    gsize stride, GError **error)
{
  FILE *volatile f;  /* volatile: read after libpng longjmps */
  ThAtomicFile *volatile file; /* written under a temporary name, renamed when whole */
  png_structp png;
  png_infop info;
  g_autofree guint8 *row = g_malloc ((gsize) width * 3);
  g_autoptr (GError) local = NULL;

  g_return_val_if_fail (path != NULL && bgra != NULL, FALSE);

  file = th_atomic_file_new (path, &local);
  f = file ? fopen (th_atomic_file_get_tmp_path (file), "wb") : NULL;
  if (f == NULL) {
    g_set_error (error, TH_IMAGE_ERROR, TH_IMAGE_ERROR_IO, "cannot write %s: %s", path,
                 local ? local->message : g_strerror (errno));
    th_atomic_file_abort (file);
    return FALSE;
  }
  png = png_create_write_struct (PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
  info = png ? png_create_info_struct (png) : NULL;
  if (info == NULL || setjmp (png_jmpbuf (png))) {
    png_destroy_write_struct (&png, info ? &info : NULL);
    fclose (f);
    th_atomic_file_abort (file);
    g_set_error (error, TH_IMAGE_ERROR, TH_IMAGE_ERROR_IO, "libpng failed writing %s", path);
    return FALSE;
  }
  png_init_io (png, f);
  png_set_IHDR (png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info (png, info);
  for (guint y = 0; y < height; y++) {
    const guint8 *s = bgra + y * stride;
    for (guint x = 0; x < width; x++) {
      row[3 * x] = s[4 * x + 2];
      row[3 * x + 1] = s[4 * x + 1];
      row[3 * x + 2] = s[4 * x];
    }
    png_write_row (png, row);
  }
  png_write_end (png, NULL);
  png_destroy_write_struct (&png, &info);
  if (fclose (f) != 0) {
    g_set_error (error, TH_IMAGE_ERROR, TH_IMAGE_ERROR_IO, "cannot write %s: %s", path,
                 g_strerror (errno));
    th_atomic_file_abort (file);
    return FALSE;
  }
  if (!th_atomic_file_commit (file, &local)) {
    g_set_error (error, TH_IMAGE_ERROR, TH_IMAGE_ERROR_IO, "%s", local->message);
    return FALSE;
  }
  return TRUE;
}
