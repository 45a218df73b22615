/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstspeakersrc.c: the background track of a speaker database as video. */

/**
 * SECTION:element-speakersrc
 * @title: speakersrc
 *
 * speakersrc plays the background frames of a speaker database (the recorded
 * head without its mouth motion, see lib/th-db.h) as raw video at the
 * database's frame rate and size, each frame with a #GstThPlacementMeta that
 * says where the mouth lies in it, so that mouthcompositor puts the chosen
 * mouth images in place however the head moves; where the database has the
 * frame's face outline (th_db_background_outline) the meta carries it too, and
 * mouthcompositor's mask stays inside the face (its outline-clip). The track loops forever (until
 * num-buffers or a seek's stop): by default it plays forwards, then backwards,
 * then forwards again (#GstThSpeakerSrc:loop-mode=ping-pong: 0 1 .. N-1 N-2 .. 1
 * 0 1 ..), so the head never jumps at the loop point; loop-mode=restart plays
 * 0 .. N-1 0 .. N-1 for tracks recorded with matching ends.
 *
 * Timestamps come from a frame counter (PTS of frame i = i * fps_d / fps_n s,
 * through gst_util_uint64_scale), so nothing drifts however long it runs; OFFSET
 * is the frame counter. Seeking (not live) restarts the counter at the seek
 * position and so picks the background frame of that time.
 *
 * The database stores RGB; the element converts it itself into the format that
 * downstream asks for: RGB (no conversion, the first choice), BGR, RGBA, BGRA,
 * RGBx, BGRx (alpha opaque), I420, YV12, NV12 or Y444 (the colorimetry of the
 * negotiated caps, BT.601 by default). Frames are kept once decoded and
 * converted, in the output format (up to 64 MiB of them: all of a 640x480
 * track of 84 frames in I420), so a loop decodes and converts each stored frame
 * once.
 *
 * With #GstThSpeakerSrc:is-live the element behaves like `videotestsrc
 * is-live=true`: no preroll, each frame goes out when the pipeline clock reaches
 * its timestamp (running time from PLAYING), and it answers the LATENCY query
 * with one frame.
 *
 * A missing or unreadable database, or one without background frames, fails
 * the change to PAUSED with an error message. The database may be
 * "random:UNITS[:SEED]": a generated test database (a plain drawn face, 25
 * identical background frames) whose units match unitselect's
 * "random:UNITS[:SEED]" table.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 speakersrc database=random:500 num-buffers=100 ! videoconvert ! autovideosink
 * ]| Four seconds of the background of a generated test speaker in a window.
 * |[
 * gst-launch-1.0 speakersrc database=speaker.thdb is-live=true ! video/x-raw,format=I420 ! videoconvert ! autovideosink
 * ]| The background track of a real speaker database, live, converted to I420 by
 * the source itself.
 * |[
 * gst-launch-1.0 speakersrc database=random:500 num-buffers=50 ! mouthcompositor database=random:500 name=m ! videoconvert ! autovideosink phonemesrc text="Hello world" name=s s.phonemes ! unitselect database=random:500 ! m.units s.audio ! fakesink
 * ]| The background with the selected mouths composited in (see mouthcompositor).
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstspeakersrc.h"

#include <string.h>
#include <gst/video/video.h>

#include "gstthdatabase.h"
#include "gstthplacementmeta.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_speaker_src_debug);
#define GST_CAT_DEFAULT gst_th_speaker_src_debug

#define DEFAULT_DATABASE NULL
#define DEFAULT_LOOP_MODE GST_TH_SPEAKER_SRC_LOOP_PING_PONG
#define DEFAULT_IS_LIVE FALSE
/* background frames kept in memory, converted to the output format, at most
 * (bytes; beyond it the other frames are decoded and converted each time) */
#define MAX_CACHE_BYTES (64u << 20)

enum {
  PROP_0,
  PROP_DATABASE,
  PROP_LOOP_MODE,
  PROP_IS_LIVE,
};

#define VIDEO_FORMATS "{ RGB, BGR, RGBA, BGRA, RGBx, BGRx, I420, YV12, NV12, Y444 }"

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (VIDEO_FORMATS)));

struct _GstThSpeakerSrc {
  GstPushSrc parent;

  /* properties, protected by the object lock */
  char *database;
  GstThSpeakerSrcLoopMode loop_mode;

  /* from start () to stop (): the database (immutable, any thread) */
  ThDb *db;
  guint n_frames_db;          /* background frames in the database */
  guint width, height;        /* background size, pixels */
  guint mouth_width, mouth_height;
  gint fps_n, fps_d;

  /* streaming thread (and set_caps, which runs in it) */
  GstVideoInfo info;          /* negotiated output */
  GstVideoInfo rgb_info;      /* a stored frame: packed RGB, stride 3 W */
  GstVideoConverter *convert; /* RGB -> info, NULL when info is RGB */
  guint8 **cache;             /* n_frames_db frames in the layout of info (NULL: not kept) */
  gsize cache_bytes;          /* kept in cache */
  guint8 *scratch;            /* one decoded RGB frame */
  guint64 n_frames;           /* next frame to produce */
};

GType
gst_th_speaker_src_loop_mode_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    { GST_TH_SPEAKER_SRC_LOOP_PING_PONG,
      "Forwards, then backwards, and so on: no jump at the loop point", "ping-pong" },
    { GST_TH_SPEAKER_SRC_LOOP_RESTART,
      "From the first frame again after the last (for tracks with matched ends)", "restart" },
    { 0, NULL, NULL },
  };

  if (g_once_init_enter (&type)) {
    GType t = g_enum_register_static ("GstThSpeakerSrcLoopMode", values);
    g_once_init_leave (&type, t);
  }
  return type;
}

#define gst_th_speaker_src_parent_class parent_class
G_DEFINE_TYPE (GstThSpeakerSrc, gst_th_speaker_src, GST_TYPE_PUSH_SRC);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (speakersrc, "speakersrc", GST_RANK_NONE,
    GST_TYPE_TH_SPEAKER_SRC,
    GST_DEBUG_CATEGORY_INIT (gst_th_speaker_src_debug, "speakersrc", 0,
        "talking-head background source");
    gst_th_placement_meta_get_info ());

/* ---- frames -------------------------------------------------------------- */

static GstClockTime
frame_time (GstThSpeakerSrc *self, guint64 frame)
{
  return gst_util_uint64_scale (frame, (guint64) self->fps_d * GST_SECOND, self->fps_n);
}

/* The stored frame shown as output frame FRAME. */
static guint
background_index (guint n, GstThSpeakerSrcLoopMode mode, guint64 frame)
{
  guint64 period, k;

  if (n <= 1)
    return 0;
  if (mode == GST_TH_SPEAKER_SRC_LOOP_RESTART)
    return (guint) (frame % n);
  period = 2 * (guint64) (n - 1);
  k = frame % period;
  return (guint) (k < n ? k : period - k);
}

/* Stored frame I as packed RGB, decoded into scratch. */
static const guint8 *
background_rgb (GstThSpeakerSrc *self, guint i, GError **error)
{
  if (!th_db_background_frame (self->db, i, self->scratch, NULL, error))
    return NULL;
  return self->scratch;
}

/* DATA (SIZE bytes in the layout of INFO) mapped as a video frame. */
static gboolean
map_bytes (GstVideoFrame *frame, const GstVideoInfo *info, guint8 *data, gsize size,
           GstMapFlags flags)
{
  GstBuffer *buf = gst_buffer_new_wrapped_full (flags & GST_MAP_WRITE ? 0
                                                : GST_MEMORY_FLAG_READONLY,
                                                data, size, 0, size, NULL, NULL);
  gboolean ok = gst_video_frame_map (frame, info, buf, flags);

  gst_buffer_unref (buf); /* the frame holds its own reference */
  return ok;
}

/* Keeps the output frame OUT of background frame I while the budget allows:
 * the track loops, so each frame is decoded and converted only once. */
static void
keep_frame (GstThSpeakerSrc *self, guint i, const GstVideoFrame *out)
{
  gsize size = GST_VIDEO_INFO_SIZE (&self->info);
  GstVideoFrame kept;
  guint8 *data;

  if (!self->cache || self->cache_bytes + size > MAX_CACHE_BYTES)
    return;
  data = g_malloc (size);
  if (!map_bytes (&kept, &self->info, data, size, GST_MAP_WRITE)) {
    g_free (data);
    return;
  }
  gst_video_frame_copy (&kept, out);
  gst_video_frame_unmap (&kept);
  self->cache[i] = data;
  self->cache_bytes += size;
}

/* Drops the kept frames (the output format changed, or stop). */
static void
clear_kept_frames (GstThSpeakerSrc *self)
{
  if (self->cache)
    for (guint i = 0; i < self->n_frames_db; i++)
      g_clear_pointer (&self->cache[i], g_free);
  self->cache_bytes = 0;
}

static GstFlowReturn
gst_th_speaker_src_fill (GstPushSrc *psrc, GstBuffer *buf)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (psrc);
  GstSegment *segment = &GST_BASE_SRC (psrc)->segment;
  GstThSpeakerSrcLoopMode mode;
  GstVideoFrame out, in;
  GstClockTime pts, next;
  const guint8 *rgb;
  GstBuffer *inbuf;
  GError *error = NULL;
  float placement[6];
  GstThPlacementMeta *meta;
  ThOutline outline;
  guint i;

  if (GST_VIDEO_INFO_FORMAT (&self->info) == GST_VIDEO_FORMAT_UNKNOWN) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL), ("format wasn't negotiated before fill"));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  pts = frame_time (self, self->n_frames);
  next = frame_time (self, self->n_frames + 1);
  if (GST_CLOCK_TIME_IS_VALID (segment->stop) && pts >= segment->stop)
    return GST_FLOW_EOS;

  GST_OBJECT_LOCK (self);
  mode = self->loop_mode;
  GST_OBJECT_UNLOCK (self);
  i = background_index (self->n_frames_db, mode, self->n_frames);

  if (!gst_video_frame_map (&out, &self->info, buf, GST_MAP_WRITE)) {
    GST_ELEMENT_ERROR (self, RESOURCE, WRITE, (NULL), ("could not map the output buffer"));
    return GST_FLOW_ERROR;
  }
  if (self->cache && self->cache[i]) {
    /* kept from an earlier loop, already in the output format */
    if (!map_bytes (&in, &self->info, self->cache[i], GST_VIDEO_INFO_SIZE (&self->info),
                    GST_MAP_READ)) {
      gst_video_frame_unmap (&out);
      GST_ELEMENT_ERROR (self, CORE, FAILED, (NULL), ("could not map a kept frame"));
      return GST_FLOW_ERROR;
    }
    gst_video_frame_copy (&out, &in);
    gst_video_frame_unmap (&in);
    goto done;
  }
  rgb = background_rgb (self, i, &error);
  if (!rgb) {
    gst_video_frame_unmap (&out);
    GST_ELEMENT_ERROR (self, STREAM, DECODE, ("Damaged background frame %u in the database", i),
                       ("%s", error->message));
    g_error_free (error);
    return GST_FLOW_ERROR;
  }
  if (!self->convert) {
    guint8 *dst = GST_VIDEO_FRAME_PLANE_DATA (&out, 0);
    gint stride = GST_VIDEO_FRAME_PLANE_STRIDE (&out, 0);
    for (guint y = 0; y < self->height; y++)
      memcpy (dst + (gsize) y * stride, rgb + (gsize) y * self->width * 3, self->width * 3);
  } else {
    inbuf = gst_buffer_new_wrapped_full (GST_MEMORY_FLAG_READONLY, (gpointer) rgb,
                                         self->rgb_info.size, 0, self->rgb_info.size, NULL, NULL);
    gst_video_frame_map (&in, &self->rgb_info, inbuf, GST_MAP_READ);
    gst_video_converter_frame (self->convert, &in, &out);
    gst_video_frame_unmap (&in);
    gst_buffer_unref (inbuf);
  }
  keep_frame (self, i, &out);
done:
  gst_video_frame_unmap (&out);

  th_db_background_placement (self->db, i, placement);
  meta = gst_buffer_add_th_placement_meta (buf, placement, self->mouth_width, self->mouth_height);
  /* where the face ends across the mouth window (databases with outlines) */
  if (meta && th_db_background_outline (self->db, i, &outline))
    gst_th_placement_meta_set_outline (meta, &outline);

  GST_BUFFER_PTS (buf) = pts;
  GST_BUFFER_DTS (buf) = GST_CLOCK_TIME_NONE;
  GST_BUFFER_DURATION (buf) = next - pts;
  GST_BUFFER_OFFSET (buf) = self->n_frames;
  GST_BUFFER_OFFSET_END (buf) = self->n_frames + 1;
  GST_LOG_OBJECT (self, "frame %" G_GUINT64_FORMAT " = background %u at %" GST_TIME_FORMAT,
                  self->n_frames, i, GST_TIME_ARGS (pts));
  self->n_frames++;
  return GST_FLOW_OK;
}

/* ---- negotiation --------------------------------------------------------- */

static GstCaps *
gst_th_speaker_src_get_caps (GstBaseSrc *bsrc, GstCaps *filter)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);
  GstCaps *caps = gst_pad_get_pad_template_caps (GST_BASE_SRC_PAD (bsrc));

  if (self->db) {
    caps = gst_caps_make_writable (caps);
    gst_caps_set_simple (caps, "width", G_TYPE_INT, (gint) self->width,
                         "height", G_TYPE_INT, (gint) self->height,
                         "framerate", GST_TYPE_FRACTION, self->fps_n, self->fps_d,
                         "pixel-aspect-ratio", GST_TYPE_FRACTION, 1, 1, NULL);
  }
  if (filter) {
    GstCaps *tmp = gst_caps_intersect_full (filter, caps, GST_CAPS_INTERSECT_FIRST);
    gst_caps_unref (caps);
    caps = tmp;
  }
  return caps;
}

static gboolean
gst_th_speaker_src_set_caps (GstBaseSrc *bsrc, GstCaps *caps)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);
  GstVideoInfo info;

  if (!gst_video_info_from_caps (&info, caps)) {
    GST_ERROR_OBJECT (self, "invalid caps %" GST_PTR_FORMAT, caps);
    return FALSE;
  }
  g_clear_pointer (&self->convert, gst_video_converter_free);
  clear_kept_frames (self);
  if (GST_VIDEO_INFO_FORMAT (&info) != GST_VIDEO_FORMAT_RGB) {
    /* the converter wants both sides at one rate and interlacing */
    self->rgb_info.fps_n = info.fps_n;
    self->rgb_info.fps_d = info.fps_d;
    self->rgb_info.interlace_mode = info.interlace_mode;
    self->convert = gst_video_converter_new (&self->rgb_info, &info, NULL);
    if (!self->convert) {
      GST_ERROR_OBJECT (self, "cannot convert RGB into %" GST_PTR_FORMAT, caps);
      return FALSE;
    }
  }
  self->info = info;
  GST_INFO_OBJECT (self, "output %" GST_PTR_FORMAT, caps);
  return TRUE;
}

/* Like videotestsrc: a pool of the negotiated size, video meta where allowed. */
static gboolean
gst_th_speaker_src_decide_allocation (GstBaseSrc *bsrc, GstQuery *query)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);
  GstBufferPool *pool = NULL;
  guint size, min = 0, max = 0;
  GstStructure *config;
  GstCaps *caps = NULL;
  gboolean update = gst_query_get_n_allocation_pools (query) > 0;

  if (update) {
    gst_query_parse_nth_allocation_pool (query, 0, &pool, &size, &min, &max);
    size = MAX (size, (guint) self->info.size);
  } else {
    size = self->info.size;
  }
  if (!pool)
    pool = gst_video_buffer_pool_new ();
  config = gst_buffer_pool_get_config (pool);
  gst_query_parse_allocation (query, &caps, NULL);
  gst_buffer_pool_config_set_params (config, caps, size, min, max);
  if (gst_query_find_allocation_meta (query, GST_VIDEO_META_API_TYPE, NULL))
    gst_buffer_pool_config_add_option (config, GST_BUFFER_POOL_OPTION_VIDEO_META);
  gst_buffer_pool_set_config (pool, config);
  if (update)
    gst_query_set_nth_allocation_pool (query, 0, pool, size, min, max);
  else
    gst_query_add_allocation_pool (query, pool, size, min, max);
  gst_object_unref (pool);
  return GST_BASE_SRC_CLASS (parent_class)->decide_allocation (bsrc, query);
}

/* ---- timing, seeking, queries -------------------------------------------- */

static void
gst_th_speaker_src_get_times (GstBaseSrc *bsrc, GstBuffer *buf, GstClockTime *start,
                              GstClockTime *end)
{
  /* live: sync on the frame's timestamp */
  if (gst_base_src_is_live (bsrc) && GST_BUFFER_PTS_IS_VALID (buf)) {
    *start = GST_BUFFER_PTS (buf);
    *end = GST_BUFFER_DURATION_IS_VALID (buf) ? *start + GST_BUFFER_DURATION (buf)
                                              : GST_CLOCK_TIME_NONE;
  } else {
    *start = *end = GST_CLOCK_TIME_NONE;
  }
}

static gboolean
gst_th_speaker_src_is_seekable (GstBaseSrc *bsrc)
{
  return !gst_base_src_is_live (bsrc);
}

static gboolean
gst_th_speaker_src_do_seek (GstBaseSrc *bsrc, GstSegment *segment)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);

  if (segment->rate < 0) {
    GST_WARNING_OBJECT (self, "reverse playback is not supported");
    return FALSE;
  }
  segment->time = segment->start;
  /* the first frame that starts at or after the position */
  self->n_frames = self->fps_n > 0
                   ? gst_util_uint64_scale_ceil (segment->position, self->fps_n,
                                                 (guint64) self->fps_d * GST_SECOND)
                   : 0;
  return TRUE;
}

static gboolean
gst_th_speaker_src_query (GstBaseSrc *bsrc, GstQuery *query)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);

  if (GST_QUERY_TYPE (query) == GST_QUERY_LATENCY) {
    /* one frame, like videotestsrc; known once the database is open */
    if (self->db && self->fps_n > 0) {
      gst_query_set_latency (query, gst_base_src_is_live (bsrc), frame_time (self, 1),
                             GST_CLOCK_TIME_NONE);
      return TRUE;
    }
    return FALSE;
  }
  return GST_BASE_SRC_CLASS (parent_class)->query (bsrc, query);
}

/* ---- state --------------------------------------------------------------- */

static void
free_frames (GstThSpeakerSrc *self)
{
  clear_kept_frames (self);
  g_clear_pointer (&self->cache, g_free);
  g_clear_pointer (&self->scratch, g_free);
}

static gboolean
gst_th_speaker_src_start (GstBaseSrc *bsrc)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);
  g_autofree char *database = NULL;
  GError *error = NULL;
  guint fps_n, fps_d;
  gsize frame_size;

  GST_OBJECT_LOCK (self);
  database = g_strdup (self->database);
  GST_OBJECT_UNLOCK (self);

  /* one database per pipeline: shared with the other elements on it */
  self->db = gst_th_database_acquire (GST_ELEMENT (self), database, TRUE, &error);
  if (!self->db) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
                       ("Could not open the speaker database: %s", error->message),
                       ("database \"%s\"", database ? database : "(none)"));
    g_error_free (error);
    return FALSE;
  }
  self->n_frames_db = th_db_n_background_frames (self->db);
  th_db_background_size (self->db, &self->width, &self->height);
  th_db_mouth_size (self->db, &self->mouth_width, &self->mouth_height);
  th_db_fps (self->db, &fps_n, &fps_d);
  if (self->n_frames_db == 0 || self->width == 0 || self->height == 0) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
                       ("The speaker database \"%s\" has no background frames", database),
                       ("speakersrc plays the database's background track; use another "
                        "background (videotestsrc, a camera) with mouthcompositor's placement "
                        "properties"));
    g_clear_pointer (&self->db, th_db_unref);
    return FALSE;
  }
  if (fps_n == 0 || fps_d == 0 || fps_n > G_MAXINT || fps_d > G_MAXINT) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
                       ("The speaker database \"%s\" has an invalid frame rate", database),
                       ("%u/%u", fps_n, fps_d));
    g_clear_pointer (&self->db, th_db_unref);
    return FALSE;
  }
  self->fps_n = (gint) fps_n;
  self->fps_d = (gint) fps_d;

  gst_video_info_set_format (&self->rgb_info, GST_VIDEO_FORMAT_RGB, self->width, self->height);
  self->rgb_info.stride[0] = (gint) self->width * 3;
  self->rgb_info.size = (gsize) self->width * self->height * 3;
  frame_size = self->rgb_info.size;
  self->cache = g_new0 (guint8 *, self->n_frames_db);
  self->cache_bytes = 0;
  self->scratch = g_malloc (frame_size);
  gst_video_info_init (&self->info);
  self->n_frames = 0;
  GST_INFO_OBJECT (self, "%u background frames of %ux%u at %u/%u fps from %s", self->n_frames_db,
                   self->width, self->height, fps_n, fps_d, database);
  return TRUE;
}

static gboolean
gst_th_speaker_src_stop (GstBaseSrc *bsrc)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (bsrc);

  g_clear_pointer (&self->convert, gst_video_converter_free);
  free_frames (self);
  g_clear_pointer (&self->db, th_db_unref);
  gst_video_info_init (&self->info);
  return TRUE;
}

/* ---- properties ---------------------------------------------------------- */

static void
gst_th_speaker_src_set_property (GObject *object, guint prop_id, const GValue *value,
                                 GParamSpec *pspec)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (object);

  switch (prop_id) {
    case PROP_DATABASE:
      GST_OBJECT_LOCK (self);
      g_free (self->database);
      self->database = g_value_dup_string (value);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_LOOP_MODE:
      GST_OBJECT_LOCK (self);
      self->loop_mode = g_value_get_enum (value);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_IS_LIVE:
      gst_base_src_set_live (GST_BASE_SRC (self), g_value_get_boolean (value));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_th_speaker_src_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (object);

  switch (prop_id) {
    case PROP_DATABASE:
      GST_OBJECT_LOCK (self);
      g_value_set_string (value, self->database);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_LOOP_MODE:
      GST_OBJECT_LOCK (self);
      g_value_set_enum (value, self->loop_mode);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_IS_LIVE:
      g_value_set_boolean (value, gst_base_src_is_live (GST_BASE_SRC (self)));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_th_speaker_src_finalize (GObject *object)
{
  GstThSpeakerSrc *self = GST_TH_SPEAKER_SRC (object);

  g_clear_pointer (&self->convert, gst_video_converter_free);
  free_frames (self);
  g_clear_pointer (&self->db, th_db_unref);
  g_free (self->database);
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_th_speaker_src_class_init (GstThSpeakerSrcClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseSrcClass *basesrc_class = GST_BASE_SRC_CLASS (klass);
  GstPushSrcClass *pushsrc_class = GST_PUSH_SRC_CLASS (klass);
  const guint flags = G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS;

  gobject_class->set_property = gst_th_speaker_src_set_property;
  gobject_class->get_property = gst_th_speaker_src_get_property;
  gobject_class->finalize = gst_th_speaker_src_finalize;

  /**
   * GstThSpeakerSrc:database:
   *
   * The speaker database whose background track is played: a database file, or
   * random:UNITS[:SEED] for a generated test database.
   */
  g_object_class_install_property (gobject_class, PROP_DATABASE,
      g_param_spec_string ("database", "Database",
          "Speaker database file, or random:UNITS[:SEED] for a generated test database",
          DEFAULT_DATABASE, flags | GST_PARAM_MUTABLE_READY));
  /**
   * GstThSpeakerSrc:loop-mode:
   *
   * How the track continues after its last frame: ping-pong (backwards, so the
   * head never jumps) or restart (for tracks whose ends match).
   */
  g_object_class_install_property (gobject_class, PROP_LOOP_MODE,
      g_param_spec_enum ("loop-mode", "Loop mode",
          "How the background track loops: ping-pong (no jump) or restart",
          GST_TYPE_TH_SPEAKER_SRC_LOOP_MODE, DEFAULT_LOOP_MODE,
          flags | GST_PARAM_MUTABLE_PLAYING));
  /**
   * GstThSpeakerSrc:is-live:
   *
   * Whether to act as a live source (frames paced by the pipeline clock).
   */
  g_object_class_install_property (gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean ("is-live", "Is live", "Whether to act as a live source",
          DEFAULT_IS_LIVE, flags | GST_PARAM_MUTABLE_READY));

  gst_element_class_add_static_pad_template (element_class, &src_template);
  gst_element_class_set_static_metadata (element_class, "Talking-head background source",
      "Source/Video/Talking head",
      "Plays the background track of a speaker database, looping without a jump, each "
      "frame with its mouth placement",
      "talkinghead developers");
  gst_type_mark_as_plugin_api (GST_TYPE_TH_SPEAKER_SRC_LOOP_MODE, 0);

  basesrc_class->get_caps = GST_DEBUG_FUNCPTR (gst_th_speaker_src_get_caps);
  basesrc_class->set_caps = GST_DEBUG_FUNCPTR (gst_th_speaker_src_set_caps);
  basesrc_class->decide_allocation = GST_DEBUG_FUNCPTR (gst_th_speaker_src_decide_allocation);
  basesrc_class->get_times = GST_DEBUG_FUNCPTR (gst_th_speaker_src_get_times);
  basesrc_class->is_seekable = GST_DEBUG_FUNCPTR (gst_th_speaker_src_is_seekable);
  basesrc_class->do_seek = GST_DEBUG_FUNCPTR (gst_th_speaker_src_do_seek);
  basesrc_class->query = GST_DEBUG_FUNCPTR (gst_th_speaker_src_query);
  basesrc_class->start = GST_DEBUG_FUNCPTR (gst_th_speaker_src_start);
  basesrc_class->stop = GST_DEBUG_FUNCPTR (gst_th_speaker_src_stop);
  pushsrc_class->fill = GST_DEBUG_FUNCPTR (gst_th_speaker_src_fill);
}

static void
gst_th_speaker_src_init (GstThSpeakerSrc *self)
{
  self->loop_mode = DEFAULT_LOOP_MODE;
  gst_video_info_init (&self->info);
  gst_base_src_set_format (GST_BASE_SRC (self), GST_FORMAT_TIME);
  gst_base_src_set_live (GST_BASE_SRC (self), DEFAULT_IS_LIVE);
}
