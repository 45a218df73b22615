/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of speakersrc: formats, ping-pong and restart looping, exact
 * timestamps, the placement meta, live mode with the test clock, bad input. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>
#include <unistd.h>

#include "th-db.h"
/* the struct only: the API type is registered by the plugin */
#include "../../plugins/gstthplacementmeta.h"

#define MW 16
#define MH 12

static GstThPlacementMeta *
placement_meta (GstBuffer *buf)
{
  GType api = g_type_from_name ("GstThPlacementMetaAPI");
  fail_unless (api != 0, "the plugin registers GstThPlacementMetaAPI");
  return (GstThPlacementMeta *) gst_buffer_get_meta (buf, api);
}

/* A database of two units and N_BG W x H background frames: frame i is one
 * colour (10 + 20 i, 200 - 10 i, 7 i) with placement (1, 0, i, 0, 1, 2 i). */
static char *
write_db (guint fps_n, guint fps_d, guint n_bg, guint w, guint h)
{
  const guint groups[1] = { 2 };
  g_autoptr (ThDbWriter) writer = th_db_writer_new (fps_n, fps_d, MW, MH, 1, groups);
  g_autofree guint8 *mouth = g_malloc0 (MW * MH * 3);
  g_autofree guint8 *bg = g_malloc ((gsize) w * h * 3);
  const float features[2] = { 0.5f, 0.25f }, geometry[TH_DB_N_GEOMETRY] = { 1, 2, 3, 4 };
  GError *error = NULL;
  char *path;
  guint seq;
  int fd;

  seq = th_db_writer_add_sequence (writer, "s0", FALSE);
  fail_unless (th_db_writer_add_unit (writer, seq, 0, TH_PH_AA, features, geometry, mouth, &error));
  fail_unless (th_db_writer_add_unit (writer, seq, 1, TH_PH_M, features, geometry, mouth, &error));
  for (guint i = 0; i < n_bg; i++) {
    const float placement[6] = { 1.f, 0.f, (float) i, 0.f, 1.f, 2.f * i };
    for (gsize k = 0; k < (gsize) w * h; k++) {
      bg[k * 3 + 0] = (guint8) (10 + 20 * i);
      bg[k * 3 + 1] = (guint8) (200 - 10 * i);
      bg[k * 3 + 2] = (guint8) (7 * i);
    }
    fail_unless (th_db_writer_add_background_frame (writer, w, h, bg, placement, &error));
  }
  fd = g_file_open_tmp ("speakersrc-XXXXXX.thdb", &path, NULL);
  fail_unless (fd >= 0);
  g_close (fd, NULL);
  fail_unless (th_db_writer_write (writer, path, &error), "%s", error ? error->message : "");
  return path;
}

static GstHarness *
new_src (const char *db, const char *props, const char *sink_caps)
{
  g_autofree char *desc = g_strdup_printf ("speakersrc database=\"%s\" %s", db, props ? props : "");
  GstHarness *h = gst_harness_new_parse (desc);
  if (sink_caps)
    gst_harness_set_sink_caps_str (h, sink_caps);
  return h;
}

/* Background index of the first pixel's red (10 + 20 i) in an RGB frame. */
static guint
frame_index_rgb (GstBuffer *buf)
{
  guint8 r;
  gst_buffer_extract (buf, 0, &r, 1);
  fail_unless ((r - 10) % 20 == 0, "unexpected red %u", r);
  return (r - 10) / 20;
}

GST_START_TEST (test_formats)
{
  static const char *formats[] = { "RGB", "BGR", "RGBA", "BGRA", "RGBx", "BGRx",
                                   "I420", "YV12", "NV12", "Y444" };
  g_autofree char *db = write_db (25, 1, 3, 64, 48);

  for (guint f = 0; f < G_N_ELEMENTS (formats); f++) {
    g_autofree char *caps_str = g_strdup_printf ("video/x-raw, format=%s", formats[f]);
    GstHarness *h = new_src (db, NULL, caps_str);
    GstVideoInfo info;
    GstVideoFrame frame;
    GstCaps *caps;
    GstBuffer *buf;

    gst_harness_play (h);
    buf = gst_harness_pull (h);
    fail_unless (buf != NULL);
    caps = gst_pad_get_current_caps (h->sinkpad);
    fail_unless (caps != NULL);
    fail_unless (gst_video_info_from_caps (&info, caps));
    fail_unless_equals_string (gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (&info)),
                               formats[f]);
    fail_unless_equals_int (GST_VIDEO_INFO_WIDTH (&info), 64);
    fail_unless_equals_int (GST_VIDEO_INFO_HEIGHT (&info), 48);
    fail_unless_equals_int (GST_VIDEO_INFO_FPS_N (&info), 25);
    fail_unless_equals_int (GST_VIDEO_INFO_FPS_D (&info), 1);
    /* the colour of frame 0, (10, 200, 0), in the middle of the frame */
    fail_unless (gst_video_frame_map (&frame, &info, buf, GST_MAP_READ));
    if (GST_VIDEO_INFO_IS_RGB (&info)) {
      const GstVideoFormatInfo *finfo = info.finfo;
      guint8 *p = (guint8 *) GST_VIDEO_FRAME_PLANE_DATA (&frame, 0)
                  + 24 * GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0)
                  + 32 * GST_VIDEO_FRAME_COMP_PSTRIDE (&frame, 0);
      fail_unless_equals_int (p[finfo->poffset[0]], 10);
      fail_unless_equals_int (p[finfo->poffset[1]], 200);
      fail_unless_equals_int (p[finfo->poffset[2]], 0);
      if (GST_VIDEO_INFO_HAS_ALPHA (&info))
        fail_unless_equals_int (p[finfo->poffset[3]], 255);
    } else {
      /* BT.601 limited range: Y = 16 + 219 (0.299 R + 0.587 G + 0.114 B) / 255 */
      guint8 y = ((guint8 *) GST_VIDEO_FRAME_COMP_DATA (&frame, 0))
                 [24 * GST_VIDEO_FRAME_COMP_STRIDE (&frame, 0) + 32];
      double expect = 16 + 219 * (0.299 * 10 + 0.587 * 200) / 255;
      fail_unless (fabs (y - expect) <= 2, "%s: Y %u, expected %.1f", formats[f], y, expect);
    }
    gst_video_frame_unmap (&frame);
    gst_caps_unref (caps);
    gst_buffer_unref (buf);
    gst_harness_teardown (h);
  }
  g_unlink (db);
}
GST_END_TEST;

static void
check_order (const char *props, const guint *expect, guint n)
{
  g_autofree char *db = write_db (25, 1, 4, 32, 24);
  GstHarness *h = new_src (db, props, "video/x-raw, format=RGB");

  gst_harness_play (h);
  for (guint i = 0; i < n; i++) {
    GstBuffer *buf = gst_harness_pull (h);
    GstThPlacementMeta *meta = placement_meta (buf);
    fail_unless_equals_int (frame_index_rgb (buf), expect[i]);
    fail_unless (meta != NULL);
    /* the placement of the stored frame shown */
    fail_unless_equals_float (meta->affine[2], (float) expect[i]);
    fail_unless_equals_float (meta->affine[5], 2.f * expect[i]);
    gst_buffer_unref (buf);
  }
  gst_harness_teardown (h);
  g_unlink (db);
}

GST_START_TEST (test_ping_pong)
{
  /* never a jump: each frame is a neighbour of the previous one */
  static const guint expect[] = { 0, 1, 2, 3, 2, 1, 0, 1, 2, 3, 2, 1, 0, 1 };
  check_order (NULL, expect, G_N_ELEMENTS (expect));
}
GST_END_TEST;

GST_START_TEST (test_restart)
{
  static const guint expect[] = { 0, 1, 2, 3, 0, 1, 2, 3, 0 };
  check_order ("loop-mode=restart", expect, G_N_ELEMENTS (expect));
}
GST_END_TEST;

GST_START_TEST (test_single_frame)
{
  static const guint expect[] = { 0, 0, 0 };
  g_autofree char *db = write_db (25, 1, 1, 8, 8);
  GstHarness *h = new_src (db, NULL, "video/x-raw, format=RGB");

  gst_harness_play (h);
  for (guint i = 0; i < G_N_ELEMENTS (expect); i++) {
    GstBuffer *buf = gst_harness_pull (h);
    fail_unless_equals_int (frame_index_rgb (buf), expect[i]);
    gst_buffer_unref (buf);
  }
  gst_harness_teardown (h);
  g_unlink (db);
}
GST_END_TEST;

/* NTSC rate: PTS from the frame counter, never accumulated durations. */
GST_START_TEST (test_timestamps_exact)
{
  g_autofree char *db = write_db (30000, 1001, 3, 8, 8);
  GstHarness *h = new_src (db, NULL, "video/x-raw, format=RGB");
  const guint n = 3000;

  gst_harness_play (h);
  for (guint i = 0; i < n; i++) {
    GstBuffer *buf = gst_harness_pull (h);
    GstClockTime pts = gst_util_uint64_scale (i, 1001 * GST_SECOND, 30000);
    GstClockTime next = gst_util_uint64_scale (i + 1, 1001 * GST_SECOND, 30000);
    GstThPlacementMeta *meta = placement_meta (buf);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), pts);
    fail_unless_equals_uint64 (GST_BUFFER_DURATION (buf), next - pts);
    fail_unless_equals_uint64 (GST_BUFFER_OFFSET (buf), i);
    fail_unless_equals_uint64 (GST_BUFFER_OFFSET_END (buf), i + 1);
    fail_unless (meta != NULL);
    fail_unless_equals_int (meta->mouth_width, MW);
    fail_unless_equals_int (meta->mouth_height, MH);
    gst_buffer_unref (buf);
  }
  /* 3000 frames of 1001/30000 s: exactly 100.1 s */
  fail_unless_equals_uint64 (gst_util_uint64_scale (n, 1001 * GST_SECOND, 30000),
                             100100 * GST_MSECOND);
  gst_harness_teardown (h);
  g_unlink (db);
}
GST_END_TEST;

/* The meta of a random database's frames is its stored placement; buffer copies
 * keep it. */
GST_START_TEST (test_meta_random_db)
{
  g_autofree char *db = NULL;
  int fd = g_file_open_tmp ("speakersrc-XXXXXX.thdb", &db, NULL);
  GError *error = NULL;
  ThDb *tdb;
  GstHarness *h;
  GstBuffer *buf, *copy;
  GstThPlacementMeta *meta;
  float placement[6];
  guint mw, mh;

  g_close (fd, NULL);
  fail_unless (th_db_write_random (db, 200, 5, &error));
  tdb = th_db_open (db, &error);
  fail_unless (tdb != NULL);
  th_db_background_placement (tdb, 0, placement);
  th_db_mouth_size (tdb, &mw, &mh);

  h = new_src (db, NULL, "video/x-raw, format=I420");
  gst_harness_play (h);
  buf = gst_harness_pull (h);
  meta = placement_meta (buf);
  fail_unless (meta != NULL);
  for (guint k = 0; k < 6; k++)
    fail_unless_equals_float (meta->affine[k], placement[k]);
  fail_unless_equals_int (meta->mouth_width, mw);
  fail_unless_equals_int (meta->mouth_height, mh);
  copy = gst_buffer_copy (buf);
  fail_unless (placement_meta (copy) != NULL);
  fail_unless_equals_float (placement_meta (copy)->affine[2], placement[2]);
  gst_buffer_unref (copy);
  gst_buffer_unref (buf);
  gst_harness_teardown (h);
  th_db_unref (tdb);
  g_unlink (db);
}
GST_END_TEST;

/* A scale (videoscale) scales the placement with the frame. */
GST_START_TEST (test_meta_survives_scale)
{
  g_autofree char *db = write_db (25, 1, 3, 32, 24);
  g_autofree char *desc = g_strdup_printf (
      "speakersrc database=\"%s\" ! videoscale ! capsfilter caps=video/x-raw,width=64,height=48", db);
  GstHarness *h = gst_harness_new_parse (desc);
  GstBuffer *buf;
  GstThPlacementMeta *meta;

  gst_harness_play (h);
  gst_buffer_unref (gst_harness_pull (h));
  buf = gst_harness_pull (h); /* frame 1: placement (1, 0, 1, 0, 1, 2) */
  meta = placement_meta (buf);
  fail_unless (meta != NULL);
  fail_unless_equals_float (meta->affine[0], 2.f);
  fail_unless_equals_float (meta->affine[2], 2.f);
  fail_unless_equals_float (meta->affine[4], 2.f);
  fail_unless_equals_float (meta->affine[5], 4.f);
  gst_buffer_unref (buf);
  gst_harness_teardown (h);
  g_unlink (db);
}
GST_END_TEST;

GST_START_TEST (test_live)
{
  g_autofree char *db = write_db (25, 1, 3, 16, 16);
  GstHarness *h = new_src (db, "is-live=true", "video/x-raw, format=RGB");
  GstClockTime min, max;
  gboolean live;
  GstQuery *q;

  gst_harness_use_testclock (h);
  gst_harness_play (h);
  for (guint i = 0; i < 5; i++) {
    GstBuffer *buf;
    /* the frame waits for the clock to reach its time */
    fail_unless (gst_harness_crank_single_clock_wait (h));
    buf = gst_harness_pull (h);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), i * 40 * GST_MSECOND);
    fail_unless (placement_meta (buf) != NULL);
    gst_buffer_unref (buf);
  }
  q = gst_query_new_latency ();
  fail_unless (gst_pad_peer_query (h->sinkpad, q));
  gst_query_parse_latency (q, &live, &min, &max);
  fail_unless (live);
  fail_unless_equals_uint64 (min, 40 * GST_MSECOND);
  gst_query_unref (q);
  gst_harness_teardown (h);
  g_unlink (db);
}
GST_END_TEST;

GST_START_TEST (test_seek)
{
  g_autofree char *db = write_db (25, 1, 4, 8, 8);
  g_autofree char *desc = g_strdup_printf ("speakersrc database=\"%s\"", db);
  GstHarness *h = gst_harness_new_parse (desc);
  GstBuffer *buf;
  GstEvent *seek;

  gst_harness_set_sink_caps_str (h, "video/x-raw, format=RGB");
  gst_harness_play (h);
  gst_buffer_unref (gst_harness_pull (h));
  seek = gst_event_new_seek (1.0, GST_FORMAT_TIME, GST_SEEK_FLAG_FLUSH, GST_SEEK_TYPE_SET,
                             GST_SECOND, GST_SEEK_TYPE_NONE, GST_CLOCK_TIME_NONE);
  fail_unless (gst_harness_push_upstream_event (h, seek));
  /* frames before the flush may still be queued: find frame 25 */
  do {
    buf = gst_harness_pull (h);
    if (GST_BUFFER_PTS (buf) == GST_SECOND)
      break;
    gst_buffer_unref (buf);
  } while (TRUE);
  fail_unless_equals_uint64 (GST_BUFFER_OFFSET (buf), 25);
  /* ping-pong over 4 frames: period 6, 25 % 6 = 1 */
  fail_unless_equals_int (frame_index_rgb (buf), 1);
  gst_buffer_unref (buf);
  gst_harness_teardown (h);
  g_unlink (db);
}
GST_END_TEST;

/* EXPECT in the error's message (what a user sees), or with IN_DEBUG in its debug text. */
static void
check_start_fails_full (const char *database, const char *expect_in_message, gboolean in_debug)
{
  GstElement *src = gst_element_factory_make ("speakersrc", NULL);
  GstBus *bus = gst_bus_new ();
  GstMessage *msg;
  GError *error = NULL;
  char *debug = NULL;

  fail_unless (src != NULL);
  gst_element_set_bus (src, bus);
  if (database)
    g_object_set (src, "database", database, NULL);
  fail_unless_equals_int (gst_element_set_state (src, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  fail_unless (msg != NULL, "an error message");
  gst_message_parse_error (msg, &error, &debug);
  fail_unless (strstr (error->message, expect_in_message) != NULL
               || (in_debug && debug && strstr (debug, expect_in_message) != NULL),
               "\"%s\" / \"%s\" lacks \"%s\"", error->message, debug, expect_in_message);
  g_error_free (error);
  g_free (debug);
  gst_message_unref (msg);
  gst_element_set_state (src, GST_STATE_NULL);
  gst_element_set_bus (src, NULL);
  gst_object_unref (bus);
  gst_object_unref (src);
}

static void
check_start_fails (const char *database, const char *expect_in_message)
{
  check_start_fails_full (database, expect_in_message, TRUE);
}

GST_START_TEST (test_bad_database)
{
  g_autofree char *garbage = NULL;
  int fd = g_file_open_tmp ("speakersrc-XXXXXX.thdb", &garbage, NULL);
  g_autofree char *empty = write_db (25, 1, 0, 8, 8);

  fail_unless (write (fd, "not a database", 14) == 14);
  g_close (fd, NULL);
  check_start_fails (NULL, "No database");
  check_start_fails ("/nonexistent/speaker.thdb", "speaker.thdb");
  check_start_fails (garbage, "Could not open");
  check_start_fails (empty, "no background frames");
  /* the reason is in the message itself, not only in the debug text */
  {
    g_autofree char *whole = write_db (25, 1, 2, 8, 8), *data = NULL;
    g_autofree char *want = NULL;
    gsize len;
    fail_unless (g_file_get_contents (whole, &data, &len, NULL));
    fail_unless (g_file_set_contents (whole, data, len / 2, NULL));
    want = g_strdup_printf ("Truncated: %" G_GSIZE_FORMAT " of %" G_GSIZE_FORMAT " bytes",
                            len / 2, len);
    check_start_fails_full (whole, want, FALSE);
    check_start_fails_full (garbage, "no “THDB” magic", FALSE);
    g_unlink (whole);
  }
  g_unlink (garbage);
  g_unlink (empty);
}
GST_END_TEST;

static Suite *
speakersrc_suite (void)
{
  Suite *s = suite_create ("speakersrc");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_formats);
  tcase_add_test (tc, test_ping_pong);
  tcase_add_test (tc, test_restart);
  tcase_add_test (tc, test_single_frame);
  tcase_add_test (tc, test_timestamps_exact);
  tcase_add_test (tc, test_meta_random_db);
  tcase_add_test (tc, test_meta_survives_scale);
  tcase_add_test (tc, test_live);
  tcase_add_test (tc, test_seek);
  tcase_add_test (tc, test_bad_database);
  return s;
}

GST_CHECK_MAIN (speakersrc);
