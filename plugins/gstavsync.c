/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstavsync.c: audio and video in sync, continuous, ending together. */

/**
 * SECTION:element-avsync
 * @title: avsync
 *
 * avsync sits at the end of a talking-head pipeline, with the speech on `asink`
 * and the animated video on `vsink`, and delivers both on `asrc` and `vsrc`:
 *
 * - Continuous streams: a GAP on the audio becomes silence and a GAP on the video
 *   repeats the last frame, so encoders and muxers downstream see no holes
 *   between utterances of a live talking head.
 * - Starting together: live sources start at different running times (a live
 *   video source stamps its first frame with the running time it got out at),
 *   so the video's frame grid is its own, not that of PTS 0. The stream that
 *   comes second adapts: video after the audio starts on its grid point nearest
 *   to the first audio sample (its first frame repeated before itself, or the
 *   frames before that point dropped); audio after the video starts with it
 *   (silence before its first sample, or what lies before the first frame cut).
 * - Ending together: the EOS of the first stream to end is held back until the
 *   other ends, and the ended one is padded alongside the other as it goes on,
 *   from a thread of its own (so a muxer never waits for it, whatever the queues
 *   and encoders before it hold back); at the second EOS the shorter one is padded
 *   (silence, or the last frame repeated) up to the end of the longer one
 *   rounded up to a whole frame of the video's grid, and both end. Audio and
 *   video durations then differ by at most half a frame. A video that ends
 *   before an audio whose duration upstream knows (a file) is padded to that end
 *   and ends there at once: an encoder may hold its last frames back until EOS.
 *   An audio that ends without a sample becomes silence under the video; a
 *   stream that ends with nothing to pad with (a video without a frame, an
 *   audio without caps) ends at once, so that its sink prerolls.
 * - Barge-in: a flush on both branches (phonemesrc's interrupt) cuts both at
 *   once; the first audio after the cut fades in over #GstThAvSync:fade so the
 *   cut does not click. The flush stops at avsync: downstream (encoders,
 *   muxers, filesink, which truncates its file on FLUSH_STOP) sees one
 *   continuous stream, so recordings stay valid.
 * - #GstThAvSync:av-offset reports the offset it measured: the running time of
 *   the first video frame minus that of the first audio sample of the stream
 *   (or since the last flush); 0 when both are on one grid.
 *
 * The lookahead of unitselect delays the video branch in time, not in
 * timestamps: the sinks compensate it through the LATENCY query, which avsync
 * answers for each branch from its own upstream.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 phonemesrc text="Hello" name=s  speakersrc database=speaker.thdb ! m.video  mouthcompositor name=m database=speaker.thdb ! videoconvert ! av.vsink  s.phonemes ! unitselect database=speaker.thdb ! m.units  s.audio ! av.asink  avsync name=av  av.vsrc ! queue ! videoconvert ! autovideosink  av.asrc ! queue ! audioconvert ! autoaudiosink
 * ]| A talking head in a window.
 * |[
 * gst-launch-1.0 audiotestsrc num-buffers=20 ! avsync name=av ! fakesink  videotestsrc num-buffers=25 ! av.vsink  av.vsrc ! fakesink
 * ]| Test sources: the shorter audio is padded with silence to the video's end.
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstavsync.h"

#include <gst/audio/audio.h>
#include <gst/video/video.h>

GST_DEBUG_CATEGORY_STATIC (gst_th_av_sync_debug);
#define GST_CAT_DEFAULT gst_th_av_sync_debug

#define DEFAULT_FADE (5 * GST_MSECOND)
#define SILENCE_CHUNK (20 * GST_MSECOND)

enum {
  PROP_0,
  PROP_FADE,
  PROP_AV_OFFSET,
};

struct _GstThAvSync {
  GstElement parent;

  GstPad *asink, *vsink, *asrc, *vsrc;

  GMutex lock;
  /* everything below is protected by lock */
  GstClockTime fade;           /* property: fade-in after a cut, ns */
  gint64 av_offset;            /* property: measured, ns */
  GstAudioInfo audio_info;     /* from the audio caps */
  gint fps_n, fps_d;           /* from the video caps (0/1 until known) */
  GstSegment asegment, vsegment;
  GstClockTime audio_end;      /* stream time after the last audio pushed */
  GstClockTime video_end;      /* stream time after the last frame pushed */
  GstClockTime first_audio_rt, first_video_rt; /* running times, for av_offset */
  GstClockTime audio_start;    /* stream time of the first audio pushed (NONE: not yet) */
  GstClockTime video_start;    /* stream time of the first frame pushed (NONE: not yet) */
  GstBuffer *last_frame;       /* for GAP and padding */
  gboolean audio_eos, video_eos, finished;
  gboolean fade_pending;       /* the next audio buffer fades in */
  /* an ended stream is padded by a task on its source pad (see "ending
   * together"): final_end is where both end (NONE until both ended); progress
   * signals that the other stream went on, or that the tasks must stop */
  GstClockTime final_end;
  gboolean stopping;
  GCond progress;
};

static GstStaticPadTemplate asink_template = GST_STATIC_PAD_TEMPLATE ("asink",
    GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS ("audio/x-raw, format = (string) { S16LE, F32LE }, layout = interleaved"));
static GstStaticPadTemplate asrc_template = GST_STATIC_PAD_TEMPLATE ("asrc",
    GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS ("audio/x-raw, format = (string) { S16LE, F32LE }, layout = interleaved"));
static GstStaticPadTemplate vsink_template = GST_STATIC_PAD_TEMPLATE ("vsink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));
static GstStaticPadTemplate vsrc_template = GST_STATIC_PAD_TEMPLATE ("vsrc",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

#define gst_th_av_sync_parent_class parent_class
G_DEFINE_TYPE (GstThAvSync, gst_th_av_sync, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (avsync, "avsync", GST_RANK_NONE, GST_TYPE_TH_AV_SYNC,
    GST_DEBUG_CATEGORY_INIT (gst_th_av_sync_debug, "avsync", 0, "talking-head A/V sync"));

/* ---- helpers (lock held) -------------------------------------------------- */

static GstClockTime
frame_duration (GstThAvSync *self)
{
  if (self->fps_n <= 0)
    return 0;
  return gst_util_uint64_scale (GST_SECOND, self->fps_d, self->fps_n);
}

/* T rounded up to the frame grid of the video pushed so far: whole frames after
 * its end. Not the grid of PTS 0: a live video's frames lie where its source
 * started. */
static GstClockTime
frame_ceil (GstThAvSync *self, GstClockTime t)
{
  GstClockTime dur = frame_duration (self);
  if (dur == 0 || !GST_CLOCK_TIME_IS_VALID (self->video_end) || t <= self->video_end)
    return t;
  return self->video_end + gst_util_uint64_scale_ceil (t - self->video_end, 1, dur) * dur;
}

static void
measure_offset (GstThAvSync *self)
{
  if (GST_CLOCK_TIME_IS_VALID (self->first_audio_rt)
      && GST_CLOCK_TIME_IS_VALID (self->first_video_rt)) {
    self->av_offset = GST_CLOCK_DIFF (self->first_audio_rt, self->first_video_rt);
    GST_INFO_OBJECT (self, "first audio at %" GST_TIME_FORMAT ", first video at %"
                     GST_TIME_FORMAT, GST_TIME_ARGS (self->first_audio_rt),
                     GST_TIME_ARGS (self->first_video_rt));
  }
}

/* Silence from the audio end up to END, in chunks. */
static GstFlowReturn
push_silence (GstThAvSync *self, GstClockTime end)
{
  GstFlowReturn ret = GST_FLOW_OK;
  gint rate = GST_AUDIO_INFO_RATE (&self->audio_info);
  gint bpf = GST_AUDIO_INFO_BPF (&self->audio_info);

  if (rate <= 0 || !GST_CLOCK_TIME_IS_VALID (self->audio_end))
    return GST_FLOW_OK;
  while (ret == GST_FLOW_OK && GST_CLOCK_TIME_IS_VALID (self->audio_end)
         && self->audio_end < end) {
    /* whole samples, computed from the sample position so nothing drifts */
    guint64 first = gst_util_uint64_scale_round (self->audio_end, rate, GST_SECOND);
    guint64 last = gst_util_uint64_scale_round (MIN (end, self->audio_end + SILENCE_CHUNK), rate,
                                                GST_SECOND);
    GstBuffer *buf;
    GstMapInfo map;
    if (last <= first)
      break;
    buf = gst_buffer_new_allocate (NULL, (last - first) * bpf, NULL);
    gst_buffer_map (buf, &map, GST_MAP_WRITE);
    gst_audio_format_info_fill_silence (self->audio_info.finfo, map.data, map.size);
    gst_buffer_unmap (buf, &map);
    GST_BUFFER_PTS (buf) = gst_util_uint64_scale (first, GST_SECOND, rate);
    GST_BUFFER_DURATION (buf) = gst_util_uint64_scale (last, GST_SECOND, rate) - GST_BUFFER_PTS (buf);
    GST_BUFFER_OFFSET (buf) = first;
    GST_BUFFER_OFFSET_END (buf) = last;
    self->audio_end = GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf);
    g_mutex_unlock (&self->lock);
    ret = gst_pad_push (self->asrc, buf);
    g_mutex_lock (&self->lock);
  }
  return ret;
}

/* The last frame again, frame by frame, up to END. */
static GstFlowReturn
repeat_frame (GstThAvSync *self, GstClockTime end)
{
  GstFlowReturn ret = GST_FLOW_OK;
  GstClockTime dur = frame_duration (self);

  if (!self->last_frame || dur == 0 || !GST_CLOCK_TIME_IS_VALID (self->video_end))
    return GST_FLOW_OK;
  while (ret == GST_FLOW_OK && self->last_frame && GST_CLOCK_TIME_IS_VALID (self->video_end)
         && self->video_end < end) {
    GstBuffer *buf = gst_buffer_copy (self->last_frame);
    GST_BUFFER_PTS (buf) = self->video_end;
    GST_BUFFER_DTS (buf) = GST_CLOCK_TIME_NONE;
    GST_BUFFER_DURATION (buf) = dur;
    GST_BUFFER_FLAG_UNSET (buf, GST_BUFFER_FLAG_DISCONT);
    self->video_end += dur;
    g_mutex_unlock (&self->lock);
    ret = gst_pad_push (self->vsrc, buf);
    g_mutex_lock (&self->lock);
  }
  return ret;
}

/* ---- starting together ------------------------------------------------------
 * Once per stream (not after a flush: a barge-in continues the timeline). The
 * branch that comes second adapts its start to the first one's: otherwise the
 * difference of the live sources' starts stays in a recording as a video up to
 * two frames shorter (or longer) than the audio, whatever the end does. */

/* Where the audio starts when its first data begins at T: at the video's start
 * if the video came first (what lies before it is cut, silence fills up to T),
 * else at T. Lock held. */
static GstClockTime
audio_start_at (GstThAvSync *self, GstClockTime t)
{
  return GST_CLOCK_TIME_IS_VALID (self->video_start) ? self->video_start : t;
}

/* The first audio buffer *BUF: cut to the video's start, or silence before it
 * from there. FALSE: drop it (it ends before the video starts). Lock held. */
static gboolean
start_audio (GstThAvSync *self, GstBuffer **buf, GstFlowReturn *ret)
{
  GstClockTime pts = GST_BUFFER_PTS (*buf), start = audio_start_at (self, pts);
  gint rate = GST_AUDIO_INFO_RATE (&self->audio_info);
  gint bpf = GST_AUDIO_INFO_BPF (&self->audio_info);

  *ret = GST_FLOW_OK;
  if (rate <= 0 || bpf <= 0) {
    self->audio_start = pts;
    return TRUE;
  }
  if (pts < start) {
    guint64 first = gst_util_uint64_scale_round (pts, rate, GST_SECOND);
    guint64 cut = gst_util_uint64_scale_round (start, rate, GST_SECOND);
    gsize n = gst_buffer_get_size (*buf) / bpf;
    GstClockTime end = GST_BUFFER_DURATION_IS_VALID (*buf) ? pts + GST_BUFFER_DURATION (*buf)
                       : gst_util_uint64_scale (first + n, GST_SECOND, rate);
    if (cut - first >= n) {
      GST_DEBUG_OBJECT (self, "audio at %" GST_TIME_FORMAT " is before the video's start %"
                        GST_TIME_FORMAT ": dropped", GST_TIME_ARGS (pts), GST_TIME_ARGS (start));
      return FALSE;
    }
    GST_DEBUG_OBJECT (self, "video started first: audio cut to %" GST_TIME_FORMAT,
                      GST_TIME_ARGS (start));
    *buf = gst_audio_buffer_truncate (*buf, bpf, cut - first, -1);
    GST_BUFFER_PTS (*buf) = gst_util_uint64_scale (cut, GST_SECOND, rate);
    GST_BUFFER_DURATION (*buf) = end - GST_BUFFER_PTS (*buf);
  } else if (pts > start) {
    GST_DEBUG_OBJECT (self, "video started first: silence from %" GST_TIME_FORMAT,
                      GST_TIME_ARGS (start));
    self->audio_end = start;
    *ret = push_silence (self, pts);
  }
  self->audio_start = MIN (start, GST_BUFFER_PTS (*buf));
  return TRUE;
}

/* The first frame *BUF: when the audio began before it, the video starts on the
 * grid point (of BUF's grid) nearest to the first audio sample: BUF is repeated
 * before itself (the first copy shortened where that point lies before the
 * segment's start), or the frames that lie mostly before the audio are
 * dropped. So the starts differ by at most half a frame. FALSE: drop BUF. Lock
 * held. */
static gboolean
start_video (GstThAvSync *self, GstBuffer **buf, GstFlowReturn *ret)
{
  GstClockTime pts = GST_BUFFER_PTS (*buf), dur = frame_duration (self);
  GstClockTime a0 = self->audio_start, seg_start = self->vsegment.start, first_end;
  GstBuffer *copy;
  guint64 n;

  *ret = GST_FLOW_OK;
  if (dur == 0 || !GST_CLOCK_TIME_IS_VALID (a0) || pts < seg_start || pts <= a0 + dur / 2) {
    if (dur > 0 && GST_CLOCK_TIME_IS_VALID (a0) && pts + dur / 2 < a0) {
      GST_DEBUG_OBJECT (self, "frame at %" GST_TIME_FORMAT " is before the audio's start %"
                        GST_TIME_FORMAT ": dropped", GST_TIME_ARGS (pts), GST_TIME_ARGS (a0));
      return FALSE;
    }
    self->video_start = pts;
    return TRUE;
  }
  n = (pts - a0 + dur / 2) / dur;
  if (n * dur > pts - seg_start)
    n = (pts - seg_start + dur - 1) / dur;
  if (n == 0) {
    self->video_start = pts;
    return TRUE;
  }
  GST_DEBUG_OBJECT (self, "audio started at %" GST_TIME_FORMAT ", first frame at %"
                    GST_TIME_FORMAT ": %" G_GUINT64_FORMAT " frames before it",
                    GST_TIME_ARGS (a0), GST_TIME_ARGS (pts), n);
  first_end = pts - (n - 1) * dur;
  copy = gst_buffer_copy (*buf);
  GST_BUFFER_PTS (copy) = n * dur <= pts - seg_start ? pts - n * dur : seg_start;
  GST_BUFFER_DTS (copy) = GST_CLOCK_TIME_NONE;
  GST_BUFFER_DURATION (copy) = first_end - GST_BUFFER_PTS (copy);
  self->video_start = GST_BUFFER_PTS (copy);
  self->video_end = first_end;
  gst_buffer_replace (&self->last_frame, *buf);
  g_mutex_unlock (&self->lock);
  *ret = gst_pad_push (self->vsrc, copy);
  g_mutex_lock (&self->lock);
  if (*ret == GST_FLOW_OK)
    *ret = repeat_frame (self, pts);
  /* the stream starts with the copies */
  if (GST_BUFFER_FLAG_IS_SET (*buf, GST_BUFFER_FLAG_DISCONT)) {
    *buf = gst_buffer_make_writable (*buf);
    GST_BUFFER_FLAG_UNSET (*buf, GST_BUFFER_FLAG_DISCONT);
  }
  return TRUE;
}

/* ---- audio --------------------------------------------------------------- */

static void
fade_in (GstThAvSync *self, GstBuffer *buf)
{
  gint rate = GST_AUDIO_INFO_RATE (&self->audio_info);
  gint channels = GST_AUDIO_INFO_CHANNELS (&self->audio_info);
  gsize n = gst_util_uint64_scale (self->fade, rate, GST_SECOND), frames;
  GstMapInfo map;

  if (n == 0 || !gst_buffer_map (buf, &map, GST_MAP_READWRITE))
    return;
  frames = map.size / GST_AUDIO_INFO_BPF (&self->audio_info);
  for (gsize i = 0; i < MIN (n, frames); i++) {
    float g = (float) i / n;
    for (gint c = 0; c < channels; c++) {
      if (GST_AUDIO_INFO_FORMAT (&self->audio_info) == GST_AUDIO_FORMAT_S16LE) {
        gint16 *s = (gint16 *) map.data + i * channels + c;
        *s = (gint16) (*s * g);
      } else {
        float *s = (float *) map.data + i * channels + c;
        *s *= g;
      }
    }
  }
  gst_buffer_unmap (buf, &map);
}

static GstFlowReturn
gst_th_av_sync_audio_chain (GstPad *pad, GstObject *parent, GstBuffer *buf)
{
  GstThAvSync *self = GST_TH_AV_SYNC (parent);
  GstClockTime pts = GST_BUFFER_PTS (buf);
  GstFlowReturn ret = GST_FLOW_OK;

  GST_LOG_OBJECT (pad, "audio %" GST_TIME_FORMAT " + %" GST_TIME_FORMAT, GST_TIME_ARGS (pts),
                  GST_TIME_ARGS (GST_BUFFER_DURATION (buf)));
  g_mutex_lock (&self->lock);
  if (GST_CLOCK_TIME_IS_VALID (pts)) {
    if (!GST_CLOCK_TIME_IS_VALID (self->first_audio_rt)) {
      self->first_audio_rt = gst_segment_to_running_time (&self->asegment, GST_FORMAT_TIME, pts);
      measure_offset (self);
    }
    /* the first buffer: dropped (ret OK) or the start pushed failed */
    if (!GST_CLOCK_TIME_IS_VALID (self->audio_start) &&
        (!start_audio (self, &buf, &ret) || ret != GST_FLOW_OK)) {
      g_mutex_unlock (&self->lock);
      gst_buffer_unref (buf);
      return ret;
    }
    pts = GST_BUFFER_PTS (buf);
    self->audio_end = pts + (GST_BUFFER_DURATION_IS_VALID (buf)
                                 ? GST_BUFFER_DURATION (buf)
                                 : gst_util_uint64_scale (gst_buffer_get_size (buf) / MAX (GST_AUDIO_INFO_BPF (&self->audio_info), 1),
                                                          GST_SECOND, MAX (GST_AUDIO_INFO_RATE (&self->audio_info), 1)));
  }
  if (self->fade_pending) {
    self->fade_pending = FALSE;
    buf = gst_buffer_make_writable (buf);
    fade_in (self, buf);
  }
  /* the video has ended: its task repeats the last frame alongside */
  if (self->video_eos)
    g_cond_broadcast (&self->progress);
  g_mutex_unlock (&self->lock);
  return gst_pad_push (self->asrc, buf);
}

/* ---- video --------------------------------------------------------------- */

static GstFlowReturn
gst_th_av_sync_video_chain (GstPad *pad, GstObject *parent, GstBuffer *buf)
{
  GstThAvSync *self = GST_TH_AV_SYNC (parent);
  GstClockTime pts = GST_BUFFER_PTS (buf);
  GstFlowReturn ret = GST_FLOW_OK;

  GST_LOG_OBJECT (pad, "frame %" GST_TIME_FORMAT, GST_TIME_ARGS (pts));
  g_mutex_lock (&self->lock);
  if (GST_CLOCK_TIME_IS_VALID (pts)) {
    if (!GST_CLOCK_TIME_IS_VALID (self->first_video_rt)) {
      self->first_video_rt = gst_segment_to_running_time (&self->vsegment, GST_FORMAT_TIME, pts);
      measure_offset (self);
    }
    /* the first buffer: dropped (ret OK) or the start pushed failed */
    if (!GST_CLOCK_TIME_IS_VALID (self->video_start) &&
        (!start_video (self, &buf, &ret) || ret != GST_FLOW_OK)) {
      g_mutex_unlock (&self->lock);
      gst_buffer_unref (buf);
      return ret;
    }
    self->video_end = pts + (GST_BUFFER_DURATION_IS_VALID (buf) ? GST_BUFFER_DURATION (buf)
                                                                : frame_duration (self));
  }
  gst_buffer_replace (&self->last_frame, buf);
  /* the audio has ended: its task pushes silence alongside */
  if (self->audio_eos)
    g_cond_broadcast (&self->progress);
  g_mutex_unlock (&self->lock);
  return gst_pad_push (self->vsrc, buf);
}

/* ---- events -------------------------------------------------------------- */

/* ---- ending together ----------------------------------------------------------
 * The EOS of the first stream to end is held back, and that stream is padded
 * alongside the other as it goes on (silence, or its last frame repeated), so a
 * muxer never waits for it; at the second EOS both are padded to the longer's
 * end on the frame grid and end. The padding is pushed by a task on the ended
 * stream's source pad, never by the other stream's thread: that one may wait in
 * a bounded queue before the muxer (or an encoder holding frames back), which
 * waits for the padding (th-say --audio 10 s longer than its timing hung with
 * qtmux, the bin's own MP4 example with x264enc's lookahead). */

/* Where the ended stream is padded to now: the end of both once both ended;
 * else the other one's end where upstream knows its duration (OTHER_END: an
 * audio file), and there the ended stream ends (*LAST), without waiting for the
 * other's EOS: what the queues and encoders between here and the muxer hold
 * back of it may be more than the queue before the muxer holds of the other
 * (x264enc's lookahead is 1.6 s), and then the other's EOS never comes here;
 * else where the other one has got (NONE: nowhere yet). Lock held. */
static GstClockTime
padding_target (GstThAvSync *self, gboolean audio, GstClockTime other_end, gboolean *last)
{
  GstClockTime end;

  *last = TRUE;
  if (GST_CLOCK_TIME_IS_VALID (self->final_end))
    return self->final_end;
  end = audio ? self->video_end : self->audio_end;
  *last = GST_CLOCK_TIME_IS_VALID (other_end)
          && (!GST_CLOCK_TIME_IS_VALID (end) || other_end >= end);
  if (*last)
    end = other_end;
  if (audio || !GST_CLOCK_TIME_IS_VALID (end))
    return end;
  return frame_ceil (self, end);
}

/* For an ended video: the end of the audio (a position of its segment) as its
 * upstream knows it from its duration (an audio file); NONE where it does not
 * (a TTS, a live source). Not the other way: the duration a compositor gives
 * for the video is its background's, not where the mouth ends. */
static GstClockTime
other_stream_end (GstThAvSync *self, gboolean audio)
{
  gint64 duration = -1;
  GstClockTime end = GST_CLOCK_TIME_NONE;

  if (audio || !gst_pad_peer_query_duration (self->asink, GST_FORMAT_TIME, &duration)
      || duration <= 0)
    return GST_CLOCK_TIME_NONE;
  g_mutex_lock (&self->lock);
  end = gst_segment_position_from_stream_time (&self->asegment, GST_FORMAT_TIME, duration);
  g_mutex_unlock (&self->lock);
  GST_DEBUG_OBJECT (self, "the audio ends at %" GST_TIME_FORMAT, GST_TIME_ARGS (end));
  return end;
}

/* Pads the ended stream up to TARGET. An audio that ended without a sample (a
 * timing file played without its audio) starts with the video: a sink on it
 * must preroll. Lock held (released while pushing). */
static GstFlowReturn
pad_to (GstThAvSync *self, gboolean audio, GstClockTime target)
{
  if (!audio)
    return repeat_frame (self, target);
  if (!GST_CLOCK_TIME_IS_VALID (self->audio_end) && GST_CLOCK_TIME_IS_VALID (self->video_start)
      && GST_AUDIO_INFO_RATE (&self->audio_info) > 0)
    self->audio_start = self->audio_end = self->video_start;
  return push_silence (self, target);
}

/* Whether the ended stream can ever be padded: a video needs a frame and a frame
 * rate, an audio its format. Lock held. */
static gboolean
can_pad (GstThAvSync *self, gboolean audio)
{
  if (audio)
    return GST_AUDIO_INFO_RATE (&self->audio_info) > 0 && GST_AUDIO_INFO_BPF (&self->audio_info) > 0;
  return self->last_frame != NULL && frame_duration (self) > 0;
}

/* The task of an ended stream's source pad: pads it as the other stream goes
 * on, then to the final end, then sends its EOS. A stream that cannot be padded
 * (a video that ended without a frame, an audio without caps) sends its EOS at
 * once: held back, its sink would never preroll, while the other stream's sink
 * has prerolled and blocks that stream's thread before it can end (a non-live
 * pipeline waited in PAUSED for ever). */
static void
padding_loop (GstThAvSync *self, gboolean audio)
{
  GstPad *pad = audio ? self->asrc : self->vsrc;
  GstFlowReturn ret = GST_FLOW_OK;
  GstClockTime other_end = other_stream_end (self, audio);

  g_mutex_lock (&self->lock);
  for (;;) {
    GstClockTime target, before;
    gboolean last;

    if (self->stopping || !(audio ? self->audio_eos : self->video_eos))
      break;            /* stopping, or the stream goes on after a flush */
    target = padding_target (self, audio, other_end, &last);
    before = audio ? self->audio_end : self->video_end;
    if (GST_CLOCK_TIME_IS_VALID (target)
        && (!GST_CLOCK_TIME_IS_VALID (before) || before < target)) {
      ret = pad_to (self, audio, target);
      if (ret != GST_FLOW_OK)
        break;
      if ((audio ? self->audio_end : self->video_end) != before)
        continue;
      /* nothing to pad with (no frame or no caps yet) */
    }
    if (last || !can_pad (self, audio)) {
      g_mutex_unlock (&self->lock);
      GST_DEBUG_OBJECT (pad, "padded to the end: EOS");
      gst_pad_push_event (pad, gst_event_new_eos ());
      gst_pad_pause_task (pad);
      return;
    }
    g_cond_wait (&self->progress, &self->lock);
  }
  g_mutex_unlock (&self->lock);
  GST_DEBUG_OBJECT (pad, "padding stops: %s", gst_flow_get_name (ret));
  gst_pad_pause_task (pad);
}

static void
audio_padding_loop (gpointer data)
{
  padding_loop (data, TRUE);
}

static void
video_padding_loop (gpointer data)
{
  padding_loop (data, FALSE);
}

/* EOS on one branch: its task takes over; at the second EOS both end. */
static gboolean
handle_eos (GstThAvSync *self, gboolean audio)
{
  g_mutex_lock (&self->lock);
  if (audio)
    self->audio_eos = TRUE;
  else
    self->video_eos = TRUE;
  if (self->audio_eos && self->video_eos && !self->finished) {
    GstClockTime end = 0;
    if (GST_CLOCK_TIME_IS_VALID (self->audio_end))
      end = MAX (end, self->audio_end);
    if (GST_CLOCK_TIME_IS_VALID (self->video_end))
      end = MAX (end, self->video_end);
    self->final_end = frame_ceil (self, end);
    self->finished = TRUE;
    GST_INFO_OBJECT (self, "both ended: audio %" GST_TIME_FORMAT ", video %" GST_TIME_FORMAT
                     ", padding to %" GST_TIME_FORMAT, GST_TIME_ARGS (self->audio_end),
                     GST_TIME_ARGS (self->video_end), GST_TIME_ARGS (self->final_end));
  }
  g_cond_broadcast (&self->progress);
  g_mutex_unlock (&self->lock);
  if (audio)
    gst_pad_start_task (self->asrc, audio_padding_loop, self, NULL);
  else
    gst_pad_start_task (self->vsrc, video_padding_loop, self, NULL);
  return TRUE;
}

static gboolean
handle_gap (GstThAvSync *self, GstEvent *event, gboolean audio)
{
  GstClockTime ts, duration, end;
  gboolean handled = TRUE;

  gst_event_parse_gap (event, &ts, &duration);
  end = GST_CLOCK_TIME_IS_VALID (duration) ? ts + duration : ts;
  g_mutex_lock (&self->lock);
  if (audio) {
    handled = GST_AUDIO_INFO_RATE (&self->audio_info) > 0;
    if (handled && !GST_CLOCK_TIME_IS_VALID (self->audio_start)) {
      /* the first audio: silence from where the audio starts (see start_audio) */
      GstClockTime start = audio_start_at (self, ts);
      if (end <= start) {
        g_mutex_unlock (&self->lock);
        gst_event_unref (event);
        return TRUE;
      }
      self->audio_start = self->audio_end = start;
    }
    if (!GST_CLOCK_TIME_IS_VALID (self->audio_end))
      self->audio_end = ts;
    if (handled)
      push_silence (self, end);
  } else {
    handled = self->last_frame != NULL && frame_duration (self) > 0;
    /* whole frames on the video's own grid (the next frame starts on it) */
    if (handled)
      repeat_frame (self, end);
  }
  g_mutex_unlock (&self->lock);
  if (handled) {
    gst_event_unref (event);
    return TRUE;
  }
  /* nothing to fill with yet (no caps or no frame): pass it on */
  return gst_pad_push_event (audio ? self->asrc : self->vsrc, event);
}

static void
reset_branch (GstThAvSync *self, gboolean audio)
{
  if (audio) {
    self->audio_eos = FALSE;
    self->audio_end = GST_CLOCK_TIME_NONE;
    self->first_audio_rt = GST_CLOCK_TIME_NONE;
    self->fade_pending = TRUE;
  } else {
    self->video_eos = FALSE;
    self->video_end = GST_CLOCK_TIME_NONE;
    self->first_video_rt = GST_CLOCK_TIME_NONE;
  }
  self->finished = FALSE;
  self->final_end = GST_CLOCK_TIME_NONE;
}

static gboolean
gst_th_av_sync_sink_event (GstPad *pad, GstObject *parent, GstEvent *event)
{
  GstThAvSync *self = GST_TH_AV_SYNC (parent);
  gboolean audio = pad == self->asink;
  GstPad *srcpad = audio ? self->asrc : self->vsrc;

  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_CAPS: {
      GstCaps *caps;
      gboolean ok = TRUE;
      gst_event_parse_caps (event, &caps);
      g_mutex_lock (&self->lock);
      if (audio) {
        ok = gst_audio_info_from_caps (&self->audio_info, caps);
      } else {
        GstVideoInfo info;
        ok = gst_video_info_from_caps (&info, caps);
        if (ok) {
          self->fps_n = GST_VIDEO_INFO_FPS_N (&info);
          self->fps_d = GST_VIDEO_INFO_FPS_D (&info);
        }
      }
      g_mutex_unlock (&self->lock);
      if (!ok) {
        GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("Invalid %s caps", audio ? "audio" : "video"),
                           ("%" GST_PTR_FORMAT, caps));
        gst_event_unref (event);
        return FALSE;
      }
      break;
    }
    case GST_EVENT_SEGMENT: {
      const GstSegment *segment;
      gst_event_parse_segment (event, &segment);
      if (segment->format != GST_FORMAT_TIME) {
        GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("avsync needs TIME segments"), (NULL));
        gst_event_unref (event);
        return FALSE;
      }
      g_mutex_lock (&self->lock);
      *(audio ? &self->asegment : &self->vsegment) = *segment;
      g_mutex_unlock (&self->lock);
      break;
    }
    case GST_EVENT_GAP:
      return handle_gap (self, event, audio);
    case GST_EVENT_EOS:
      gst_event_unref (event);
      return handle_eos (self, audio);
    /* A flush (phonemesrc's barge-in) ends here: downstream the timeline goes on
     * unbroken. Passed on, it would empty the sticky segment of a muxer and
     * filesink would truncate its file (FLUSH_STOP rewinds it): Matroska and
     * WebM recordings lost their header at the first interrupt. */
    case GST_EVENT_FLUSH_START:
      gst_event_unref (event);
      return TRUE;
    case GST_EVENT_FLUSH_STOP:
      g_mutex_lock (&self->lock);
      reset_branch (self, audio);
      g_mutex_unlock (&self->lock);
      gst_event_unref (event);
      return TRUE;
    default:
      break;
  }
  return gst_pad_push_event (srcpad, event);
}

/* Each branch's queries go to its own upstream: the sinks then compensate the
 * video branch's lookahead through the latency they get. */
static gboolean
gst_th_av_sync_src_query (GstPad *pad, GstObject *parent, GstQuery *query)
{
  GstThAvSync *self = GST_TH_AV_SYNC (parent);
  return gst_pad_peer_query (pad == self->asrc ? self->asink : self->vsink, query);
}

static gboolean
gst_th_av_sync_sink_query (GstPad *pad, GstObject *parent, GstQuery *query)
{
  GstThAvSync *self = GST_TH_AV_SYNC (parent);
  if (GST_QUERY_IS_SERIALIZED (query) || GST_QUERY_TYPE (query) == GST_QUERY_CAPS
      || GST_QUERY_TYPE (query) == GST_QUERY_ACCEPT_CAPS || GST_QUERY_TYPE (query) == GST_QUERY_ALLOCATION)
    return gst_pad_peer_query (pad == self->asink ? self->asrc : self->vsrc, query);
  return gst_pad_query_default (pad, parent, query);
}

static GstIterator *
gst_th_av_sync_iterate_internal_links (GstPad *pad, GstObject *parent)
{
  GstThAvSync *self = GST_TH_AV_SYNC (parent);
  GstPad *other = pad == self->asink ? self->asrc : pad == self->asrc ? self->asink
                  : pad == self->vsink ? self->vsrc : self->vsink;
  GValue value = G_VALUE_INIT;
  GstIterator *it;

  g_value_init (&value, GST_TYPE_PAD);
  g_value_set_object (&value, other);
  it = gst_iterator_new_single (GST_TYPE_PAD, &value);
  g_value_unset (&value);
  return it;
}

/* ---- state and properties ------------------------------------------------ */

static void
reset (GstThAvSync *self)
{
  g_mutex_lock (&self->lock);
  reset_branch (self, TRUE);
  reset_branch (self, FALSE);
  self->audio_start = self->video_start = GST_CLOCK_TIME_NONE;
  self->fade_pending = FALSE;
  self->av_offset = 0;
  gst_audio_info_init (&self->audio_info);
  self->fps_n = 0;
  self->fps_d = 1;
  gst_segment_init (&self->asegment, GST_FORMAT_TIME);
  gst_segment_init (&self->vsegment, GST_FORMAT_TIME);
  gst_buffer_replace (&self->last_frame, NULL);
  self->stopping = FALSE;
  g_mutex_unlock (&self->lock);
}

static GstStateChangeReturn
gst_th_av_sync_change_state (GstElement *element, GstStateChange transition)
{
  GstThAvSync *self = GST_TH_AV_SYNC (element);
  GstStateChangeReturn ret;

  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED)
    reset (self);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) {
    /* the padding tasks stop waiting before the pads deactivate (which waits
     * for their streaming lock) */
    g_mutex_lock (&self->lock);
    self->stopping = TRUE;
    g_cond_broadcast (&self->progress);
    g_mutex_unlock (&self->lock);
  }
  ret = GST_ELEMENT_CLASS (parent_class)->change_state (element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) {
    gst_pad_stop_task (self->asrc);
    gst_pad_stop_task (self->vsrc);
    reset (self);
  }
  return ret;
}

static void
gst_th_av_sync_set_property (GObject *object, guint prop_id, const GValue *value,
                             GParamSpec *pspec)
{
  GstThAvSync *self = GST_TH_AV_SYNC (object);

  switch (prop_id) {
    case PROP_FADE:
      g_mutex_lock (&self->lock);
      self->fade = g_value_get_uint64 (value);
      g_mutex_unlock (&self->lock);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_th_av_sync_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstThAvSync *self = GST_TH_AV_SYNC (object);

  g_mutex_lock (&self->lock);
  switch (prop_id) {
    case PROP_FADE:
      g_value_set_uint64 (value, self->fade);
      break;
    case PROP_AV_OFFSET:
      g_value_set_int64 (value, self->av_offset);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  g_mutex_unlock (&self->lock);
}

static void
gst_th_av_sync_finalize (GObject *object)
{
  GstThAvSync *self = GST_TH_AV_SYNC (object);

  gst_buffer_replace (&self->last_frame, NULL);
  g_mutex_clear (&self->lock);
  g_cond_clear (&self->progress);
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_th_av_sync_class_init (GstThAvSyncClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);

  gobject_class->set_property = gst_th_av_sync_set_property;
  gobject_class->get_property = gst_th_av_sync_get_property;
  gobject_class->finalize = gst_th_av_sync_finalize;

  /**
   * GstThAvSync:fade:
   *
   * Length of the fade-in of the audio after a cut (a flush), in nanoseconds.
   */
  g_object_class_install_property (gobject_class, PROP_FADE,
      g_param_spec_uint64 ("fade", "Fade",
          "Fade-in of the audio after a cut (barge-in), in nanoseconds", 0, GST_SECOND,
          DEFAULT_FADE, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));
  /**
   * GstThAvSync:av-offset:
   *
   * Running time of the first video frame minus that of the first audio sample,
   * measured on the streams as they arrive (since the start or the last flush).
   */
  g_object_class_install_property (gobject_class, PROP_AV_OFFSET,
      g_param_spec_int64 ("av-offset", "A/V offset",
          "Measured: running time of the first video frame minus that of the first audio "
          "sample, ns (since the start or the last flush)", G_MININT64, G_MAXINT64, 0,
          G_PARAM_READABLE | G_PARAM_STATIC_STRINGS));

  gst_element_class_add_static_pad_template (element_class, &asink_template);
  gst_element_class_add_static_pad_template (element_class, &vsink_template);
  gst_element_class_add_static_pad_template (element_class, &asrc_template);
  gst_element_class_add_static_pad_template (element_class, &vsrc_template);
  gst_element_class_set_static_metadata (element_class, "Talking-head A/V sync",
      "Filter/Audio/Video/Talking head",
      "Delivers audio and video continuous (silence and repeated frames over gaps), "
      "ending together on the video frame grid, with a fade after a cut",
      "talkinghead developers");
  element_class->change_state = GST_DEBUG_FUNCPTR (gst_th_av_sync_change_state);
}

static GstPad *
make_pad (GstThAvSync *self, GstStaticPadTemplate *templ, const char *name)
{
  GstPad *pad = gst_pad_new_from_static_template (templ, name);
  GST_PAD_SET_PROXY_CAPS (pad);
  GST_PAD_SET_PROXY_ALLOCATION (pad);
  gst_pad_set_iterate_internal_links_function (pad,
      GST_DEBUG_FUNCPTR (gst_th_av_sync_iterate_internal_links));
  gst_element_add_pad (GST_ELEMENT (self), pad);
  return pad;
}

static void
gst_th_av_sync_init (GstThAvSync *self)
{
  g_mutex_init (&self->lock);
  g_cond_init (&self->progress);
  self->fade = DEFAULT_FADE;

  self->asink = make_pad (self, &asink_template, "asink");
  gst_pad_set_chain_function (self->asink, GST_DEBUG_FUNCPTR (gst_th_av_sync_audio_chain));
  self->vsink = make_pad (self, &vsink_template, "vsink");
  gst_pad_set_chain_function (self->vsink, GST_DEBUG_FUNCPTR (gst_th_av_sync_video_chain));
  self->asrc = make_pad (self, &asrc_template, "asrc");
  self->vsrc = make_pad (self, &vsrc_template, "vsrc");
  for (int i = 0; i < 2; i++) {
    GstPad *sink = i ? self->vsink : self->asink, *src = i ? self->vsrc : self->asrc;
    gst_pad_set_event_function (sink, GST_DEBUG_FUNCPTR (gst_th_av_sync_sink_event));
    gst_pad_set_query_function (sink, GST_DEBUG_FUNCPTR (gst_th_av_sync_sink_query));
    gst_pad_set_query_function (src, GST_DEBUG_FUNCPTR (gst_th_av_sync_src_query));
  }
  reset (self);
}
