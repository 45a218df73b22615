/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of avsync: ending together on the frame grid, starting
 * together when a live video starts off the audio's start, gaps filled, fade
 * after a flush, the measured offset. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#define AUDIO_CAPS "audio/x-raw, format=S16LE, layout=interleaved, rate=22050, channels=1"
#define VIDEO_CAPS "video/x-raw, format=RGB, width=8, height=8, framerate=25/1"

typedef struct {
  GstHarness *a, *v;   /* a drives asink -> asrc, v drives vsink -> vsrc */
  GstElement *e;
} Fixture;

static void
fixture_init (Fixture *f)
{
  f->e = gst_element_factory_make ("avsync", NULL);
  f->a = gst_harness_new_with_element (f->e, "asink", "asrc");
  f->v = gst_harness_new_with_element (f->e, "vsink", "vsrc");
  gst_harness_set_src_caps_str (f->a, AUDIO_CAPS);
  gst_harness_set_src_caps_str (f->v, VIDEO_CAPS);
}

static void
fixture_clear (Fixture *f)
{
  gst_harness_teardown (f->a);
  gst_harness_teardown (f->v);
  gst_object_unref (f->e);
}

static GstBuffer *
audio_buffer (guint64 first_sample, guint n, gint16 value)
{
  GstBuffer *buf = gst_buffer_new_allocate (NULL, n * 2, NULL);
  GstMapInfo map;
  gst_buffer_map (buf, &map, GST_MAP_WRITE);
  for (guint i = 0; i < n; i++)
    ((gint16 *) map.data)[i] = value;
  gst_buffer_unmap (buf, &map);
  GST_BUFFER_PTS (buf) = gst_util_uint64_scale (first_sample, GST_SECOND, 22050);
  GST_BUFFER_DURATION (buf) = gst_util_uint64_scale (first_sample + n, GST_SECOND, 22050)
                              - GST_BUFFER_PTS (buf);
  return buf;
}

static GstBuffer *
video_buffer_at (guint frame, GstClockTime first)
{
  GstBuffer *buf = gst_buffer_new_allocate (NULL, 8 * 8 * 3, NULL);
  gst_buffer_memset (buf, 0, frame & 0xff, 8 * 8 * 3);
  GST_BUFFER_PTS (buf) = first + frame * 40 * GST_MSECOND;
  GST_BUFFER_DURATION (buf) = 40 * GST_MSECOND;
  return buf;
}

static GstBuffer *
video_buffer (guint frame)
{
  return video_buffer_at (frame, 0);
}

/* Pulls everything that came out of H, checking continuity: returns its end,
 * *START its start, *N the number of buffers. */
static GstClockTime
drain_span (GstHarness *h, GstClockTime *start, guint *n)
{
  GstClockTime end = GST_CLOCK_TIME_NONE;
  GstBuffer *buf;

  *start = GST_CLOCK_TIME_NONE;
  *n = 0;
  while ((buf = gst_harness_try_pull (h))) {
    if (GST_CLOCK_TIME_IS_VALID (end))
      fail_unless (GST_BUFFER_PTS (buf) <= end + GST_USECOND && GST_BUFFER_PTS (buf) + GST_USECOND >= end,
                   "hole or overlap at %" GST_TIME_FORMAT, GST_TIME_ARGS (GST_BUFFER_PTS (buf)));
    else
      *start = GST_BUFFER_PTS (buf);
    end = GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf);
    (*n)++;
    gst_buffer_unref (buf);
  }
  return end;
}

static GstClockTime
drain_end (GstHarness *h)
{
  GstClockTime start;
  guint n;
  return drain_span (h, &start, &n);
}

/* Live audio: 40 ms buffers from sample FROM up to sample END, as phonemesrc. */
static void
push_live_audio (GstHarness *h, guint64 from, guint64 end)
{
  for (guint64 s = from; s < end; s += 882)
    fail_unless_equals_int (gst_harness_push (h, audio_buffer (s, MIN (882, end - s), 1000)),
                            GST_FLOW_OK);
}

static gboolean
got_eos (GstHarness *h)
{
  GstEvent *ev;
  gboolean eos = FALSE;
  while ((ev = gst_harness_try_pull_event (h))) {
    eos |= GST_EVENT_TYPE (ev) == GST_EVENT_EOS;
    gst_event_unref (ev);
  }
  return eos;
}

GST_START_TEST (test_short_audio_padded)
{
  Fixture f;
  GstClockTime aend, vend;

  fixture_init (&f);
  /* 0.5 s of audio, 30 frames (1.2 s) of video */
  fail_unless_equals_int (gst_harness_push (f.a, audio_buffer (0, 11025, 1000)), GST_FLOW_OK);
  for (guint i = 0; i < 30; i++)
    fail_unless_equals_int (gst_harness_push (f.v, video_buffer (i)), GST_FLOW_OK);
  gst_harness_push_event (f.a, gst_event_new_eos ());
  /* the first EOS waits for the other stream */
  fail_if (got_eos (f.a));
  gst_harness_push_event (f.v, gst_event_new_eos ());
  fail_unless (got_eos (f.a));
  fail_unless (got_eos (f.v));
  aend = drain_end (f.a);
  vend = drain_end (f.v);
  fail_unless_equals_uint64 (vend, 1200 * GST_MSECOND);
  /* audio now ends with the video, within one sample */
  fail_unless (aend + GST_SECOND / 22050 >= vend && aend <= vend + GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

GST_START_TEST (test_short_video_padded_to_grid)
{
  Fixture f;
  GstClockTime aend, vend;

  fixture_init (&f);
  /* 1.01 s of audio, 10 frames: the video repeats its last frame to 1.04 s (the
   * next frame boundary), the audio gets silence up to it */
  gst_harness_push (f.a, audio_buffer (0, 22271, 1000));
  for (guint i = 0; i < 10; i++)
    gst_harness_push (f.v, video_buffer (i));
  gst_harness_push_event (f.v, gst_event_new_eos ());
  gst_harness_push_event (f.a, gst_event_new_eos ());
  aend = drain_end (f.a);
  vend = drain_end (f.v);
  fail_unless_equals_uint64 (vend, 1040 * GST_MSECOND);
  fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

GST_START_TEST (test_gaps_filled)
{
  Fixture f;
  GstBuffer *buf;
  guint frames = 0;

  fixture_init (&f);
  gst_harness_push (f.a, audio_buffer (0, 2205, 1000));
  gst_harness_push_event (f.a, gst_event_new_gap (100 * GST_MSECOND, 400 * GST_MSECOND));
  fail_unless_equals_uint64 (drain_end (f.a), 500 * GST_MSECOND);
  gst_harness_push (f.v, video_buffer (0));
  gst_harness_push_event (f.v, gst_event_new_gap (40 * GST_MSECOND, 160 * GST_MSECOND));
  while ((buf = gst_harness_try_pull (f.v))) {
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), frames * 40 * GST_MSECOND);
    gst_buffer_unref (buf);
    frames++;
  }
  fail_unless_equals_int (frames, 5);
  fixture_clear (&f);
}
GST_END_TEST;

GST_START_TEST (test_fade_after_flush_and_offset)
{
  Fixture f;
  GstBuffer *buf;
  GstMapInfo map;
  GstSegment segment;
  gint64 offset;

  fixture_init (&f);
  gst_harness_push (f.a, audio_buffer (0, 441, 1000));
  gst_harness_push (f.v, video_buffer (1));
  g_object_get (f.e, "av-offset", &offset, NULL);
  fail_unless_equals_int64 (offset, 40 * GST_MSECOND);
  buf = gst_harness_pull (f.a);
  gst_buffer_unref (buf);
  /* a cut: the next audio starts with a fade-in (5 ms = 110 samples) */
  gst_harness_push_event (f.a, gst_event_new_flush_start ());
  gst_harness_push_event (f.a, gst_event_new_flush_stop (FALSE));
  gst_segment_init (&segment, GST_FORMAT_TIME);
  gst_harness_push_event (f.a, gst_event_new_segment (&segment));
  gst_harness_push (f.a, audio_buffer (22050, 441, 1000));
  buf = gst_harness_pull (f.a);
  gst_buffer_map (buf, &map, GST_MAP_READ);
  fail_unless_equals_int (((gint16 *) map.data)[0], 0);
  fail_unless (((gint16 *) map.data)[55] > 400 && ((gint16 *) map.data)[55] < 600);
  fail_unless_equals_int (((gint16 *) map.data)[200], 1000);
  gst_buffer_unmap (buf, &map);
  gst_buffer_unref (buf);
  fixture_clear (&f);
}
GST_END_TEST;

/* Live, as th-say --live records: phonemesrc's audio starts at the running time
 * it started at (here 8.5 ms) and comes first; the video source started later
 * and stamped its first frame with its own start (85.14 ms: off the grid of PTS
 * 0, two frames after the audio), the video stutters (a GAP that does not end
 * on a frame) and its last frames are missing at EOS. Both must come out
 * continuous and equally long, within half a frame (a recording's durations
 * differed by up to two frames). */
GST_START_TEST (test_live_late_video_same_length)
{
  Fixture f;
  GstClockTime astart, aend, vstart, vend, v0 = 85140 * GST_USECOND;
  guint na, nv;

  fixture_init (&f);
  push_live_audio (f.a, 187, 16538);   /* 8.5 ms .. 750 ms */
  gst_harness_push_event (f.a, gst_event_new_eos ());
  fail_if (got_eos (f.a));
  for (guint i = 0; i < 5; i++)
    fail_unless_equals_int (gst_harness_push (f.v, video_buffer_at (i, v0)), GST_FLOW_OK);
  /* two frames late, covered by a GAP ending between frames */
  gst_harness_push_event (f.v, gst_event_new_gap (v0 + 200 * GST_MSECOND, 70 * GST_MSECOND));
  for (guint i = 7; i < 14; i++)
    fail_unless_equals_int (gst_harness_push (f.v, video_buffer_at (i, v0)), GST_FLOW_OK);
  gst_harness_push_event (f.v, gst_event_new_eos ());
  fail_unless (got_eos (f.a));
  fail_unless (got_eos (f.v));

  aend = drain_span (f.a, &astart, &na);
  vend = drain_span (f.v, &vstart, &nv);
  /* equally long, counted in frames too (as th-avcheck counts a file) */
  fail_unless (ABS (GST_CLOCK_DIFF (aend - astart, vend - vstart)) <= 20 * GST_MSECOND,
               "audio %" GST_TIME_FORMAT ", video %" GST_TIME_FORMAT,
               GST_TIME_ARGS (aend - astart), GST_TIME_ARGS (vend - vstart));
  fail_unless (ABS (GST_CLOCK_DIFF (aend - astart, nv * 40 * GST_MSECOND)) <= 20 * GST_MSECOND);
  /* the video starts on its own grid, at the point nearest to the audio */
  fail_unless_equals_uint64 (vstart, v0 - 80 * GST_MSECOND);
  /* both end together, on the video's grid */
  fail_unless_equals_uint64 (vend, v0 + 680 * GST_MSECOND);
  fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

/* Live, the video started before the audio: the frames that lie before the
 * audio's start (100 ms) are dropped; the first one kept lies mostly after it. */
GST_START_TEST (test_live_early_video_dropped)
{
  Fixture f;
  GstClockTime astart, aend, vstart, vend, v0 = 13140 * GST_USECOND;
  guint na, nv;

  fixture_init (&f);
  push_live_audio (f.a, 2205, 22050);   /* 100 ms .. 1 s */
  for (guint i = 0; i < 20; i++)
    fail_unless_equals_int (gst_harness_push (f.v, video_buffer_at (i, v0)), GST_FLOW_OK);
  gst_harness_push_event (f.v, gst_event_new_eos ());
  gst_harness_push_event (f.a, gst_event_new_eos ());
  aend = drain_span (f.a, &astart, &na);
  vend = drain_span (f.v, &vstart, &nv);
  fail_unless (ABS (GST_CLOCK_DIFF (aend - astart, vend - vstart)) <= 20 * GST_MSECOND,
               "audio %" GST_TIME_FORMAT ", video %" GST_TIME_FORMAT,
               GST_TIME_ARGS (aend - astart), GST_TIME_ARGS (vend - vstart));
  fail_unless_equals_uint64 (vstart, v0 + 80 * GST_MSECOND);
  fail_unless_equals_uint64 (vend, v0 + 1000 * GST_MSECOND);
  fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

/* The video came first (the audio branch was the slower one): an audio that
 * starts before the video's first frame is cut there, one that starts after it
 * gets silence before it; either way both start together. And a grid point
 * before the segment's start: the first repeated frame is shortened. */
GST_START_TEST (test_live_video_first_audio_follows)
{
  Fixture f;
  GstClockTime astart, aend, vstart, vend, v0 = 45140 * GST_USECOND;
  guint64 first_samples[2] = { 187, 2205 };   /* 8.5 ms, 100 ms */
  guint na, nv;

  for (guint k = 0; k < G_N_ELEMENTS (first_samples); k++) {
    fixture_init (&f);
    for (guint i = 0; i < 10; i++)
      fail_unless_equals_int (gst_harness_push (f.v, video_buffer_at (i, v0)), GST_FLOW_OK);
    push_live_audio (f.a, first_samples[k], 11025);
    gst_harness_push_event (f.a, gst_event_new_eos ());
    gst_harness_push_event (f.v, gst_event_new_eos ());
    aend = drain_span (f.a, &astart, &na);
    vend = drain_span (f.v, &vstart, &nv);
    fail_unless_equals_uint64 (vstart, v0);
    fail_unless (ABS (GST_CLOCK_DIFF (astart, vstart)) <= GST_SECOND / 22050,
                 "audio starts at %" GST_TIME_FORMAT, GST_TIME_ARGS (astart));
    fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
    fixture_clear (&f);
  }

  /* audio first at 2 ms, video at 71 ms: the nearest grid point, -9 ms, is
   * before the segment: a first frame of 0 .. 31 ms, one more before 71 ms, the
   * ten, one repeated up to the audio's end (500 ms) */
  fixture_init (&f);
  push_live_audio (f.a, 44, 11025);
  gst_harness_push_event (f.a, gst_event_new_eos ());
  for (guint i = 0; i < 10; i++)
    gst_harness_push (f.v, video_buffer_at (i, 71180 * GST_USECOND));
  gst_harness_push_event (f.v, gst_event_new_eos ());
  aend = drain_span (f.a, &astart, &na);
  vend = drain_span (f.v, &vstart, &nv);
  fail_unless_equals_uint64 (vstart, 0);
  fail_unless_equals_int (nv, 13);
  fail_unless_equals_uint64 (vend, 511180 * GST_USECOND);
  fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

static Suite *
avsync_suite (void)
{
  Suite *s = suite_create ("avsync");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_short_audio_padded);
  tcase_add_test (tc, test_short_video_padded_to_grid);
  tcase_add_test (tc, test_gaps_filled);
  tcase_add_test (tc, test_fade_after_flush_and_offset);
  tcase_add_test (tc, test_live_late_video_same_length);
  tcase_add_test (tc, test_live_early_video_dropped);
  tcase_add_test (tc, test_live_video_first_audio_follows);
  suite_add_tcase (s, tc);
  return s;
}

GST_CHECK_MAIN (avsync);
