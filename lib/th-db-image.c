/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-image.c: PNG-style row filters + zlib for database images. */
#include "th-db-image.h"

#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
#ifdef TH_HAVE_LIBDEFLATE
#include <libdeflate.h>
#endif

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

/* Paeth's predictor without branches (the bytes of a natural image take its
 * three outcomes unpredictably): p = a + b - c, so |p - a| = |b - c|,
 * |p - b| = |a - c|, |p - c| = |a + b - 2c|; ties to a, then b, as paeth (). */
static inline guint
paeth_select (guint a, guint b, guint c)
{
  int pa = abs ((int) b - (int) c), pb = abs ((int) a - (int) c);
  int pc = abs ((int) a + (int) b - 2 * (int) c);
  guint bc = pb <= pc ? b : c;
  return pa <= pb && pa <= pc ? a : bc;
}

#ifdef __SSE2__
static inline __m128i
load_pixel (const guint8 *p)
{
  /* (in registers: bytes stored to memory and read back as one word stall) */
  guint32 v = p[0] | (guint32) p[1] << 8 | (guint32) p[2] << 16;
  return _mm_unpacklo_epi8 (_mm_cvtsi32_si128 ((int) v), _mm_setzero_si128 ());
}

static inline __m128i
abs_i16 (__m128i x)
{
  return _mm_max_epi16 (x, _mm_sub_epi16 (_mm_setzero_si128 (), x));
}

/* Paeth's reconstruction of a whole row of 3-byte pixels (the row above
 * given), a pixel's three bytes in the 16-bit lanes of one vector (as libpng
 * does): the smallest of the three distances picks a, then b, then c, which
 * is paeth_select's order of ties. The first pixel has a = c = 0. */
static void
paeth_row_sse2 (const guint8 *src, guint8 *row, const guint8 *prev, gsize stride)
{
  __m128i a = _mm_setzero_si128 (), c = a;

  for (gsize i = 0; i < stride; i += BPP) {
    __m128i b = load_pixel (prev + i), x = load_pixel (src + i);
    __m128i pa = abs_i16 (_mm_sub_epi16 (b, c)), pb = abs_i16 (_mm_sub_epi16 (a, c));
    __m128i pc = abs_i16 (_mm_add_epi16 (_mm_sub_epi16 (a, c), _mm_sub_epi16 (b, c)));
    __m128i smallest = _mm_min_epi16 (pc, _mm_min_epi16 (pa, pb));
    __m128i is_a = _mm_cmpeq_epi16 (smallest, pa), is_b = _mm_cmpeq_epi16 (smallest, pb);
    __m128i bc = _mm_or_si128 (_mm_and_si128 (is_b, b), _mm_andnot_si128 (is_b, c));
    __m128i pred = _mm_or_si128 (_mm_and_si128 (is_a, a), _mm_andnot_si128 (is_a, bc));
    /* the sum modulo 256 */
    __m128i d = _mm_and_si128 (_mm_add_epi16 (x, pred), _mm_set1_epi16 (0xff));
    guint32 v = (guint32) _mm_cvtsi128_si32 (_mm_packus_epi16 (d, d));
    row[i] = (guint8) v;
    row[i + 1] = (guint8) (v >> 8);
    row[i + 2] = (guint8) (v >> 16);
    a = d;
    c = b;
  }
}
#endif

/* PNG's reconstruction of one row of STRIDE bytes: SRC filtered with TYPE
 * (0-4), PREV the row above (NULL for the first: zeros). The first pixel (no
 * left neighbour) apart, so that the loops test nothing per byte. */
static void
unfilter_row (int type, const guint8 *src, guint8 *row, const guint8 *prev, gsize stride)
{
  gsize first = MIN (stride, (gsize) BPP);

  switch (type) {
    case 0:
      memcpy (row, src, stride);
      return;
    case 1:
      memcpy (row, src, first);
      for (gsize i = BPP; i < stride; i++)
        row[i] = (guint8) (src[i] + row[i - BPP]);
      return;
    case 2:
      if (!prev) {
        memcpy (row, src, stride);
        return;
      }
      for (gsize i = 0; i < stride; i++)
        row[i] = (guint8) (src[i] + prev[i]);
      return;
    case 3:
      if (!prev) {
        memcpy (row, src, first);
        for (gsize i = BPP; i < stride; i++)
          row[i] = (guint8) (src[i] + row[i - BPP] / 2);
        return;
      }
      for (gsize i = 0; i < first; i++)
        row[i] = (guint8) (src[i] + prev[i] / 2);
      for (gsize i = BPP; i < stride; i++)
        row[i] = (guint8) (src[i] + ((guint) row[i - BPP] + prev[i]) / 2);
      return;
    case 4:
      if (!prev) {
        /* b = c = 0: the predictor is a (Sub) */
        memcpy (row, src, first);
        for (gsize i = BPP; i < stride; i++)
          row[i] = (guint8) (src[i] + row[i - BPP]);
        return;
      }
#ifdef __SSE2__
      if (stride % BPP == 0) {
        paeth_row_sse2 (src, row, prev, stride);
        return;
      }
#endif
      /* a = c = 0 for the first pixel: the predictor is b (Up) */
      for (gsize i = 0; i < first; i++)
        row[i] = (guint8) (src[i] + prev[i]);
      /* a pixel's three bytes at a time: three independent chains */
      {
        gsize i = BPP;
        for (; i + BPP <= stride; i += BPP)
          for (guint k = 0; k < BPP; k++)
            row[i + k] = (guint8) (src[i + k] + paeth_select (row[i + k - BPP], prev[i + k],
                                                              prev[i + k - BPP]));
        for (; i < stride; i++)
          row[i] = (guint8) (src[i] + paeth_select (row[i - BPP], prev[i], prev[i - BPP]));
      }
      return;
    default:
      g_assert_not_reached ();
  }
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
#ifdef TH_HAVE_LIBDEFLATE
  {
    /* libdeflate inflates a whole buffer about twice as fast as zlib (the
     * background frames of a speaker are decoded on every run of th-say) */
    struct libdeflate_decompressor *d = libdeflate_alloc_decompressor ();
    size_t in_done = 0, out_done = 0;
    enum libdeflate_result r = d ? libdeflate_zlib_decompress_ex (d, data, size, filtered,
                                                                filtered_len, &in_done,
                                                                &out_done)
                                 : LIBDEFLATE_INSUFFICIENT_SPACE;
    libdeflate_free_decompressor (d);
    if (!d || r != LIBDEFLATE_SUCCESS || out_done != filtered_len || in_done != size) {
      g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT,
                   "compressed image does not decode to %ux%u pixels (%s)", width, height,
                   !d ? "out of memory"
                   : r == LIBDEFLATE_BAD_DATA ? "invalid or truncated deflate data"
                   : r == LIBDEFLATE_SHORT_OUTPUT ? "too few rows"
                   : r == LIBDEFLATE_INSUFFICIENT_SPACE ? "too much data"
                   : r != LIBDEFLATE_SUCCESS ? "libdeflate error" : "bytes after the stream");
      return FALSE;
    }
  }
  (void) ret;
  (void) in_len;
  (void) out_len;
#else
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
#endif
  for (guint y = 0; y < height; y++) {
    const guint8 *src = filtered + y * (stride + 1);
    guint8 *row = rgb_out + y * stride;
    int type = src[0];
    if (type > 4) {
      g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT,
                   "compressed image row %u has filter type %d (0-4 allowed)", y, type);
      return FALSE;
    }
    unfilter_row (type, src + 1, row, y > 0 ? row - stride : NULL, stride);
  }
  return TRUE;
}
