/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of unitselect: negotiation, the frame grid, latency, gaps,
 * flushes, EOS, bad input. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <glib/gstdio.h>

#include "th-db.h"
#include "th-stream.h"
#include "th-timing.h"

#define UNITSELECT "unitselect database=random:2000:3 candidates=20"

static GstBuffer *
phoneme_buffer (const char *symbol, guint flags, GstClockTime start, GstClockTime duration)
{
  ThPhonemeRecord rec = { .flags = flags };
  GstBuffer *buf;

  g_strlcpy (rec.symbol, symbol, sizeof (rec.symbol));
  buf = gst_buffer_new_memdup (&rec, sizeof (rec));
  GST_BUFFER_PTS (buf) = start;
  GST_BUFFER_DURATION (buf) = duration;
  return buf;
}

static GstHarness *
new_harness (const char *description, const char *alphabet, const char *sink_caps)
{
  GstHarness *h = gst_harness_new_parse (description);
  g_autofree char *caps = g_strdup_printf ("%s, alphabet=%s", TH_PHONEMES_CAPS_NAME, alphabet);
  /* downstream first: the element negotiates when the phoneme caps arrive */
  if (sink_caps)
    gst_harness_set_sink_caps_str (h, sink_caps);
  gst_harness_set_src_caps_str (h, caps);
  return h;
}

static ThMouthUnitRecord
record_of (GstBuffer *buf)
{
  ThMouthUnitRecord r;
  fail_unless_equals_int (gst_buffer_get_size (buf), sizeof (r));
  gst_buffer_extract (buf, 0, &r, sizeof (r));
  return r;
}

/* Pulls every buffer, checking the frame grid; returns how many. */
static guint
pull_all_on_grid (GstHarness *h, gint fps_n, gint fps_d, guint64 first_frame)
{
  GstBuffer *buf;
  guint n = 0;

  while ((buf = gst_harness_try_pull (h))) {
    guint64 frame = first_frame + n;
    GstClockTime pts = gst_util_uint64_scale (frame, fps_d * GST_SECOND, fps_n);
    GstClockTime next = gst_util_uint64_scale (frame + 1, fps_d * GST_SECOND, fps_n);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), pts);
    fail_unless_equals_uint64 (GST_BUFFER_DURATION (buf), next - pts);
    fail_unless_equals_uint64 (GST_BUFFER_OFFSET (buf), frame);
    gst_buffer_unref (buf);
    n++;
  }
  return n;
}

GST_START_TEST (test_caps_default_and_negotiated)
{
  GstHarness *h = new_harness (UNITSELECT, "ipa", NULL);
  GstCaps *caps;
  GstStructure *s;
  gint n, d;

  gst_harness_push (h, phoneme_buffer ("a", 0, 0, 100 * GST_MSECOND));
  caps = gst_pad_get_current_caps (h->sinkpad);
  fail_unless (caps != NULL);
  s = gst_caps_get_structure (caps, 0);
  fail_unless (gst_structure_has_name (s, TH_MOUTH_UNITS_CAPS_NAME));
  fail_unless (gst_structure_get_fraction (s, "framerate", &n, &d));
  fail_unless_equals_int (n, 25);
  fail_unless_equals_int (d, 1);
  gst_caps_unref (caps);
  gst_harness_teardown (h);

  /* downstream asks for NTSC rate */
  h = new_harness (UNITSELECT, "ipa", TH_MOUTH_UNITS_CAPS_NAME ", framerate=30000/1001");
  gst_harness_push (h, phoneme_buffer ("a", 0, 0, 100 * GST_MSECOND));
  caps = gst_pad_get_current_caps (h->sinkpad);
  fail_unless (gst_structure_get_fraction (gst_caps_get_structure (caps, 0), "framerate", &n, &d));
  fail_unless_equals_int (n, 30000);
  fail_unless_equals_int (d, 1001);
  gst_caps_unref (caps);
  gst_harness_teardown (h);
}
GST_END_TEST;

/* Ten minutes of phonemes give exactly duration x rate frames, on the grid. */
static void
check_ten_minutes (gint fps_n, gint fps_d)
{
  static const char *const symbols[] = { "m", "a", "p", "i", "s", "u", "f", "o" };
  g_autofree char *sink_caps =
      g_strdup_printf ("%s, framerate=%d/%d", TH_MOUTH_UNITS_CAPS_NAME, fps_n, fps_d);
  GstHarness *h = new_harness (UNITSELECT " lookahead=4", "ipa", sink_caps);
  const GstClockTime total = 600 * GST_SECOND, step = 110 * GST_MSECOND;
  guint frames = 0;

  for (GstClockTime t = 0; t < total; t += step) {
    GstClockTime d = MIN (step, total - t);
    fail_unless_equals_int (gst_harness_push (h, phoneme_buffer (symbols[(t / step) % 8], 0, t, d)),
                            GST_FLOW_OK);
    frames += pull_all_on_grid (h, fps_n, fps_d, frames);
  }
  fail_unless (gst_harness_push_event (h, gst_event_new_eos ()));
  frames += pull_all_on_grid (h, fps_n, fps_d, frames);
  fail_unless_equals_int (frames, gst_util_uint64_scale_ceil (total, fps_n, fps_d * GST_SECOND));
  gst_harness_teardown (h);
}

GST_START_TEST (test_ten_minutes_exact)
{
  check_ten_minutes (25, 1);
  check_ten_minutes (30000, 1001);
}
GST_END_TEST;

GST_START_TEST (test_latency_query)
{
  GstHarness *h = new_harness (UNITSELECT " lookahead=6 n=2", "ipa", NULL);
  GstClockTime upstream = 30 * GST_MSECOND;

  gst_harness_set_upstream_latency (h, upstream);
  gst_harness_push (h, phoneme_buffer ("a", 0, 0, 100 * GST_MSECOND));
  /* (lookahead + n) frames of 40 ms and half a frame on top of upstream */
  fail_unless_equals_uint64 (gst_harness_query_latency (h), upstream + 8 * 40 * GST_MSECOND + 20 * GST_MSECOND);
  {
    GstElement *e = gst_harness_find_element (h, "unitselect");
    g_object_set (e, "lookahead", 0, NULL);
    gst_object_unref (e);
  }
  fail_unless_equals_uint64 (gst_harness_query_latency (h), upstream + 2 * 40 * GST_MSECOND + 20 * GST_MSECOND);
  /* the trajectory term's prediction reads 2 frames ahead, more than n = 1 */
  {
    GstElement *e = gst_harness_find_element (h, "unitselect");
    g_object_set (e, "n", 1, NULL);
    gst_object_unref (e);
  }
  fail_unless_equals_uint64 (gst_harness_query_latency (h), upstream + 1 * 40 * GST_MSECOND + 20 * GST_MSECOND);
  {
    GstElement *e = gst_harness_find_element (h, "unitselect");
    g_object_set (e, "wtraj", 2.f, NULL);
    gst_object_unref (e);
  }
  fail_unless_equals_uint64 (gst_harness_query_latency (h), upstream + 2 * 40 * GST_MSECOND + 20 * GST_MSECOND);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_latency_message)
{
  GstElement *e = gst_check_setup_element ("unitselect");
  GstBus *bus = gst_bus_new ();
  GstMessage *msg;

  gst_element_set_bus (e, bus);
  g_object_set (e, "lookahead", 3, NULL);
  msg = gst_bus_pop_filtered (bus, GST_MESSAGE_LATENCY);
  fail_unless (msg != NULL);
  gst_message_unref (msg);
  /* the same value again: no message */
  g_object_set (e, "lookahead", 3, NULL);
  fail_unless (gst_bus_pop_filtered (bus, GST_MESSAGE_LATENCY) == NULL);
  gst_element_set_bus (e, NULL);
  gst_object_unref (bus);
  gst_check_teardown_element (e);
}
GST_END_TEST;

GST_START_TEST (test_eos_mid_utterance)
{
  GstHarness *h = new_harness (UNITSELECT " lookahead=16", "ipa", NULL);
  guint frames;

  /* 1.0 s of speech with no pause after it, then EOS */
  for (int i = 0; i < 10; i++)
    gst_harness_push (h, phoneme_buffer (i % 2 ? "a" : "b", 0, i * 100 * GST_MSECOND,
                                         100 * GST_MSECOND));
  /* the lookahead holds frames back ... */
  frames = pull_all_on_grid (h, 25, 1, 0);
  fail_unless (frames < 25);
  /* ... and EOS releases them all, then passes */
  gst_harness_push_event (h, gst_event_new_eos ());
  frames += pull_all_on_grid (h, 25, 1, frames);
  fail_unless_equals_int (frames, 25);
  {
    GstEvent *ev = gst_harness_try_pull_event (h);
    fail_unless (ev != NULL);
    gst_event_unref (ev);
  }
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_gap_gives_rest_units)
{
  GstHarness *h = new_harness (UNITSELECT, "ipa", NULL);
  GstBuffer *buf;
  guint i = 0;

  gst_harness_push (h, phoneme_buffer ("a", 0, 0, 400 * GST_MSECOND));
  gst_harness_push_event (h, gst_event_new_gap (400 * GST_MSECOND, 600 * GST_MSECOND));
  gst_harness_push (h, phoneme_buffer ("m", 0, GST_SECOND, 200 * GST_MSECOND));
  gst_harness_push_event (h, gst_event_new_eos ());
  while ((buf = gst_harness_try_pull (h))) {
    ThMouthUnitRecord r = record_of (buf);
    gboolean rest = i >= 10 && i < 25;
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), i * 40 * GST_MSECOND);
    fail_unless_equals_int (!!(r.flags & TH_MOUTH_UNIT_REST), rest);
    fail_unless_equals_int (r.unit == TH_UNIT_REST, rest);
    /* the second utterance starts afresh */
    fail_unless_equals_int (!!(r.flags & TH_MOUTH_UNIT_UTTERANCE_START), i == 0 || i == 25);
    gst_buffer_unref (buf);
    i++;
  }
  fail_unless_equals_int (i, 30);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_flush_starts_fresh)
{
  GstHarness *h = new_harness (UNITSELECT " lookahead=10", "ipa", NULL);
  GstSegment segment;
  GstBuffer *buf;
  guint before, after = 0;

  for (int i = 0; i < 5; i++)
    gst_harness_push (h, phoneme_buffer ("a", 0, i * 100 * GST_MSECOND, 100 * GST_MSECOND));
  before = pull_all_on_grid (h, 25, 1, 0);
  fail_unless (before < 12);
  /* barge-in: the undecided frames are dropped, time goes on */
  gst_harness_push_event (h, gst_event_new_flush_start ());
  gst_harness_push_event (h, gst_event_new_flush_stop (FALSE));
  gst_segment_init (&segment, GST_FORMAT_TIME);
  gst_harness_push_event (h, gst_event_new_segment (&segment));
  gst_harness_push (h, phoneme_buffer ("i", 0, GST_SECOND, 200 * GST_MSECOND));
  gst_harness_push_event (h, gst_event_new_eos ());
  while ((buf = gst_harness_try_pull (h))) {
    ThMouthUnitRecord r = record_of (buf);
    fail_unless (GST_BUFFER_PTS (buf) >= GST_SECOND);
    if (after == 0) {
      fail_unless (r.flags & TH_MOUTH_UNIT_UTTERANCE_START);
    }
    gst_buffer_unref (buf);
    after++;
  }
  fail_unless_equals_int (after, 5);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_pauses_and_discont)
{
  GstHarness *h = new_harness (UNITSELECT, "arpabet", NULL);
  GstBuffer *buf;
  guint n;

  /* a pause inside the utterance is searched, not a rest */
  gst_harness_push (h, phoneme_buffer ("AA1", 0, 0, 200 * GST_MSECOND));
  gst_harness_push (h, phoneme_buffer ("sil", TH_SEGMENT_PAUSE, 200 * GST_MSECOND, 200 * GST_MSECOND));
  gst_harness_push (h, phoneme_buffer ("M", 0, 400 * GST_MSECOND, 200 * GST_MSECOND));
  /* then a jump back in time: a new utterance from there */
  buf = phoneme_buffer ("IY", 0, 0, 200 * GST_MSECOND);
  GST_BUFFER_FLAG_SET (buf, GST_BUFFER_FLAG_DISCONT);
  gst_harness_push (h, buf);
  gst_harness_push_event (h, gst_event_new_eos ());
  n = 0;
  while ((buf = gst_harness_try_pull (h))) {
    ThMouthUnitRecord r = record_of (buf);
    fail_if (r.flags & TH_MOUTH_UNIT_REST);
    if (n == 15) {
      fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), 0);
    }
    gst_buffer_unref (buf);
    n++;
  }
  fail_unless_equals_int (n, 15 + 5);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_unknown_phoneme_warns_and_goes_on)
{
  GstHarness *h = new_harness (UNITSELECT, "ipa", NULL);
  GstBus *bus = gst_bus_new ();
  GstMessage *msg;

  gst_element_set_bus (h->element, bus);
  gst_harness_push (h, phoneme_buffer ("☃", 0, 0, 200 * GST_MSECOND));
  gst_harness_push (h, phoneme_buffer ("☃", 0, 200 * GST_MSECOND, 200 * GST_MSECOND));
  gst_harness_push_event (h, gst_event_new_eos ());
  fail_unless_equals_int (pull_all_on_grid (h, 25, 1, 0), 10);
  msg = gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING);
  fail_unless (msg != NULL);
  gst_message_unref (msg);
  /* once per symbol */
  fail_unless (gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING) == NULL);
  gst_element_set_bus (h->element, NULL);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_malformed_buffer)
{
  GstHarness *h = new_harness (UNITSELECT, "ipa", NULL);
  GstBuffer *buf = gst_buffer_new_allocate (NULL, 5, NULL);

  GST_BUFFER_PTS (buf) = 0;
  fail_unless_equals_int (gst_harness_push (h, buf), GST_FLOW_ERROR);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_bad_database)
{
  static const char *const bad[] = { "/nonexistent/speaker.thdb", "random:5", "", NULL };

  for (int i = 0; i < 4; i++) {
    GstElement *e = gst_element_factory_make ("unitselect", NULL);
    GstBus *bus = gst_bus_new ();
    GstMessage *msg;
    GError *error = NULL;

    if (i < 3)
      g_object_set (e, "database", bad[i], NULL);
    gst_element_set_bus (e, bus);
    fail_unless_equals_int (gst_element_set_state (e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    fail_unless (msg != NULL);
    gst_message_parse_error (msg, &error, NULL);
    fail_unless (g_error_matches (error, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_READ));
    fail_unless (strstr (error->message, "speaker database") != NULL);
    g_error_free (error);
    gst_message_unref (msg);
    gst_element_set_state (e, GST_STATE_NULL);
    gst_element_set_bus (e, NULL);
    gst_object_unref (bus);
    gst_object_unref (e);
  }
}
GST_END_TEST;

GST_START_TEST (test_database_weights_are_defaults)
{
  g_autofree char *dir = g_dir_make_tmp ("unitselect-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "speaker.thdb", NULL);
  GError *error = NULL;
  ThCostParams trained;
  GstElement *e;
  float wtc, wcc, wtraj;

  fail_unless (th_db_write_random (path, 300, 5, &error));
  th_cost_params_init (&trained);
  trained.wtc = 3.5f;
  trained.wcc = 0.25f;
  trained.wtraj = 6.f;
  fail_unless (th_db_store_weights (path, &trained, &error));

  /* the stored weights replace the defaults ... */
  e = gst_element_factory_make ("unitselect", NULL);
  g_object_set (e, "database", path, NULL);
  fail_unless_equals_int (gst_element_set_state (e, GST_STATE_PAUSED), GST_STATE_CHANGE_SUCCESS);
  g_object_get (e, "wtc", &wtc, "wcc", &wcc, "wtraj", &wtraj, NULL);
  fail_unless_equals_float (wtc, 3.5f);
  fail_unless_equals_float (wcc, 0.25f);
  fail_unless_equals_float (wtraj, 6.f);
  gst_element_set_state (e, GST_STATE_NULL);
  gst_object_unref (e);

  /* ... but not what the application set */
  e = gst_element_factory_make ("unitselect", NULL);
  g_object_set (e, "database", path, "wtc", 7.f, NULL);
  fail_unless_equals_int (gst_element_set_state (e, GST_STATE_PAUSED), GST_STATE_CHANGE_SUCCESS);
  g_object_get (e, "wtc", &wtc, "wcc", &wcc, NULL);
  fail_unless_equals_float (wtc, 7.f);
  fail_unless_equals_float (wcc, 0.25f);
  gst_element_set_state (e, GST_STATE_NULL);
  gst_object_unref (e);
  g_unlink (path);
  g_rmdir (dir);
}
GST_END_TEST;

GST_START_TEST (test_database_of_another_rate)
{
  g_autofree char *dir = g_dir_make_tmp ("unitselect-XXXXXX", NULL);
  g_autofree char *path = g_build_filename (dir, "speaker.thdb", NULL);
  g_autofree char *desc = NULL;
  GError *error = NULL;
  GstElement *pipeline;
  GstBus *bus;
  GstMessage *msg;

  /* a 25 fps database, and caps after unitselect that want 30 fps */
  fail_unless (th_db_write_random (path, 300, 5, &error));
  desc = g_strdup_printf ("phonemesrc text=\"Hello\" name=s s.phonemes ! unitselect database=\"%s\" ! "
                          TH_MOUTH_UNITS_CAPS_NAME ",framerate=30/1 ! fakesink s.audio ! fakesink",
                          path);
  pipeline = gst_parse_launch (desc, &error);
  fail_unless (pipeline != NULL, "%s", error ? error->message : "");
  bus = gst_element_get_bus (pipeline);
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  msg = gst_bus_timed_pop_filtered (bus, 20 * GST_SECOND, GST_MESSAGE_ERROR | GST_MESSAGE_EOS);
  fail_unless (msg != NULL && GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR);
  gst_message_parse_error (msg, &error, NULL);
  fail_unless (strstr (error->message, "recorded at 25/1 fps") != NULL, "%s", error->message);
  g_error_free (error);
  gst_message_unref (msg);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
  g_unlink (path);
  g_rmdir (dir);
}
GST_END_TEST;

static Suite *
unitselect_suite (void)
{
  Suite *s = suite_create ("unitselect");
  TCase *tc = tcase_create ("general");

  tcase_set_timeout (tc, 300);
  tcase_add_test (tc, test_caps_default_and_negotiated);
  tcase_add_test (tc, test_ten_minutes_exact);
  tcase_add_test (tc, test_latency_query);
  tcase_add_test (tc, test_latency_message);
  tcase_add_test (tc, test_eos_mid_utterance);
  tcase_add_test (tc, test_gap_gives_rest_units);
  tcase_add_test (tc, test_flush_starts_fresh);
  tcase_add_test (tc, test_pauses_and_discont);
  tcase_add_test (tc, test_unknown_phoneme_warns_and_goes_on);
  tcase_add_test (tc, test_malformed_buffer);
  tcase_add_test (tc, test_bad_database);
  tcase_add_test (tc, test_database_weights_are_defaults);
  tcase_add_test (tc, test_database_of_another_rate);
  suite_add_tcase (s, tc);
  return s;
}

GST_CHECK_MAIN (unitselect);
