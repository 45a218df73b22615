/* Element tests of avsync: ending together on the frame grid, gaps filled,
 * fade after a flush, the measured offset. */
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
video_buffer (guint frame)
{
  GstBuffer *buf = gst_buffer_new_allocate (NULL, 8 * 8 * 3, NULL);
  gst_buffer_memset (buf, 0, frame & 0xff, 8 * 8 * 3);
  GST_BUFFER_PTS (buf) = frame * 40 * GST_MSECOND;
  GST_BUFFER_DURATION (buf) = 40 * GST_MSECOND;
  return buf;
}

/* Sums the durations of everything that came out of H, checking continuity. */
static GstClockTime
drain_end (GstHarness *h)
{
  GstClockTime end = GST_CLOCK_TIME_NONE;
  GstBuffer *buf;

  while ((buf = gst_harness_try_pull (h))) {
    if (GST_CLOCK_TIME_IS_VALID (end))
      fail_unless (GST_BUFFER_PTS (buf) <= end + GST_USECOND && GST_BUFFER_PTS (buf) + GST_USECOND >= end,
                   "hole or overlap at %" GST_TIME_FORMAT, GST_TIME_ARGS (GST_BUFFER_PTS (buf)));
    end = GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf);
    gst_buffer_unref (buf);
  }
  return end;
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

static Suite *
avsync_suite (void)
{
  Suite *s = suite_create ("avsync");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_short_audio_padded);
  tcase_add_test (tc, test_short_video_padded_to_grid);
  tcase_add_test (tc, test_gaps_filled);
  tcase_add_test (tc, test_fade_after_flush_and_offset);
  suite_add_tcase (s, tc);
  return s;
}

GST_CHECK_MAIN (avsync);
