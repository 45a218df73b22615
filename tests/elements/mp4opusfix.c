/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of mp4opusfix: the byte-swapped Opus header of mp4mux 1.22's
 * moov box rewritten big-endian, everything else passed as it is. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <string.h>

/* Appends a box header (size, type) at P; returns the position after it. */
static guint8 *
box (guint8 *p, guint32 size, const char *type)
{
  p[0] = size >> 24;
  p[1] = (size >> 16) & 0xff;
  p[2] = (size >> 8) & 0xff;
  p[3] = size & 0xff;
  memcpy (p + 4, type, 4);
  return p + 8;
}

/* A moov box down to one Opus sample entry whose dOps holds DOPS (11 bytes),
 * as TOP ("moov", or "mdat" for data that only looks like one). *DOPS_AT: where
 * the dOps payload lies. */
static GstBuffer *
moov_with (const char *top, const guint8 *dops, gsize *dops_at)
{
  const guint32 dops_size = 8 + 11, opus_size = 8 + 28 + dops_size, stsd_size = 8 + 8 + opus_size;
  const guint32 stbl = 8 + stsd_size, minf = 8 + stbl, mdia = 8 + minf, trak = 8 + mdia;
  const guint32 moov = 8 + trak;
  guint8 *data = g_malloc0 (moov), *p = data;

  p = box (p, moov, top);
  p = box (p, trak, "trak");
  p = box (p, mdia, "mdia");
  p = box (p, minf, "minf");
  p = box (p, stbl, "stbl");
  p = box (p, stsd_size, "stsd");
  p[7] = 1;                     /* version/flags 0, one entry */
  p = box (p + 8, opus_size, "Opus");
  p = box (p + 28, dops_size, "dOps");
  memcpy (p, dops, 11);
  *dops_at = p - data;
  return gst_buffer_new_wrapped (data, moov);
}

/* version 0, 1 channel, PreSkip 312, InputSampleRate 48000, OutputGain 0, family 0 */
static const guint8 dops_le[11] = { 0, 1, 0x38, 0x01, 0x80, 0xbb, 0x00, 0x00, 0, 0, 0 };
static const guint8 dops_be[11] = { 0, 1, 0x01, 0x38, 0x00, 0x00, 0xbb, 0x80, 0, 0, 0 };

static void
check_out (GstHarness *h, GstBuffer *in, gsize at, const guint8 *want)
{
  GstBuffer *out;
  guint8 got[11];

  fail_unless_equals_int (gst_harness_push (h, in), GST_FLOW_OK);
  out = gst_harness_pull (h);
  fail_unless (out != NULL);
  fail_unless_equals_int (gst_buffer_extract (out, at, got, sizeof (got)), sizeof (got));
  fail_unless (memcmp (got, want, sizeof (got)) == 0,
      "PreSkip %02x%02x, rate %02x%02x%02x%02x", got[2], got[3], got[4], got[5], got[6], got[7]);
  gst_buffer_unref (out);
}

GST_START_TEST (test_moov_fixed)
{
  GstHarness *h = gst_harness_new ("mp4opusfix");
  gsize at;
  GstBuffer *buf;

  gst_harness_set_src_caps_str (h, "video/quicktime, variant=(string)iso");
  /* mp4mux 1.22's little-endian fields: rewritten */
  buf = moov_with ("moov", dops_le, &at);
  check_out (h, buf, at, dops_be);
  /* right already: left alone */
  buf = moov_with ("moov", dops_be, &at);
  check_out (h, buf, at, dops_be);
  /* media data that happens to hold the same bytes: untouched */
  buf = moov_with ("mdat", dops_le, &at);
  check_out (h, buf, at, dops_le);
  /* a moov cut off inside the sample entry: no crash, nothing rewritten */
  buf = moov_with ("moov", dops_le, &at);
  gst_buffer_resize (buf, 0, at);
  fail_unless_equals_int (gst_harness_push (h, buf), GST_FLOW_OK);
  gst_buffer_unref (gst_harness_pull (h));
  gst_harness_teardown (h);
}
GST_END_TEST;

static Suite *
mp4opusfix_suite (void)
{
  Suite *s = suite_create ("mp4opusfix");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_moov_fixed);
  suite_add_tcase (s, tc);
  return s;
}

GST_CHECK_MAIN (mp4opusfix);
