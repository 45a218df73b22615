/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-image.c: PNG-style row filters + zlib for database images. */
#include "th-db-image.h"

#include <stdlib.h>
#include <zlib.h>

#include "th-db.h"
#include "th-db-format.h"

#define BPP 3

guint32
th_db_crc32 (guint32 crc, const guint8 *data, gsize len)
{
  /* zlib takes uInt lengths */
  while (len > 0) {
    uInt chunk = len > (1u << 30) ? (1u << 30) : (uInt) len;
    crc = (guint32) crc32 (crc, data, chunk);
    data += chunk;
    len -= chunk;
  }
  return crc;
}

static inline guint8
paeth (guint8 a, guint8 b, guint8 c)
{
  int p = (int) a + b - c;
  int pa = abs (p - a), pb = abs (p - b), pc = abs (p - c);
  if (pa <= pb && pa <= pc)
    return a;
  return pb <= pc ? b : c;
}

/* Filters ROW (previous row PREV, NULL for the first) with TYPE into OUT. */
static void
filter_row (int type, const guint8 *row, const guint8 *prev, gsize n, guint8 *out)
{
  for (gsize i = 0; i < n; i++) {
    guint8 a = i >= BPP ? row[i - BPP] : 0;
    guint8 b = prev ? prev[i] : 0;
    guint8 c = prev && i >= BPP ? prev[i - BPP] : 0;
    guint8 pred = 0;
    switch (type) {
      case 1: pred = a; break;
      case 2: pred = b; break;
      case 3: pred = (guint8) (((guint) a + b) / 2); break;
      case 4: pred = paeth (a, b, c); break;
      default: break;
    }
    out[i] = (guint8) (row[i] - pred);
  }
}

static guint64
row_cost (const guint8 *f, gsize n)
{
  guint64 s = 0;
  for (gsize i = 0; i < n; i++)
    s += (guint) abs ((gint8) f[i]);
  return s;
}

GBytes *
th_db_image_compress (const guint8 *rgb, guint width, guint height, int level)
{
  gsize stride = (gsize) width * BPP, filtered_len = (gsize) height * (stride + 1);
  g_autofree guint8 *filtered = g_malloc (MAX (filtered_len, 1));
  g_autofree guint8 *trial = g_malloc (MAX (stride, 1));
  uLongf out_len;
  guint8 *out;
  int ret;

  g_return_val_if_fail (rgb != NULL && width > 0 && height > 0, NULL);

  for (guint y = 0; y < height; y++) {
    const guint8 *row = rgb + y * stride, *prev = y > 0 ? row - stride : NULL;
    guint8 *dst = filtered + y * (stride + 1);
    guint64 best = G_MAXUINT64;
    for (int type = 0; type <= 4; type++) {
      guint64 cost;
      filter_row (type, row, prev, stride, trial);
      cost = row_cost (trial, stride);
      if (cost < best) {
        best = cost;
        dst[0] = (guint8) type;
        memcpy (dst + 1, trial, stride);
      }
    }
  }
  out_len = compressBound (filtered_len);
  out = g_malloc (out_len);
  ret = compress2 (out, &out_len, filtered, filtered_len, level);
  g_assert (ret == Z_OK);
  return g_bytes_new_take (g_realloc (out, out_len), out_len);
}

gboolean
th_db_image_decode (const guint8 *data, gsize size, guint width, guint height,
                    guint8 *rgb_out, GError **error)
{
  gsize stride = (gsize) width * BPP, filtered_len = (gsize) height * (stride + 1);
  g_autofree guint8 *filtered = NULL;
  uLongf out_len = filtered_len;
  uLong in_len = size;
  int ret;

  g_return_val_if_fail (width > 0 && height > 0 && rgb_out != NULL, FALSE);

  if (size == 0 || size > G_MAXULONG) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT, "compressed image of %" G_GSIZE_FORMAT
                 " bytes", size);
    return FALSE;
  }
  filtered = g_malloc (filtered_len);
  ret = uncompress2 (filtered, &out_len, data, &in_len);
  if (ret != Z_OK || out_len != filtered_len || in_len != size) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT,
                 "compressed image does not decode to %ux%u pixels (%s)", width, height,
                 ret == Z_BUF_ERROR ? (out_len == filtered_len ? "too much data" : "stream ends early")
                 : ret == Z_DATA_ERROR ? "invalid deflate data"
                 : ret != Z_OK ? "zlib error"
                 : out_len != filtered_len ? "too few rows" : "bytes after the stream");
    return FALSE;
  }
  for (guint y = 0; y < height; y++) {
    const guint8 *src = filtered + y * (stride + 1);
    guint8 *row = rgb_out + y * stride;
    const guint8 *prev = y > 0 ? row - stride : NULL;
    int type = src[0];
    src++;
    switch (type) {
      case 0:
        memcpy (row, src, stride);
        break;
      case 1:
        for (gsize i = 0; i < stride; i++)
          row[i] = (guint8) (src[i] + (i >= BPP ? row[i - BPP] : 0));
        break;
      case 2:
        for (gsize i = 0; i < stride; i++)
          row[i] = (guint8) (src[i] + (prev ? prev[i] : 0));
        break;
      case 3:
        for (gsize i = 0; i < stride; i++) {
          guint a = i >= BPP ? row[i - BPP] : 0, b = prev ? prev[i] : 0;
          row[i] = (guint8) (src[i] + (a + b) / 2);
        }
        break;
      case 4:
        for (gsize i = 0; i < stride; i++) {
          guint8 a = i >= BPP ? row[i - BPP] : 0, b = prev ? prev[i] : 0;
          guint8 c = prev && i >= BPP ? prev[i - BPP] : 0;
          row[i] = (guint8) (src[i] + paeth (a, b, c));
        }
        break;
      default:
        g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT,
                     "compressed image row %u has filter type %d (0-4 allowed)", y, type);
        return FALSE;
    }
  }
  return TRUE;
}
