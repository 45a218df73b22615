/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-png.c: PNG output (libpng's simplified API) and a 3x5 bitmap font. */
#include "th-db-png.h"

#include "th-atomic-file.h"

#include <png.h>
#include <string.h>

gboolean
th_db_png_write (const char *path, const guint8 *rgb, guint width, guint height, GError **error)
{
  png_image image = { 0 };
  png_alloc_size_t size = 0;
  g_autofree guint8 *png = NULL;

  image.version = PNG_IMAGE_VERSION;
  image.width = width;
  image.height = height;
  image.format = PNG_FORMAT_RGB;
  /* encoded in memory, then written atomically: an interrupted run leaves no half PNG */
  if (png_image_write_get_memory_size (image, size, 0, rgb, (png_int_32) width * 3, NULL))
    png = g_malloc (size);
  if (png == NULL ||
      !png_image_write_to_memory (&image, png, &size, 0, rgb, (png_int_32) width * 3, NULL)) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_FAILED, "Cannot write “%s”: %s", path,
                 image.message);
    png_image_free (&image);
    return FALSE;
  }
  return th_atomic_file_set_contents (path, png, (gssize) size, error);
}

/* rows top to bottom, 3 pixels each */
static const char *
glyph (char c)
{
  static const char *const letters[26] = {
    "010101111101101", "110101110101110", "011100100100011", "110101101101110",
    "111100110100111", "111100110100100", "011100101101011", "101101111101101",
    "111010010010111", "001001001101010", "101101110101101", "100100100100111",
    "101111111101101", "110101101101101", "010101101101010", "110101110100100",
    "010101101110011", "110101110101101", "011100010001110", "111010010010010",
    "101101101101111", "101101101101010", "101101111111101", "101101010101101",
    "101101010010010", "111001010100111",
  };
  static const char *const digits[10] = {
    "111101101101111", "010110010010111", "110001010100111", "110001010001110",
    "101101111001001", "111100110001110", "011100111101111", "111001010010010",
    "111101111101111", "111101111001110",
  };
  if (c >= 'a' && c <= 'z')
    c = (char) (c - 'a' + 'A');
  if (c >= 'A' && c <= 'Z')
    return letters[c - 'A'];
  if (c >= '0' && c <= '9')
    return digits[c - '0'];
  if (c == '_')
    return "000000000000111";
  if (c == '-')
    return "000000111000000";
  return "000000000000000";
}

guint
th_db_text_width (const char *text, guint scale)
{
  gsize n = strlen (text);
  return n ? (guint) (n * 4 - 1) * scale : 0;
}

void
th_db_draw_text (guint8 *rgb, guint width, guint height, int x, int y, guint scale,
                 const char *text, const guint8 color[3])
{
  for (const char *c = text; *c; c++, x += 4 * scale) {
    const char *g = glyph (*c);
    for (int row = 0; row < 5; row++)
      for (int col = 0; col < 3; col++) {
        if (g[row * 3 + col] != '1')
          continue;
        for (guint dy = 0; dy < scale; dy++)
          for (guint dx = 0; dx < scale; dx++) {
            int px = x + col * (int) scale + (int) dx, py = y + row * (int) scale + (int) dy;
            if (px >= 0 && py >= 0 && (guint) px < width && (guint) py < height)
              memcpy (rgb + ((gsize) py * width + px) * 3, color, 3);
          }
      }
  }
}
