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

/* Waits for the EOS out of H: the padding and EOS of an ended stream come from
 * a task of avsync's. */
static void
wait_eos (GstHarness *h)
{
  GstEvent *ev;
  gboolean eos;

  do {
    ev = gst_harness_pull_event (h);
    fail_unless (ev != NULL, "no EOS");
    eos = GST_EVENT_TYPE (ev) == GST_EVENT_EOS;
    gst_event_unref (ev);
  } while (!eos);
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
  wait_eos (f.a);
  wait_eos (f.v);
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
  wait_eos (f.a);
  wait_eos (f.v);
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
  wait_eos (f.a);
  wait_eos (f.v);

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
  wait_eos (f.a);
  wait_eos (f.v);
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
    wait_eos (f.a);
    wait_eos (f.v);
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
  wait_eos (f.a);
  wait_eos (f.v);
  aend = drain_span (f.a, &astart, &na);
  vend = drain_span (f.v, &vstart, &nv);
  fail_unless_equals_uint64 (vstart, 0);
  fail_unless_equals_int (nv, 13);
  fail_unless_equals_uint64 (vend, 511180 * GST_USECOND);
  fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

/* The largest end (PTS + duration, ms) of the buffers through a pad. */
static GstPadProbeReturn
track_end (GstPad *pad, GstPadProbeInfo *info, gpointer data)
{
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER (info);
  gint *end_ms = data;
  gint e = (gint) ((GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf)) / GST_MSECOND);

  if (e > g_atomic_int_get (end_ms))
    g_atomic_int_set (end_ms, e);
  return GST_PAD_PROBE_OK;
}

static void
end_stream (GstElement *appsrc)
{
  GstFlowReturn ret;
  g_signal_emit_by_name (appsrc, "end-of-stream", &ret);
  fail_unless_equals_int (ret, GST_FLOW_OK);
}

static void
push_to (GstElement *appsrc, GstBuffer *buf)
{
  GstFlowReturn ret;
  g_signal_emit_by_name (appsrc, "push-buffer", buf, &ret);
  gst_buffer_unref (buf);
  fail_unless_equals_int (ret, GST_FLOW_OK);
}

/* A muxer waits for both streams behind bounded queues (th-say's encoder
 * branches), so the audio of a file runs up to a queue's length ahead of the
 * video. When the video ends there, the audio's thread is blocked in its full
 * queue: avsync must pad the ended video at once from the video's thread, or
 * the muxer waits for video forever (th-say --audio with speech 10 s longer
 * than its timing hung with qtmux). */
GST_START_TEST (test_ended_video_padded_while_audio_blocked)
{
  GError *error = NULL;
  GstElement *pipeline, *asrc, *vsrc, *av;
  GstPad *pad;
  GstBus *bus;
  GstMessage *msg;
  gint audio_ms = 0, video_ms = 0;

  pipeline = gst_parse_launch ("appsrc name=a format=time max-bytes=0 caps=\"" AUDIO_CAPS "\" "
      "! avsync name=av  appsrc name=v format=time max-bytes=0 caps=\"" VIDEO_CAPS "\" ! av.vsink "
      "av.asrc ! queue max-size-time=1000000000 max-size-buffers=0 max-size-bytes=0 ! mux.audio_0 "
      "av.vsrc ! queue ! mux.video_0  matroskamux name=mux ! fakesink sync=false", &error);
  fail_unless (pipeline != NULL, "%s", error ? error->message : "");
  asrc = gst_bin_get_by_name (GST_BIN (pipeline), "a");
  vsrc = gst_bin_get_by_name (GST_BIN (pipeline), "v");
  av = gst_bin_get_by_name (GST_BIN (pipeline), "av");
  pad = gst_element_get_static_pad (av, "asrc");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, track_end, &audio_ms, NULL);
  gst_object_unref (pad);
  pad = gst_element_get_static_pad (av, "vsrc");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, track_end, &video_ms, NULL);
  gst_object_unref (pad);
  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);

  /* 1 s of video (not ended yet), 12 s of audio */
  for (guint i = 0; i < 25; i++)
    push_to (vsrc, video_buffer (i));
  for (guint64 s = 0; s < 12 * 22050; s += 882)
    push_to (asrc, audio_buffer (s, 882, 1000));
  end_stream (asrc);
  /* the audio gets as far as the muxer and its queue let it: 1 s past the video */
  for (int i = 0; i < 1000 && g_atomic_int_get (&audio_ms) < 1500; i++)
    g_usleep (10 * 1000);
  fail_unless (g_atomic_int_get (&audio_ms) >= 1500, "the audio did not run ahead: %d ms",
               g_atomic_int_get (&audio_ms));
  end_stream (vsrc);

  bus = gst_element_get_bus (pipeline);
  msg = gst_bus_timed_pop_filtered (bus, 20 * GST_SECOND, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  fail_unless (msg != NULL, "hung: audio at %d ms, video at %d ms", g_atomic_int_get (&audio_ms),
               g_atomic_int_get (&video_ms));
  fail_unless_equals_int (GST_MESSAGE_TYPE (msg), GST_MESSAGE_EOS);
  gst_message_unref (msg);
  /* the video's last frame went on to the audio's end */
  fail_unless_equals_int (g_atomic_int_get (&video_ms), 12000);
  fail_unless_equals_int (g_atomic_int_get (&audio_ms), 12000);

  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (av);
  gst_object_unref (asrc);
  gst_object_unref (vsrc);
  gst_object_unref (pipeline);
}
GST_END_TEST;

/* A timing file played without its audio: the audio ends without a sample.
 * It becomes silence under the whole video (a sink on it prerolled never, and
 * the pipeline waited in PAUSED for it). */
GST_START_TEST (test_audio_without_samples)
{
  Fixture f;
  GstClockTime astart, aend, vstart, vend;
  guint na, nv;

  fixture_init (&f);
  gst_harness_push_event (f.a, gst_event_new_eos ());
  for (guint i = 0; i < 30; i++)
    fail_unless_equals_int (gst_harness_push (f.v, video_buffer (i)), GST_FLOW_OK);
  gst_harness_push_event (f.v, gst_event_new_eos ());
  wait_eos (f.a);
  wait_eos (f.v);
  aend = drain_span (f.a, &astart, &na);
  vend = drain_span (f.v, &vstart, &nv);
  fail_unless_equals_int (nv, 30);
  fail_unless (na > 0, "no silence");
  fail_unless_equals_uint64 (astart, 0);
  fail_unless_equals_uint64 (vend, 1200 * GST_MSECOND);
  fail_unless (ABS (GST_CLOCK_DIFF (aend, vend)) <= GST_SECOND / 22050);
  fixture_clear (&f);
}
GST_END_TEST;

/* Runs DESC (non-live, sinks that preroll) to EOS within 10 s; the ends (ms) of
 * what left asrc and vsrc of the avsync "av". */
static void
run_to_eos (const char *desc, gint *audio_ms, gint *video_ms)
{
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc, &error), *av;
  GstPad *pad;
  GstBus *bus;
  GstMessage *msg;

  fail_unless (pipeline != NULL, "%s", error ? error->message : "");
  *audio_ms = *video_ms = 0;
  av = gst_bin_get_by_name (GST_BIN (pipeline), "av");
  pad = gst_element_get_static_pad (av, "asrc");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, track_end, audio_ms, NULL);
  gst_object_unref (pad);
  pad = gst_element_get_static_pad (av, "vsrc");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, track_end, video_ms, NULL);
  gst_object_unref (pad);
  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  bus = gst_element_get_bus (pipeline);
  msg = gst_bus_timed_pop_filtered (bus, 10 * GST_SECOND, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  fail_unless (msg != NULL, "hung: audio at %d ms, video at %d ms (%s)",
               g_atomic_int_get (audio_ms), g_atomic_int_get (video_ms), desc);
  fail_unless_equals_int (GST_MESSAGE_TYPE (msg), GST_MESSAGE_EOS);
  gst_message_unref (msg);
  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_NULL),
                          GST_STATE_CHANGE_SUCCESS);
  gst_object_unref (bus);
  gst_object_unref (av);
  gst_object_unref (pipeline);
}

/* A stream that ends with nothing to pad it with: a video without a frame, an
 * audio without caps. Its EOS must go on at once: held back until the other
 * stream ends, its sink never prerolled, the other's sink had prerolled and held
 * that stream's thread, and the pipeline waited in PAUSED for ever. */
GST_START_TEST (test_nothing_to_pad_ends_at_once)
{
  gint audio_ms, video_ms;

  /* 20 x 1024 samples at 44100 Hz: 464 ms of audio, no video at all */
  run_to_eos ("audiotestsrc num-buffers=20 ! avsync name=av ! fakesink "
              "videotestsrc num-buffers=0 ! video/x-raw,framerate=25/1 ! av.vsink "
              "av.vsrc ! fakesink", &audio_ms, &video_ms);
  fail_unless_equals_int (audio_ms, 464);
  fail_unless_equals_int (video_ms, 0);

  /* an audio that ends before its caps came, under 25 frames (1 s) */
  run_to_eos ("appsrc name=a format=time num-buffers=0 ! avsync name=av ! fakesink "
              "videotestsrc num-buffers=25 ! video/x-raw,framerate=25/1 ! av.vsink "
              "av.vsrc ! fakesink", &audio_ms, &video_ms);
  fail_unless_equals_int (audio_ms, 0);
  fail_unless_equals_int (video_ms, 1000);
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
  tcase_add_test (tc, test_ended_video_padded_while_audio_blocked);
  tcase_add_test (tc, test_audio_without_samples);
  tcase_add_test (tc, test_nothing_to_pad_ends_at_once);
  suite_add_tcase (s, tc);
  return s;
}

GST_CHECK_MAIN (avsync);
