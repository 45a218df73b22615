/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mp4-opus.c: rewrites mp4mux 1.22's little-endian dOps fields big-endian. */
#include "th-mp4-opus.h"

#include <string.h>

static gboolean
plausible_rate (guint32 rate)
{
  return rate >= 8000 && rate <= 384000;
}

/* dOps at DATA (its payload, LEN bytes): Version, OutputChannelCount,
 * PreSkip (16), InputSampleRate (32), OutputGain (16), ChannelMappingFamily. */
static gboolean
fix_dops (guint8 *p, gsize len)
{
  guint32 rate_be, rate_le;
  guint16 pre_le, gain_le;

  if (len < 11 || p[0] != 0)
    return FALSE;
  rate_be = (guint32) p[4] << 24 | (guint32) p[5] << 16 | (guint32) p[6] << 8 | p[7];
  rate_le = (guint32) p[7] << 24 | (guint32) p[6] << 16 | (guint32) p[5] << 8 | p[4];
  if (plausible_rate (rate_be) || !plausible_rate (rate_le))
    return FALSE;             /* already right (a fixed mp4mux), or not ours to judge */
  pre_le = (guint16) (p[3] << 8 | p[2]);
  gain_le = (guint16) (p[9] << 8 | p[8]);
  p[2] = pre_le >> 8;  p[3] = pre_le & 0xff;
  p[4] = rate_le >> 24; p[5] = (rate_le >> 16) & 0xff; p[6] = (rate_le >> 8) & 0xff;
  p[7] = rate_le & 0xff;
  p[8] = gain_le >> 8; p[9] = gain_le & 0xff;
  return TRUE;
}

/* Walks the boxes in [P, END), descending into the containers on the way to the
 * sample descriptions: moov/trak/mdia/minf/stbl/stsd/Opus/dOps. */
static guint
walk (guint8 *p, guint8 *end, int depth)
{
  static const char *const containers[] = { "moov", "trak", "mdia", "minf", "stbl", NULL };
  guint fixed = 0;

  while (end - p >= 8 && depth < 16) {
    guint64 size = (guint64) p[0] << 24 | (guint64) p[1] << 16 | (guint64) p[2] << 8 | p[3];
    gsize header = 8;
    char type[5];

    memcpy (type, p + 4, 4);
    type[4] = '\0';
    if (size == 1) {
      if (end - p < 16)
        break;
      size = 0;
      for (int i = 0; i < 8; i++)
        size = size << 8 | p[8 + i];
      header = 16;
    } else if (size == 0) {
      size = end - p;
    }
    if (size < header || size > (guint64) (end - p))
      break;                  /* damaged: leave the rest alone */
    if (g_str_equal (type, "dOps")) {
      fixed += fix_dops (p + header, size - header);
    } else if (g_str_equal (type, "stsd")) {
      /* version/flags and an entry count before the sample entries */
      if (size >= header + 8)
        fixed += walk (p + header + 8, p + size, depth + 1);
    } else if (g_str_equal (type, "Opus")) {
      /* an audio sample entry: 28 bytes of fields before its boxes */
      if (size >= header + 28)
        fixed += walk (p + header + 28, p + size, depth + 1);
    } else {
      for (int i = 0; containers[i]; i++)
        if (g_str_equal (type, containers[i]))
          fixed += walk (p + header, p + size, depth + 1);
    }
    p += size;
  }
  return fixed;
}

guint
th_mp4_fix_opus (guint8 *data, gsize len)
{
  g_return_val_if_fail (data != NULL || len == 0, 0);
  return data ? walk (data, data + len, 0) : 0;
}
