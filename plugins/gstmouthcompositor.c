/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstmouthcompositor.c: the mouth compositor of the talking head. */

/**
 * SECTION:element-mouthcompositor
 * @title: mouthcompositor
 *
 * mouthcompositor puts the mouth images that unitselect chose into a background
 * video of the speaker. It has two always sink pads:
 *
 * - `video`: the background, any raw video in I420, YV12, NV12, NV21, Y42B, Y444,
 *   YUY2, UYVY, RGBA, BGRA, ARGB, ABGR, RGBx, BGRx, xRGB, xBGR, RGB or BGR. Frames
 *   from speakersrc carry a #GstThPlacementMeta that says where the mouth lies in
 *   each of them; frames without one (videotestsrc, a camera) get the placement of
 *   the #GstThMouthCompositor:mouth-x, #GstThMouthCompositor:mouth-y,
 *   #GstThMouthCompositor:mouth-width, #GstThMouthCompositor:mouth-height and
 *   #GstThMouthCompositor:mouth-angle properties.
 * - `units`: application/x-th-mouth-units with a framerate (unitselect's output):
 *   one unit record per frame (lib/th-stream.h).
 *
 * The source pad `src` has the caps of the video pad: the frames are changed in
 * place, in their own format (no conversion; the mouth image is converted into
 * the frame's colour space with the matrix and range of its caps), and keep their
 * metas.
 *
 * For each background frame the element takes the unit whose time span contains
 * the middle of the frame (so units and video may run at different rates),
 * decodes the unit's normalized mouth image from the #GstThMouthCompositor:database
 * (an LRU cache of #GstThMouthCompositor:cache-size decoded images), warps it with
 * the placement in one resampling (#GstThMouthCompositor:kernel, bicubic by
 * default; a 1:1 placement at a whole-pixel offset copies the image exactly) and
 * blends it in under an elliptical mask inscribed in the mouth image, with a soft
 * edge #GstThMouthCompositor:feather pixels wide. Where the placement meta also
 * carries the face's outline, and where the database knows the pasted unit's
 * own, the mask ends inside them (#GstThMouthCompositor:outline-clip): a wide
 * mouth window never pastes over a jaw line.
 * With #GstThMouthCompositor:sharpness-match (the default) the patch's fine
 * detail is first matched to the background's over the border ring of the mask
 * (its outer max (feather, 2) + 1 pixels, the skin around the mouth): an unsharp
 * mask whose amount makes the Laplacian energy of the patch's luma there equal
 * to the background's (never a blur, at most 2.5 times the detail), which puts
 * back what resampling took, so the mouth is as sharp in the face as recorded.
 * With #GstThMouthCompositor:color-match (the default) the patch is then
 * matched to the background, per colour channel of the frame's format: its
 * contrast is scaled by the ratio of the standard deviations of background and
 * patch over the same ring (the gain bounded to 2/3 .. 3/2), then the difference
 * that remains on the mask's edge is interpolated into the patch as a smooth
 * membrane (pull-push, as in seamless cloning) and added: this matches the
 * means, the shading and even a background that changes along the edge, so no
 * seam shows. (In the other order the membrane would carry the background's own
 * grain into the ring and the detail would be matched short.)
 * Subsampled chroma is blended with the mean mask and premultiplied patch colour
 * of the pixels it covers. The pixel algorithms are plain C over planes in lib/
 * (th-patch, th-warp, th-color-match, th-sharpness, th-blend); this element maps
 * the frames.
 *
 * The decoded-image cache has its own lock; the database is immutable and
 * shared; everything else belongs to the aggregator's streaming thread.
 *
 * ## Rest
 * Every frame without a speaking unit shows the database's rest mouth: rest
 * units (TH_UNIT_REST, silence), GAP events, holes in the units stream, units
 * too late, and the frames after the units' end with
 * #GstThMouthCompositor:keep-background. The rest mouth is one unit of the
 * database recorded at rest: a run of consecutive frames of silence with closed
 * lips (th_db_rest_run in lib/th-rest-unit.h, the same for every run on the same
 * file), played forth and back by the frame's number so the mouth keeps the
 * recording's own small movements and camera noise (a still image in a moving
 * face gives the paste away), composited like any other unit, so the background
 * take's own mouth, which may be speaking, never shows. With #GstThMouthCompositor:rest-mouth=false those frames keep the
 * background unchanged instead.
 *
 * ## Timing
 * Like cccombiner, the element waits for the unit of each frame. When none has
 * come by the frame's deadline (live pipelines; the element adds one frame of
 * latency to what upstream reports, unitselect's lookahead included) the unit
 * shown last is held for up to two more frames, then the rest mouth is shown.
 * Units that come too late are dropped. A hole in the units stream (the next unit
 * starts after the frame) shows the rest mouth.
 *
 * ## End of stream
 * The output ends when the video ends, or once the units have ended and every
 * unit has been shown (the video may be an endless loop of speakersrc): the
 * frames of the background after the last unit are dropped and EOS goes out.
 * With #GstThMouthCompositor:keep-background the background goes on with the rest
 * mouth after the units' EOS, until the video ends.
 *
 * ## Alpha
 * With #GstThMouthCompositor:alpha the video pad accepts only RGBA, BGRA, ARGB
 * and ABGR, and the output's alpha channel is the blend mask: 0 (transparent) on
 * the background, 255 on the mouth patch, soft in between, so that the mouth
 * alone can be laid over another rendering of the face by a downstream
 * compositor (the rest mouth too). The colour channels are those of the normal
 * output.
 *
 * ## Errors
 * A missing or unreadable database fails the change to PAUSED. Units caps
 * without a framerate, video caps in another format (or without alpha when
 * #GstThMouthCompositor:alpha is set) fail negotiation; a unit that is not in the
 * database (unitselect and mouthcompositor were given different databases) is a
 * stream error; a damaged mouth image is a warning and that frame shows the rest
 * mouth (a damaged rest image: the background).
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 speakersrc database=random:500 ! mouthcompositor name=m database=random:500 ! videoconvert ! autovideosink phonemesrc text="Hello world, I am a talking head." name=s s.phonemes ! unitselect database=random:500 ! m.units s.audio ! fakesink
 * ]| A generated test speaker saying a sentence (run with a real database
 * file instead of random:500 for a real speaker). The output ends with the
 * sentence.
 * |[
 * gst-launch-1.0 videotestsrc pattern=smpte num-buffers=100 ! video/x-raw,format=I420,width=640,height=480 ! mouthcompositor name=m database=random:500 mouth-x=320 mouth-y=360 mouth-width=192 debug-overlay=true ! videoconvert ! autovideosink phonemesrc text="Testing one two three" name=s s.phonemes ! unitselect database=random:500 ! m.units s.audio ! fakesink
 * ]| Mouths on a test pattern, placed by the properties, with the debug overlay
 * (unit, sequence and frame, phoneme, viseme, target and concatenation cost).
 * |[
 * gst-launch-1.0 speakersrc database=random:500 ! video/x-raw,format=RGBA ! mouthcompositor name=m database=random:500 alpha=true ! videoconvert ! pngenc ! multifilesink location=mouth-%05d.png phonemesrc text="Only the mouth" name=s s.phonemes ! unitselect database=random:500 ! m.units s.audio ! fakesink
 * ]| The mouth alone on a transparent background, as PNG files.
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstmouthcompositor.h"

#include <math.h>
#include <string.h>
#include <gst/video/video.h>

#include "gstthdatabase.h"
#include "gstthplacementmeta.h"
#include "th-blend.h"
#include "th-jaw-warp.h"
#include "th-color-match.h"
#include "th-patch.h"
#include "th-phoneme.h"
#include "th-rest-unit.h"
#include "th-sharpness.h"
#include "th-stream.h"
#include "th-warp.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_mouth_compositor_debug);
#define GST_CAT_DEFAULT gst_th_mouth_compositor_debug

#define DEFAULT_DATABASE NULL
#define DEFAULT_MOUTH_X -1.0
#define DEFAULT_MOUTH_Y -1.0
#define DEFAULT_MOUTH_WIDTH -1.0
#define DEFAULT_MOUTH_HEIGHT -1.0
#define DEFAULT_MOUTH_ANGLE 0.0
#define DEFAULT_FEATHER 4.0
#define DEFAULT_COLOR_MATCH TRUE
#define DEFAULT_ALPHA FALSE
#define DEFAULT_DEBUG_OVERLAY FALSE
#define DEFAULT_KEEP_BACKGROUND FALSE
#define DEFAULT_CACHE_SIZE 256
#define DEFAULT_KERNEL GST_TH_MOUTH_COMPOSITOR_KERNEL_BICUBIC
#define DEFAULT_SHARPNESS_MATCH TRUE
#define DEFAULT_REST_MOUTH TRUE
#define DEFAULT_JOIN_BLEND 0.5
#define DEFAULT_OUTLINE_CLIP TRUE
#define DEFAULT_JAW_FOLLOW TRUE

/* frames a unit is held when the next one is late (live) */
#define MAX_HOLD_FRAMES 2
#define FALLBACK_FRAME_DURATION (40 * GST_MSECOND)

enum {
  PROP_0,
  PROP_DATABASE,
  PROP_MOUTH_X,
  PROP_MOUTH_Y,
  PROP_MOUTH_WIDTH,
  PROP_MOUTH_HEIGHT,
  PROP_MOUTH_ANGLE,
  PROP_FEATHER,
  PROP_COLOR_MATCH,
  PROP_ALPHA,
  PROP_DEBUG_OVERLAY,
  PROP_KEEP_BACKGROUND,
  PROP_CACHE_SIZE,
  PROP_KERNEL,
  PROP_SHARPNESS_MATCH,
  PROP_REST_MOUTH,
  PROP_JOIN_BLEND,
  PROP_OUTLINE_CLIP,
  PROP_JAW_FOLLOW,
};

#define VIDEO_FORMATS \
  "{ I420, YV12, NV12, NV21, Y42B, Y444, YUY2, UYVY, RGBA, BGRA, ARGB, ABGR, " \
  "RGBx, BGRx, xRGB, xBGR, RGB, BGR }"
#define ALPHA_FORMATS "{ RGBA, BGRA, ARGB, ABGR }"

static GstStaticPadTemplate video_template = GST_STATIC_PAD_TEMPLATE ("video",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (VIDEO_FORMATS)));

static GstStaticPadTemplate units_template = GST_STATIC_PAD_TEMPLATE ("units",
    GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS (TH_MOUTH_UNITS_CAPS_NAME ", framerate = (fraction) [ 1/1, 1000/1 ]"));

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (VIDEO_FORMATS)));

/* A decoded mouth image in the LRU cache. */
typedef struct {
  guint unit;
  guint8 *rgb;
  GList link;   /* in lru, data = the entry */
} CachedMouth;

typedef enum {
  UNIT_FOUND,     /* a unit (or the rest mouth) for the frame */
  UNIT_NEED_DATA, /* wait for the units pad */
  UNIT_ENDED,     /* the units are over: end the output */
} UnitChoice;

struct _GstThMouthCompositor {
  GstAggregator parent;

  GstAggregatorPad *video_pad, *units_pad;

  /* properties, protected by the object lock */
  char *database;
  double mouth_x, mouth_y, mouth_width, mouth_height; /* frame pixels, < 0: automatic */
  double mouth_angle;                                 /* degrees, clockwise on screen */
  double feather;                                     /* frame pixels */
  gboolean color_match, alpha, debug_overlay, keep_background;
  guint cache_size;                                   /* decoded images kept */
  GstThMouthCompositorKernel kernel;                  /* of the warp */
  gboolean sharpness_match, rest_mouth;
  double join_blend;                                  /* 0 .. 1 */
  gboolean outline_clip;                              /* mask inside the meta's outline */
  gboolean jaw_follow;                                /* the background's chin to the unit's */
  GByteArray *jaw_scratch;                            /* th_jaw_warp_apply's copy */

  /* from start () to stop (): the database (immutable, any thread) */
  ThDb *db;
  guint n_units;
  guint mouth_w, mouth_h;     /* the database's mouth images, pixels */

  /* the decoded mouth images, protected by cache_lock */
  GMutex cache_lock;
  GHashTable *cache;          /* unit -> CachedMouth */
  GQueue lru;                 /* most recently used first */

  /* streaming (the aggregator's source pad task) */
  GstVideoInfo info;          /* of the video pad, valid when have_info */
  gboolean have_info;
  gboolean alpha_out;         /* alpha latched at READY -> PAUSED */
  ThColorTransform color;     /* RGB -> the video's components */
  float luma[3];              /* the video's luma from its components */
  gint units_fps_n, units_fps_d;
  ThMouthUnitRecord unit;     /* the unit of the frame being made */
  gboolean have_shown;        /* the last frame showed a unit (not the rest mouth) */
  ThMouthUnitRecord shown;    /* that unit */
  guint held;                 /* frames it was held since its end (units late) */
  guint8 *mouth_rgb;          /* the mouth image being drawn, 3 W H */
  guint8 *join_rgb;           /* the other image of a join, 3 W H */
  guint last_drawn;           /* the unit drawn on the last frame, G_MAXUINT: none */
  ThPatch patch;
  gboolean have_rest;         /* the rest run chosen (in start ()) */
  guint rest_first, rest_n;   /* th_db_rest_run of the database */
};

G_STATIC_ASSERT ((int) GST_TH_MOUTH_COMPOSITOR_KERNEL_BILINEAR == (int) TH_WARP_BILINEAR);
G_STATIC_ASSERT ((int) GST_TH_MOUTH_COMPOSITOR_KERNEL_BICUBIC == (int) TH_WARP_BICUBIC);
G_STATIC_ASSERT ((int) GST_TH_MOUTH_COMPOSITOR_KERNEL_LANCZOS3 == (int) TH_WARP_LANCZOS3);

GType
gst_th_mouth_compositor_kernel_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    { GST_TH_MOUTH_COMPOSITOR_KERNEL_BILINEAR,
      "Bilinear: 2x2 taps, soft (a half-pixel shift halves the finest detail)", "bilinear" },
    { GST_TH_MOUTH_COMPOSITOR_KERNEL_BICUBIC,
      "Bicubic (Catmull-Rom, Keys a=-0.5): 4x4 taps, sharp", "bicubic" },
    { GST_TH_MOUTH_COMPOSITOR_KERNEL_LANCZOS3,
      "Lanczos-3: 6x6 taps, the sharpest, slowest", "lanczos3" },
    { 0, NULL, NULL },
  };

  if (g_once_init_enter (&type)) {
    GType t = g_enum_register_static ("GstThMouthCompositorKernel", values);
    g_once_init_leave (&type, t);
  }
  return type;
}

#define gst_th_mouth_compositor_parent_class parent_class
G_DEFINE_TYPE (GstThMouthCompositor, gst_th_mouth_compositor, GST_TYPE_AGGREGATOR);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (mouthcompositor, "mouthcompositor", GST_RANK_NONE,
    GST_TYPE_TH_MOUTH_COMPOSITOR,
    GST_DEBUG_CATEGORY_INIT (gst_th_mouth_compositor_debug, "mouthcompositor", 0,
        "talking-head mouth compositor");
    gst_th_placement_meta_get_info ());

/* ---- mouth image cache ---------------------------------------------------- */

static void
cached_mouth_free (gpointer data)
{
  CachedMouth *entry = data;

  g_free (entry->rgb);
  g_free (entry);
}

static void
cache_clear (GstThMouthCompositor *self)
{
  g_mutex_lock (&self->cache_lock);
  g_queue_init (&self->lru);
  g_hash_table_remove_all (self->cache);
  g_mutex_unlock (&self->cache_lock);
}

/* Copies unit U's mouth image into OUT, decoding it when it is not cached. */
static gboolean
get_mouth (GstThMouthCompositor *self, guint u, guint8 *out, GError **error)
{
  gsize size = (gsize) self->mouth_w * self->mouth_h * 3;
  CachedMouth *entry;
  guint max;

  g_mutex_lock (&self->cache_lock);
  entry = g_hash_table_lookup (self->cache, GUINT_TO_POINTER (u));
  if (entry) {
    g_queue_unlink (&self->lru, &entry->link);
    g_queue_push_head_link (&self->lru, &entry->link);
    memcpy (out, entry->rgb, size);
    g_mutex_unlock (&self->cache_lock);
    return TRUE;
  }
  g_mutex_unlock (&self->cache_lock);

  /* decode outside the lock: th_db_mouth_image is thread-safe */
  if (!th_db_mouth_image (self->db, u, out, error))
    return FALSE;

  GST_OBJECT_LOCK (self);
  max = self->cache_size;
  GST_OBJECT_UNLOCK (self);

  g_mutex_lock (&self->cache_lock);
  if (max > 0 && !g_hash_table_contains (self->cache, GUINT_TO_POINTER (u))) {
    while (self->lru.length >= max) {
      GList *last = g_queue_pop_tail_link (&self->lru);
      CachedMouth *old = last->data;
      g_hash_table_remove (self->cache, GUINT_TO_POINTER (old->unit));
    }
    entry = g_new0 (CachedMouth, 1);
    entry->unit = u;
    entry->rgb = g_memdup2 (out, size);
    entry->link.data = entry;
    g_queue_push_head_link (&self->lru, &entry->link);
    g_hash_table_insert (self->cache, GUINT_TO_POINTER (u), entry);
  }
  g_mutex_unlock (&self->cache_lock);
  return TRUE;
}

/* ---- placement ------------------------------------------------------------ */

/* The placement of the properties: the mouth image centred on (mouth-x,
 * mouth-y), scaled to mouth-width x mouth-height and turned by mouth-angle.
 * Automatic values: the centre at (W/2, 2H/3), a width of W/4, the height from
 * the mouth image's aspect. */
static void
placement_from_properties (GstThMouthCompositor *self, float affine[6])
{
  double W = GST_VIDEO_INFO_WIDTH (&self->info), H = GST_VIDEO_INFO_HEIGHT (&self->info);
  double mw = self->mouth_w, mh = self->mouth_h;
  double cx, cy, w, h, a, sx, sy, c, s;

  GST_OBJECT_LOCK (self);
  cx = self->mouth_x >= 0 ? self->mouth_x : W / 2;
  cy = self->mouth_y >= 0 ? self->mouth_y : H * 2 / 3;
  w = self->mouth_width > 0 ? self->mouth_width : W / 4;
  h = self->mouth_height > 0 ? self->mouth_height : w * mh / mw;
  a = self->mouth_angle * G_PI / 180.0;
  GST_OBJECT_UNLOCK (self);

  sx = w / mw;
  sy = h / mh;
  c = cos (a);
  s = sin (a);
  /* x' = R S (x - m/2) + centre */
  affine[0] = (float) (c * sx);
  affine[1] = (float) (-s * sy);
  affine[3] = (float) (s * sx);
  affine[4] = (float) (c * sy);
  affine[2] = (float) (cx - affine[0] * mw / 2 - affine[1] * mh / 2);
  affine[5] = (float) (cy - affine[3] * mw / 2 - affine[4] * mh / 2);
}

/* The placement of BUF: its meta (scaled from the meta's mouth image size to
 * the database's), or the properties'. Returns whether the meta has the face's
 * outline too: then *OUTLINE is it, in the database's mouth image pixels. */
static gboolean
frame_placement (GstThMouthCompositor *self, GstBuffer *buf, float affine[6],
                 ThOutline *outline)
{
  GstThPlacementMeta *meta = gst_buffer_get_th_placement_meta (buf);

  if (meta && meta->mouth_width > 0 && meta->mouth_height > 0) {
    float kx = (float) meta->mouth_width / self->mouth_w;
    float ky = (float) meta->mouth_height / self->mouth_h;
    affine[0] = meta->affine[0] * kx;
    affine[1] = meta->affine[1] * ky;
    affine[2] = meta->affine[2];
    affine[3] = meta->affine[3] * kx;
    affine[4] = meta->affine[4] * ky;
    affine[5] = meta->affine[5];
    if (!meta->has_outline)
      return FALSE;
    /* u in the meta's mouth pixels; the rows are fractions of the height */
    for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
      outline->left[k] = meta->outline.left[k] / kx;
      outline->right[k] = meta->outline.right[k] / kx;
    }
    outline->chin_u = meta->outline.chin_u / kx;
    outline->chin_v = meta->outline.chin_v / ky;
    return TRUE;
  }
  placement_from_properties (self, affine);
  return FALSE;
}

/* ---- colour --------------------------------------------------------------- */

/* The video's colour components from R'G'B' (its matrix and range), and its
 * luma from its components (the sharpness matching measures on luma). */
static void
color_transform_init (ThColorTransform *ct, float luma[3], const GstVideoInfo *info)
{
  gdouble kr, kb;
  gint offset[4], scale[4];

  if (!gst_video_color_matrix_get_Kr_Kb (info->colorimetry.matrix, &kr, &kb)) {
    kr = 0.299;
    kb = 0.114;
  }
  if (!GST_VIDEO_INFO_IS_YUV (info)) {
    th_color_transform_identity (ct);
    luma[0] = (float) kr;
    luma[1] = (float) (1.0 - kr - kb);
    luma[2] = (float) kb;
    return;
  }
  gst_video_color_range_offsets (info->colorimetry.range, info->finfo, offset, scale);
  th_color_transform_ycbcr (ct, kr, kb, offset, scale);
  luma[0] = 1.f;
  luma[1] = luma[2] = 0.f;
}

/* ---- compositing ---------------------------------------------------------- */

static inline guint8 *
comp_pixel (GstVideoFrame *frame, guint c, gint x, gint y)
{
  const GstVideoFormatInfo *finfo = frame->info.finfo;
  gint ws = GST_VIDEO_FORMAT_INFO_W_SUB (finfo, c), hs = GST_VIDEO_FORMAT_INFO_H_SUB (finfo, c);

  return (guint8 *) GST_VIDEO_FRAME_COMP_DATA (frame, c)
         + (gsize) (y >> hs) * GST_VIDEO_FRAME_COMP_STRIDE (frame, c)
         + (gsize) (x >> ws) * GST_VIDEO_FRAME_COMP_PSTRIDE (frame, c);
}

/* The frame's components as planes of the lib (N of them: 3, or 4 with alpha). */
static void
frame_planes (GstVideoFrame *frame, ThPlane planes[4], guint n)
{
  const GstVideoFormatInfo *finfo = frame->info.finfo;

  for (guint c = 0; c < n; c++) {
    planes[c].data = GST_VIDEO_FRAME_COMP_DATA (frame, c);
    planes[c].stride = GST_VIDEO_FRAME_COMP_STRIDE (frame, c);
    planes[c].pstride = GST_VIDEO_FRAME_COMP_PSTRIDE (frame, c);
    planes[c].width = GST_VIDEO_FRAME_COMP_WIDTH (frame, c);
    planes[c].height = GST_VIDEO_FRAME_COMP_HEIGHT (frame, c);
    planes[c].ws = GST_VIDEO_FORMAT_INFO_W_SUB (finfo, c);
    planes[c].hs = GST_VIDEO_FORMAT_INFO_H_SUB (finfo, c);
  }
}

/* ---- debug overlay: a 5x7 bitmap font ------------------------------------- */

static const struct {
  char c;
  guint8 rows[7];
} font[] = {
  { '0', { 0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E } },
  { '1', { 0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E } },
  { '2', { 0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F } },
  { '3', { 0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E } },
  { '4', { 0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02 } },
  { '5', { 0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E } },
  { '6', { 0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E } },
  { '7', { 0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08 } },
  { '8', { 0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E } },
  { '9', { 0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C } },
  { 'A', { 0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11 } },
  { 'B', { 0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E } },
  { 'C', { 0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E } },
  { 'D', { 0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C } },
  { 'E', { 0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F } },
  { 'F', { 0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10 } },
  { 'G', { 0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F } },
  { 'H', { 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11 } },
  { 'I', { 0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E } },
  { 'J', { 0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C } },
  { 'K', { 0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11 } },
  { 'L', { 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F } },
  { 'M', { 0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11 } },
  { 'N', { 0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11 } },
  { 'O', { 0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E } },
  { 'P', { 0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10 } },
  { 'Q', { 0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D } },
  { 'R', { 0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11 } },
  { 'S', { 0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E } },
  { 'T', { 0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04 } },
  { 'U', { 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E } },
  { 'V', { 0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04 } },
  { 'W', { 0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A } },
  { 'X', { 0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11 } },
  { 'Y', { 0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04 } },
  { 'Z', { 0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F } },
  { '.', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C } },
  { '-', { 0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00 } },
  { ':', { 0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00 } },
  { '=', { 0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00 } },
  { '/', { 0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00 } },
  { '_', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F } },
  { '?', { 0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04 } },
  { ' ', { 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00 } },
};

static const guint8 *
glyph (char c)
{
  c = g_ascii_toupper (c);
  for (guint i = 0; i < G_N_ELEMENTS (font); i++)
    if (font[i].c == c)
      return font[i].rows;
  return glyph ('?');
}

/* White (ON) or black pixel of the overlay. */
static void
put_pixel (GstVideoFrame *frame, gint x, gint y, gboolean on)
{
  gboolean yuv = GST_VIDEO_INFO_IS_YUV (&frame->info);

  if (x < 0 || y < 0 || x >= GST_VIDEO_FRAME_WIDTH (frame) || y >= GST_VIDEO_FRAME_HEIGHT (frame))
    return;
  if (yuv) {
    *comp_pixel (frame, 0, x, y) = on ? 235 : 16;
    *comp_pixel (frame, 1, x, y) = 128;
    *comp_pixel (frame, 2, x, y) = 128;
  } else {
    for (guint c = 0; c < 3; c++)
      *comp_pixel (frame, c, x, y) = on ? 255 : 0;
  }
  if (GST_VIDEO_INFO_HAS_ALPHA (&frame->info))
    *comp_pixel (frame, 3, x, y) = 255;
}

/* One line of text at (x, y) on a black box, glyphs SCALE pixels per dot. */
static void
draw_text (GstVideoFrame *frame, gint x, gint y, gint scale, const char *text)
{
  gint len = (gint) strlen (text);

  for (gint j = -scale; j < 8 * scale; j++)
    for (gint i = -scale; i < len * 6 * scale; i++) {
      gint ch = i / (6 * scale), col = (i % (6 * scale)) / scale, row = j / scale;
      gboolean on = FALSE;
      if (i >= 0 && j >= 0 && col < 5 && row < 7)
        on = (glyph (text[ch])[row] >> (4 - col)) & 1;
      put_pixel (frame, x + i, y + j, on);
    }
}

/* SHOWN: the unit drawn (the rest unit on rest frames), or G_MAXUINT for none. */
static void
draw_overlay (GstThMouthCompositor *self, GstVideoFrame *frame, const ThMouthUnitRecord *r,
              guint shown, gboolean have_patch)
{
  gint scale = MAX (1, GST_VIDEO_FRAME_HEIGHT (frame) / 240);
  gint line = 10 * scale, x = 2 * scale, y = 2 * scale;
  char text[64];

  if (!r || r->unit == TH_UNIT_REST || (r->flags & TH_MOUTH_UNIT_REST)) {
    if (shown != G_MAXUINT)
      g_snprintf (text, sizeof (text), "REST U %u", shown);
    else
      g_strlcpy (text, "REST", sizeof (text));
    draw_text (frame, x, y, scale, text);
  } else {
    g_snprintf (text, sizeof (text), "U %u S %u F %u", r->unit, r->sequence, r->frame);
    draw_text (frame, x, y, scale, text);
    g_snprintf (text, sizeof (text), "PH %s VIS %s",
                r->phoneme < TH_N_PHONEMES ? th_phoneme_name (r->phoneme) : "?",
                r->phoneme < TH_N_PHONEMES
                ? th_viseme_name (th_phoneme_viseme (r->phoneme)) : "?");
    draw_text (frame, x, y + line, scale, text);
    g_snprintf (text, sizeof (text), "TC %.3f CC %.3f", r->target_cost, r->concat_cost);
    draw_text (frame, x, y + 2 * line, scale, text);
  }
  if (have_patch) {
    /* the patch's bounding box */
    ThPatch *p = &self->patch;
    for (gint i = 0; i < p->w; i++) {
      put_pixel (frame, p->x0 + i, p->y0, TRUE);
      put_pixel (frame, p->x0 + i, p->y0 + p->h - 1, TRUE);
    }
    for (gint j = 0; j < p->h; j++) {
      put_pixel (frame, p->x0, p->y0 + j, TRUE);
      put_pixel (frame, p->x0 + p->w - 1, p->y0 + j, TRUE);
    }
  }
}

/* The mouth image of the frame into self->mouth_rgb: unit R's, or the rest
 * unit's for R NULL or a rest record (when rest-mouth is on). Returns the unit,
 * G_MAXUINT for none (the background stays), or G_MAXUINT - 1 on an error
 * already posted. */
static guint
frame_mouth (GstThMouthCompositor *self, const ThMouthUnitRecord *r, gboolean rest_mouth,
             guint64 frame)
{
  gboolean rest = !r || r->unit == TH_UNIT_REST || (r->flags & TH_MOUTH_UNIT_REST);
  GError *error = NULL;
  guint u;

  if (rest && !rest_mouth)
    return G_MAXUINT;
  if (rest) {
    if (!self->have_rest) {
      self->rest_n = th_db_rest_run (self->db, &self->rest_first);
      self->have_rest = TRUE;
    }
    u = th_rest_run_unit (self->rest_first, self->rest_n, frame);
  } else {
    u = r->unit;
    if (u >= self->n_units) {
      GST_ELEMENT_ERROR (self, STREAM, FORMAT,
                         ("Unit %u is not in the speaker database (%u units)", u, self->n_units),
                         ("unitselect and mouthcompositor need the same database"));
      return G_MAXUINT - 1;
    }
  }
  if (!get_mouth (self, u, self->mouth_rgb, &error)) {
    GST_ELEMENT_WARNING (self, STREAM, DECODE, ("Damaged mouth image of unit %u", u),
                         ("%s; the frame shows %s", error->message,
                          rest ? "the background" : "the rest mouth"));
    g_clear_error (&error);
    return rest ? G_MAXUINT : frame_mouth (self, NULL, rest_mouth, frame);
  }
  return u;
}

static GstClockTime units_frame_duration (GstThMouthCompositor *self);

/* At a join of speaking units (SHOWN is not the recorded frame after the last
 * one drawn), mixes the last unit's recorded continuation (itself where it has
 * none) into self->mouth_rgb with weight W. Remembers SHOWN when SPEAKING (rest
 * frames are neither joined nor joined to: the rest run is a recording of its own).
 * Returns the unit mixed in, G_MAXUINT: none. */
static guint
join_mix (GstThMouthCompositor *self, guint shown, gboolean speaking, float w)
{
  guint last = self->last_drawn, other;
  GError *error = NULL;

  self->last_drawn = speaking && shown < self->n_units ? shown : G_MAXUINT;
  if (w <= 0.f || last == G_MAXUINT || self->last_drawn == G_MAXUINT || shown == last
      || th_db_units_consecutive (self->db, last, shown))
    return G_MAXUINT;
  other = last + 1 < self->n_units && th_db_units_consecutive (self->db, last, last + 1)
              ? last + 1 : last;
  if (!get_mouth (self, other, self->join_rgb, &error)) {
    g_clear_error (&error); /* (its own frame reports a damaged image) */
    return G_MAXUINT;
  }
  th_blend_mix_images (self->mouth_rgb, self->join_rgb,
                       (gsize) self->mouth_w * self->mouth_h * 3, w);
  return other;
}

/* Narrows *OUTLINE (known when *CLIP) to where unit U's own recording shows
 * the face: pasted beyond it, the unit's jaw line or the scene behind it
 * would show inside the background's face. */
static void
clip_to_unit (GstThMouthCompositor *self, guint u, ThOutline *outline, gboolean *clip)
{
  ThOutline own;

  if (u >= self->n_units || !th_db_unit_outline (self->db, u, &own))
    return;
  if (*clip)
    th_outline_intersect (outline, &own, outline);
  else
    *outline = own;
  *clip = TRUE;
}

/* Moves the background's jaw in PLANES (placed by AFFINE, its outline BG) to
 * where unit SHOWN's recording had its chin; where MIXED (G_MAXUINT: none) is
 * mixed in with weight W, to the chins' mix. At rest (not SPEAKING) the jaw only
 * closes: a resting background keeps its chin under the rest mouth (the rest
 * run's own frames breathe a little lower or higher), a speaking one (a
 * --background take) is closed to the rest mouth's. */
static void
follow_jaw (GstThMouthCompositor *self, const ThPlane *planes, const float affine[6],
            const ThOutline *bg, guint shown, guint mixed, float w, gboolean speaking,
            gint frame_w, gint frame_h)
{
  ThOutline own, other;
  ThJawWarp warp;

  if (shown >= self->n_units)
    return;
  th_db_unit_outline (self->db, shown, &own); /* the chin may be known without the rows */
  if (!th_outline_has_chin (&own))
    return;
  if (!speaking && !(own.chin_v < bg->chin_v))
    return;
  if (mixed < self->n_units) {
    th_db_unit_outline (self->db, mixed, &other);
    if (th_outline_has_chin (&other)) {
      own.chin_u += w * (other.chin_u - own.chin_u);
      own.chin_v += w * (other.chin_v - own.chin_v);
    }
  }
  if (th_jaw_warp_init (&warp, affine, self->mouth_w, self->mouth_h, bg, &own, frame_w, frame_h)) {
    GST_LOG_OBJECT (self, "unit %u: the chin moves by %.2f, %.2f mouth pixels", shown, warp.du,
                    warp.dv);
    th_jaw_warp_apply (&warp, planes, 3, self->jaw_scratch);
  }
}

/* Draws unit R (NULL: the rest mouth) into BUF. Returns the buffer to push
 * (BUF itself, made writable when something is drawn), or NULL on an error
 * already posted. */
static GstBuffer *
composite (GstThMouthCompositor *self, GstBuffer *buf, const ThMouthUnitRecord *r)
{
  gboolean overlay, match, sharpen, rest_mouth, outline_clip, jaw_follow, speaking;
  gboolean have_patch = FALSE;
  ThWarpKernel kernel;
  float feather, join_blend, affine[6];
  ThOutline outline;
  GstVideoFrame frame;
  ThPlane planes[4];
  guint shown, mixed;

  GST_OBJECT_LOCK (self);
  overlay = self->debug_overlay;
  match = self->color_match;
  sharpen = self->sharpness_match;
  rest_mouth = self->rest_mouth;
  feather = (float) self->feather;
  kernel = (ThWarpKernel) self->kernel;
  join_blend = (float) self->join_blend;
  outline_clip = self->outline_clip;
  jaw_follow = self->jaw_follow;
  GST_OBJECT_UNLOCK (self);

  /* the frame number on the units' grid: where a rest frame is in the rest run */
  shown = frame_mouth (self, r, rest_mouth,
                       GST_BUFFER_PTS_IS_VALID (buf)
                           ? GST_BUFFER_PTS (buf) / units_frame_duration (self) : 0);
  if (shown == G_MAXUINT - 1) {
    gst_buffer_unref (buf);
    return NULL;
  }
  speaking = r && r->unit != TH_UNIT_REST && !(r->flags & TH_MOUTH_UNIT_REST);
  mixed = join_mix (self, shown, speaking, join_blend);
  if (shown == G_MAXUINT && !overlay && !self->alpha_out)
    return buf; /* the background unchanged */

  buf = gst_buffer_make_writable (buf);
  if (!gst_video_frame_map (&frame, &self->info, buf, GST_MAP_READWRITE)) {
    GST_ELEMENT_ERROR (self, CORE, FAILED, (NULL), ("could not map the video frame"));
    gst_buffer_unref (buf);
    return NULL;
  }
  frame_planes (&frame, planes, self->alpha_out ? 4 : 3);
  if (shown != G_MAXUINT) {
    gint align = 1;
    gboolean clip;
    for (guint c = 0; c < 3; c++)
      align = MAX (align, 1 << MAX (planes[c].ws, planes[c].hs));
    clip = frame_placement (self, buf, affine, &outline);
    /* first, so that the detail and colour matching read the moved background */
    if (clip && jaw_follow)
      follow_jaw (self, planes, affine, &outline, shown, mixed, join_blend, speaking,
                  GST_VIDEO_FRAME_WIDTH (&frame), GST_VIDEO_FRAME_HEIGHT (&frame));
    clip = clip && outline_clip;
    if (outline_clip) {
      /* and inside the pasted recordings' own faces: where a unit's jaw line (or
       * the scene behind it) lies in its mouth image, the background's face must
       * show */
      clip_to_unit (self, shown, &outline, &clip);
      clip_to_unit (self, mixed, &outline, &clip);
    }
    have_patch = th_patch_place_clipped (&self->patch, affine, self->mouth_w, self->mouth_h,
                                         GST_VIDEO_FRAME_WIDTH (&frame),
                                         GST_VIDEO_FRAME_HEIGHT (&frame), feather, align,
                                         clip ? &outline : NULL)
                 && th_warp_patch (&self->patch, self->mouth_rgb, self->mouth_w, self->mouth_h,
                                   affine, kernel, &self->color);
    if (have_patch) {
      if (sharpen) {
        float k = th_sharpness_match (&self->patch, planes, feather, self->luma,
                                      TH_SHARPNESS_MAX_AMOUNT);
        GST_LOG_OBJECT (self, "unit %u: detail amplified by %.2f", shown, 1.f + k);
      }
      if (match)
        th_color_match (&self->patch, planes, feather);
      th_blend_patch (&self->patch, planes);
    }
  }
  if (self->alpha_out)
    th_blend_write_alpha (have_patch ? &self->patch : NULL, &planes[3]);
  if (overlay)
    draw_overlay (self, &frame, r, shown, have_patch);
  gst_video_frame_unmap (&frame);
  return buf;
}

/* ---- aggregation ---------------------------------------------------------- */

static GstClockTime
units_frame_duration (GstThMouthCompositor *self)
{
  if (self->units_fps_n > 0 && self->units_fps_d > 0)
    return gst_util_uint64_scale (GST_SECOND, self->units_fps_d, self->units_fps_n);
  return FALLBACK_FRAME_DURATION;
}

/* The unit of the frame whose middle is at running time SAMPLE: *RECORD is the
 * unit, or NULL for the rest mouth. The unit shown stays queued on the pad
 * while it lasts (so that the aggregator calls again for the next frame, which
 * may show it too); units that are over are dropped. */
static UnitChoice
choose_unit (GstThMouthCompositor *self, GstClockTime sample, gboolean timeout,
             const ThMouthUnitRecord **record, GstFlowReturn *error)
{
  GstAggregatorPad *pad = self->units_pad;
  GstBuffer *ubuf;
  gboolean future = FALSE;

  *record = NULL;
  *error = GST_FLOW_OK;
  while ((ubuf = gst_aggregator_pad_peek_buffer (pad))) {
    GstClockTime start, duration;

    if (self->units_fps_n == 0) {
      /* refused caps (the error is posted) */
      gst_buffer_unref (ubuf);
      *error = GST_FLOW_NOT_NEGOTIATED;
      return UNIT_FOUND;
    }
    if (!GST_BUFFER_PTS_IS_VALID (ubuf)) {
      GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Mouth unit without a timestamp"), (NULL));
      gst_buffer_unref (ubuf);
      *error = GST_FLOW_ERROR;
      return UNIT_FOUND;
    }
    start = gst_segment_to_running_time (&pad->segment, GST_FORMAT_TIME, GST_BUFFER_PTS (ubuf));
    if (!GST_CLOCK_TIME_IS_VALID (start)) {
      GST_LOG_OBJECT (self, "unit outside the segment, dropped");
      gst_aggregator_pad_drop_buffer (pad);
      gst_buffer_unref (ubuf);
      continue;
    }
    if (start > sample) {
      future = TRUE;
      gst_buffer_unref (ubuf);
      break;
    }
    duration = GST_BUFFER_DURATION_IS_VALID (ubuf) ? GST_BUFFER_DURATION (ubuf)
                                                   : units_frame_duration (self);
    if (start + duration <= sample) {
      /* over (or late) */
      GST_LOG_OBJECT (self, "unit at %" GST_TIME_FORMAT " is over", GST_TIME_ARGS (start));
      gst_aggregator_pad_drop_buffer (pad);
      gst_buffer_unref (ubuf);
      continue;
    }
    if (GST_BUFFER_FLAG_IS_SET (ubuf, GST_BUFFER_FLAG_GAP) && gst_buffer_get_size (ubuf) == 0) {
      gst_buffer_unref (ubuf);
      return UNIT_FOUND; /* a gap: the rest mouth */
    }
    {
      GstMapInfo map = GST_MAP_INFO_INIT;
      GError *err = NULL;
      gboolean ok = gst_buffer_map (ubuf, &map, GST_MAP_READ);
      ok = ok && th_mouth_unit_record_read (map.data, map.size, self->n_units, &self->unit, &err);
      if (map.memory != NULL)
        gst_buffer_unmap (ubuf, &map);
      gst_buffer_unref (ubuf);
      if (!ok) {
        GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Malformed mouth-unit buffer: %s",
                           err ? err->message : "cannot map it"), (NULL));
        g_clear_error (&err);
        *error = GST_FLOW_ERROR;
        return UNIT_FOUND;
      }
    }
    self->held = 0;
    *record = &self->unit;
    return UNIT_FOUND;
  }

  if (future)
    return UNIT_FOUND; /* a hole in the units: the rest mouth */
  if (gst_aggregator_pad_is_eos (pad)) {
    gboolean keep;
    GST_OBJECT_LOCK (self);
    keep = self->keep_background;
    GST_OBJECT_UNLOCK (self);
    return keep ? UNIT_FOUND : UNIT_ENDED;
  }
  if (timeout) {
    /* late units: hold the one shown last a little, then the rest mouth */
    if (self->have_shown && self->held < MAX_HOLD_FRAMES) {
      self->held++;
      self->unit = self->shown;
      *record = &self->unit;
      GST_DEBUG_OBJECT (self, "units late: holding unit %u", self->unit.unit);
    } else {
      GST_DEBUG_OBJECT (self, "units late: rest mouth");
    }
    return UNIT_FOUND;
  }
  return UNIT_NEED_DATA;
}

static GstFlowReturn
gst_th_mouth_compositor_aggregate (GstAggregator *agg, gboolean timeout)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);
  GstAggregatorPad *vpad = self->video_pad;
  GstAggregatorPad *srcpad = GST_AGGREGATOR_PAD (GST_AGGREGATOR_SRC_PAD (agg));
  const ThMouthUnitRecord *record;
  GstClockTime pts, duration, start, end;
  GstFlowReturn error;
  GstBuffer *buf;

  buf = gst_aggregator_pad_peek_buffer (vpad);
  if (!buf)
    return gst_aggregator_pad_is_eos (vpad) ? GST_FLOW_EOS : GST_FLOW_OK;
  if (!self->have_info) {
    gst_buffer_unref (buf);
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL), ("video buffer before caps"));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  pts = GST_BUFFER_PTS (buf);
  if (!GST_CLOCK_TIME_IS_VALID (pts)) {
    gst_buffer_unref (buf);
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Video frame without a timestamp"), (NULL));
    return GST_FLOW_ERROR;
  }
  start = gst_segment_to_running_time (&vpad->segment, GST_FORMAT_TIME, pts);
  if (!GST_CLOCK_TIME_IS_VALID (start)) {
    GST_LOG_OBJECT (self, "video frame outside the segment, dropped");
    gst_aggregator_pad_drop_buffer (vpad);
    gst_buffer_unref (buf);
    return GST_FLOW_OK;
  }
  if (GST_BUFFER_DURATION_IS_VALID (buf))
    duration = GST_BUFFER_DURATION (buf);
  else if (self->info.fps_n > 0 && self->info.fps_d > 0)
    duration = gst_util_uint64_scale (GST_SECOND, self->info.fps_d, self->info.fps_n);
  else
    duration = FALLBACK_FRAME_DURATION;
  end = start + duration;

  switch (choose_unit (self, start + (end - start) / 2, timeout, &record, &error)) {
    case UNIT_NEED_DATA:
      gst_buffer_unref (buf);
      return GST_FLOW_OK;
    case UNIT_ENDED:
      GST_DEBUG_OBJECT (self, "units ended: end of stream");
      gst_buffer_unref (buf);
      gst_aggregator_pad_drop_buffer (vpad);
      return GST_FLOW_EOS;
    case UNIT_FOUND:
      break;
  }
  gst_buffer_unref (buf);
  if (error != GST_FLOW_OK)
    return error;
  /* what the next late frame may hold */
  self->have_shown = record != NULL;
  if (record)
    self->shown = *record;
  else
    self->held = 0;

  buf = gst_aggregator_pad_pop_buffer (vpad);
  if (!buf)
    return GST_FLOW_OK; /* flushed meanwhile */
  gst_aggregator_selected_samples (agg, GST_BUFFER_PTS (buf), GST_BUFFER_DTS (buf),
                                   GST_BUFFER_DURATION (buf), NULL);
  buf = composite (self, buf, record);
  if (!buf)
    return GST_FLOW_ERROR;
  GST_OBJECT_LOCK (srcpad);
  srcpad->segment.position = pts + duration;
  GST_OBJECT_UNLOCK (srcpad);
  return gst_aggregator_finish_buffer (agg, buf);
}

static GstClockTime
gst_th_mouth_compositor_get_next_time (GstAggregator *agg)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);

  /* without a video frame there is nothing to time out for */
  if (!gst_aggregator_pad_has_buffer (self->video_pad))
    return GST_CLOCK_TIME_NONE;
  return gst_aggregator_simple_get_next_time (agg);
}

/* ---- events and queries --------------------------------------------------- */

static gboolean
set_video_caps (GstThMouthCompositor *self, GstCaps *caps)
{
  GstVideoInfo info;
  gboolean fps_changed;

  if (!gst_video_info_from_caps (&info, caps)) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("Invalid video caps"), ("%" GST_PTR_FORMAT, caps));
    return FALSE;
  }
  if (self->alpha_out && !GST_VIDEO_INFO_HAS_ALPHA (&info)) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("alpha=true needs video with an alpha channel"),
                       ("got %" GST_PTR_FORMAT, caps));
    return FALSE;
  }
  fps_changed = !self->have_info || info.fps_n != self->info.fps_n
                || info.fps_d != self->info.fps_d;
  self->info = info;
  self->have_info = TRUE;
  color_transform_init (&self->color, self->luma, &info);
  if (fps_changed) {
    /* the units of a frame may come up to a frame after it (cccombiner does the same) */
    GstClockTime frame = info.fps_n > 0 && info.fps_d > 0
                         ? gst_util_uint64_scale (GST_SECOND, info.fps_d, info.fps_n)
                         : FALLBACK_FRAME_DURATION;
    gst_aggregator_set_latency (GST_AGGREGATOR (self), frame, frame);
  }
  GST_INFO_OBJECT (self, "video %" GST_PTR_FORMAT, caps);
  gst_aggregator_set_src_caps (GST_AGGREGATOR (self), caps);
  return TRUE;
}

static gboolean
set_units_caps (GstThMouthCompositor *self, GstCaps *caps)
{
  GstStructure *s = gst_caps_get_structure (caps, 0);
  gint n, d;

  if (!gst_structure_get_fraction (s, "framerate", &n, &d) || n <= 0 || d <= 0) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("Mouth-unit caps without a framerate"),
                       ("%s needs framerate=N/D (one unit per video frame), got %" GST_PTR_FORMAT,
                        TH_MOUTH_UNITS_CAPS_NAME, caps));
    return FALSE;
  }
  self->units_fps_n = n;
  self->units_fps_d = d;
  GST_INFO_OBJECT (self, "units %" GST_PTR_FORMAT, caps);
  return TRUE;
}

static void
reset_units (GstThMouthCompositor *self)
{
  self->have_shown = FALSE;
  self->held = 0;
  self->last_drawn = G_MAXUINT;
}

static gboolean
gst_th_mouth_compositor_sink_event (GstAggregator *agg, GstAggregatorPad *pad, GstEvent *event)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);

  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_CAPS: {
      GstCaps *caps;
      gboolean ok;
      gst_event_parse_caps (event, &caps);
      ok = pad == self->video_pad ? set_video_caps (self, caps) : set_units_caps (self, caps);
      if (!ok) {
        gst_event_unref (event);
        return FALSE;
      }
      break;
    }
    case GST_EVENT_SEGMENT:
      if (pad == self->video_pad) {
        const GstSegment *segment;
        gst_event_parse_segment (event, &segment);
        if (segment->format != GST_FORMAT_TIME) {
          GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("The video needs a TIME segment"), (NULL));
          gst_event_unref (event);
          return FALSE;
        }
        gst_aggregator_update_segment (agg, segment);
      } else {
        /* a new units segment: times of the last unit do not carry over */
        reset_units (self);
      }
      break;
    default:
      break;
  }
  return GST_AGGREGATOR_CLASS (parent_class)->sink_event (agg, pad, event);
}

/* The video caps this element takes (and gives): the template's, alpha formats
 * only with alpha output. */
static GstCaps *
allowed_video_caps (GstThMouthCompositor *self)
{
  gboolean alpha;

  GST_OBJECT_LOCK (self);
  alpha = self->alpha;
  GST_OBJECT_UNLOCK (self);
  if (alpha)
    return gst_caps_from_string (GST_VIDEO_CAPS_MAKE (ALPHA_FORMATS));
  return gst_static_pad_template_get_caps (&video_template);
}

/* Answers a CAPS query on one video side with the other side's peer. */
static gboolean
query_video_caps (GstThMouthCompositor *self, GstPad *other, GstQuery *query)
{
  GstCaps *filter, *allowed = allowed_video_caps (self), *peer_filter, *peer, *result;

  gst_query_parse_caps (query, &filter);
  peer_filter = filter ? gst_caps_intersect_full (filter, allowed, GST_CAPS_INTERSECT_FIRST)
                       : gst_caps_ref (allowed);
  peer = gst_pad_peer_query_caps (other, peer_filter);
  result = gst_caps_intersect_full (peer, allowed, GST_CAPS_INTERSECT_FIRST);
  gst_query_set_caps_result (query, result);
  gst_caps_unref (result);
  gst_caps_unref (peer);
  gst_caps_unref (peer_filter);
  gst_caps_unref (allowed);
  return TRUE;
}

static gboolean
accept_video_caps (GstThMouthCompositor *self, GstPad *other, GstQuery *query)
{
  GstCaps *caps, *allowed = allowed_video_caps (self), *peer;
  gboolean ok;

  gst_query_parse_accept_caps (query, &caps);
  ok = gst_caps_is_subset (caps, allowed);
  if (ok) {
    peer = gst_pad_peer_query_caps (other, caps);
    ok = !gst_caps_is_empty (peer);
    gst_caps_unref (peer);
  }
  gst_query_set_accept_caps_result (query, ok);
  gst_caps_unref (allowed);
  return TRUE;
}

static gboolean
gst_th_mouth_compositor_sink_query (GstAggregator *agg, GstAggregatorPad *pad, GstQuery *query)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);
  GstPad *srcpad = GST_AGGREGATOR_SRC_PAD (agg);

  if (pad == self->video_pad) {
    switch (GST_QUERY_TYPE (query)) {
      case GST_QUERY_CAPS:
        return query_video_caps (self, srcpad, query);
      case GST_QUERY_ACCEPT_CAPS:
        return accept_video_caps (self, srcpad, query);
      case GST_QUERY_ALLOCATION:
      case GST_QUERY_POSITION:
      case GST_QUERY_DURATION:
      case GST_QUERY_URI:
        /* frames pass through in place: downstream's pool serves upstream */
        return gst_pad_peer_query (srcpad, query);
      default:
        break;
    }
  } else if (GST_QUERY_TYPE (query) == GST_QUERY_ACCEPT_CAPS) {
    /* accept any mouth-unit caps here, so that a missing framerate gets a clear
     * error from the CAPS event rather than a bare not-negotiated */
    GstCaps *caps;
    gst_query_parse_accept_caps (query, &caps);
    gst_query_set_accept_caps_result (query, gst_caps_get_size (caps) == 1
        && gst_structure_has_name (gst_caps_get_structure (caps, 0), TH_MOUTH_UNITS_CAPS_NAME));
    return TRUE;
  }
  return GST_AGGREGATOR_CLASS (parent_class)->sink_query (agg, pad, query);
}

static gboolean
gst_th_mouth_compositor_src_query (GstAggregator *agg, GstQuery *query)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);
  GstPad *video = GST_PAD (self->video_pad);

  switch (GST_QUERY_TYPE (query)) {
    case GST_QUERY_CAPS:
      return query_video_caps (self, video, query);
    case GST_QUERY_ACCEPT_CAPS:
      return accept_video_caps (self, video, query);
    case GST_QUERY_POSITION:
    case GST_QUERY_DURATION:
    case GST_QUERY_URI:
      return gst_pad_peer_query (video, query);
    default:
      /* LATENCY: the aggregator's (upstream's maximum plus our frame) */
      return GST_AGGREGATOR_CLASS (parent_class)->src_query (agg, query);
  }
}

static GstFlowReturn
gst_th_mouth_compositor_flush (GstAggregator *agg)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);
  GstAggregatorPad *srcpad = GST_AGGREGATOR_PAD (GST_AGGREGATOR_SRC_PAD (agg));

  reset_units (self);
  GST_OBJECT_LOCK (srcpad);
  srcpad->segment.position = GST_CLOCK_TIME_NONE;
  GST_OBJECT_UNLOCK (srcpad);
  return GST_FLOW_OK;
}

/* ---- state ---------------------------------------------------------------- */

static gboolean
gst_th_mouth_compositor_start (GstAggregator *agg)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);
  g_autofree char *database = NULL;
  GError *error = NULL;

  GST_OBJECT_LOCK (self);
  database = g_strdup (self->database);
  self->alpha_out = self->alpha;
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
  self->n_units = th_db_n_units (self->db);
  th_db_mouth_size (self->db, &self->mouth_w, &self->mouth_h);
  if (self->mouth_w == 0 || self->mouth_h == 0) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
                       ("The speaker database \"%s\" has no mouth images", database), (NULL));
    g_clear_pointer (&self->db, th_db_unref);
    return FALSE;
  }
  self->mouth_rgb = g_malloc ((gsize) self->mouth_w * self->mouth_h * 3);
  self->join_rgb = g_malloc ((gsize) self->mouth_w * self->mouth_h * 3);
  /* chosen now, not on the first rest frame: a live stream starts in silence */
  self->rest_n = th_db_rest_run (self->db, &self->rest_first);
  self->have_rest = TRUE;
  self->have_info = FALSE;
  self->units_fps_n = self->units_fps_d = 0;
  reset_units (self);
  GST_INFO_OBJECT (self, "%u units with %ux%u mouth images from %s, rest mouth: units %u..%u",
                   self->n_units, self->mouth_w, self->mouth_h, database, self->rest_first,
                   self->rest_first + self->rest_n - 1);
  return TRUE;
}

static gboolean
gst_th_mouth_compositor_stop (GstAggregator *agg)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (agg);

  cache_clear (self);
  g_clear_pointer (&self->mouth_rgb, g_free);
  g_clear_pointer (&self->join_rgb, g_free);
  th_patch_clear (&self->patch);
  self->have_rest = FALSE;
  g_clear_pointer (&self->db, th_db_unref);
  self->have_info = FALSE;
  reset_units (self);
  return TRUE;
}

/* ---- properties ----------------------------------------------------------- */

static void
gst_th_mouth_compositor_set_property (GObject *object, guint prop_id, const GValue *value,
                                      GParamSpec *pspec)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (object);

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_DATABASE:
      g_free (self->database);
      self->database = g_value_dup_string (value);
      break;
    case PROP_MOUTH_X: self->mouth_x = g_value_get_double (value); break;
    case PROP_MOUTH_Y: self->mouth_y = g_value_get_double (value); break;
    case PROP_MOUTH_WIDTH: self->mouth_width = g_value_get_double (value); break;
    case PROP_MOUTH_HEIGHT: self->mouth_height = g_value_get_double (value); break;
    case PROP_MOUTH_ANGLE: self->mouth_angle = g_value_get_double (value); break;
    case PROP_FEATHER: self->feather = g_value_get_double (value); break;
    case PROP_COLOR_MATCH: self->color_match = g_value_get_boolean (value); break;
    case PROP_ALPHA: self->alpha = g_value_get_boolean (value); break;
    case PROP_DEBUG_OVERLAY: self->debug_overlay = g_value_get_boolean (value); break;
    case PROP_KEEP_BACKGROUND: self->keep_background = g_value_get_boolean (value); break;
    case PROP_CACHE_SIZE: self->cache_size = g_value_get_uint (value); break;
    case PROP_KERNEL: self->kernel = g_value_get_enum (value); break;
    case PROP_SHARPNESS_MATCH: self->sharpness_match = g_value_get_boolean (value); break;
    case PROP_REST_MOUTH: self->rest_mouth = g_value_get_boolean (value); break;
    case PROP_JOIN_BLEND: self->join_blend = g_value_get_double (value); break;
    case PROP_OUTLINE_CLIP: self->outline_clip = g_value_get_boolean (value); break;
    case PROP_JAW_FOLLOW: self->jaw_follow = g_value_get_boolean (value); break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_th_mouth_compositor_get_property (GObject *object, guint prop_id, GValue *value,
                                      GParamSpec *pspec)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (object);

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_DATABASE: g_value_set_string (value, self->database); break;
    case PROP_MOUTH_X: g_value_set_double (value, self->mouth_x); break;
    case PROP_MOUTH_Y: g_value_set_double (value, self->mouth_y); break;
    case PROP_MOUTH_WIDTH: g_value_set_double (value, self->mouth_width); break;
    case PROP_MOUTH_HEIGHT: g_value_set_double (value, self->mouth_height); break;
    case PROP_MOUTH_ANGLE: g_value_set_double (value, self->mouth_angle); break;
    case PROP_FEATHER: g_value_set_double (value, self->feather); break;
    case PROP_COLOR_MATCH: g_value_set_boolean (value, self->color_match); break;
    case PROP_ALPHA: g_value_set_boolean (value, self->alpha); break;
    case PROP_DEBUG_OVERLAY: g_value_set_boolean (value, self->debug_overlay); break;
    case PROP_KEEP_BACKGROUND: g_value_set_boolean (value, self->keep_background); break;
    case PROP_CACHE_SIZE: g_value_set_uint (value, self->cache_size); break;
    case PROP_KERNEL: g_value_set_enum (value, self->kernel); break;
    case PROP_SHARPNESS_MATCH: g_value_set_boolean (value, self->sharpness_match); break;
    case PROP_REST_MOUTH: g_value_set_boolean (value, self->rest_mouth); break;
    case PROP_JOIN_BLEND: g_value_set_double (value, self->join_blend); break;
    case PROP_OUTLINE_CLIP: g_value_set_boolean (value, self->outline_clip); break;
    case PROP_JAW_FOLLOW: g_value_set_boolean (value, self->jaw_follow); break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_th_mouth_compositor_finalize (GObject *object)
{
  GstThMouthCompositor *self = GST_TH_MOUTH_COMPOSITOR (object);

  cache_clear (self);
  g_hash_table_unref (self->cache);
  g_mutex_clear (&self->cache_lock);
  g_free (self->mouth_rgb);
  th_patch_clear (&self->patch);
  g_byte_array_unref (self->jaw_scratch);
  g_clear_pointer (&self->db, th_db_unref);
  g_free (self->database);
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
install_double (GObjectClass *klass, guint id, const char *name, const char *nick,
                const char *blurb, double min, double max, double def)
{
  g_object_class_install_property (klass, id,
      g_param_spec_double (name, nick, blurb, min, max, def,
          G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));
}

static void
install_boolean (GObjectClass *klass, guint id, const char *name, const char *nick,
                 const char *blurb, gboolean def, GParamFlags mutable)
{
  g_object_class_install_property (klass, id,
      g_param_spec_boolean (name, nick, blurb, def,
          G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | mutable));
}

static void
gst_th_mouth_compositor_class_init (GstThMouthCompositorClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstAggregatorClass *agg_class = GST_AGGREGATOR_CLASS (klass);

  gobject_class->set_property = gst_th_mouth_compositor_set_property;
  gobject_class->get_property = gst_th_mouth_compositor_get_property;
  gobject_class->finalize = gst_th_mouth_compositor_finalize;

  /**
   * GstThMouthCompositor:database:
   *
   * The speaker database of the mouth images: the one unitselect selects from
   * (a file, or random:UNITS[:SEED]).
   */
  g_object_class_install_property (gobject_class, PROP_DATABASE,
      g_param_spec_string ("database", "Database",
          "Speaker database file (the one unitselect uses), or random:UNITS[:SEED]",
          DEFAULT_DATABASE, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY));
  /**
   * GstThMouthCompositor:mouth-x:
   *
   * Horizontal centre of the mouth in frames without a placement meta, pixels
   * (-1: the middle of the frame).
   */
  install_double (gobject_class, PROP_MOUTH_X, "mouth-x", "Mouth x",
      "Centre of the mouth for frames without placement meta, pixels (-1: frame middle)",
      -1, G_MAXINT, DEFAULT_MOUTH_X);
  /**
   * GstThMouthCompositor:mouth-y:
   *
   * Vertical centre of the mouth in frames without a placement meta, pixels
   * (-1: two thirds down the frame).
   */
  install_double (gobject_class, PROP_MOUTH_Y, "mouth-y", "Mouth y",
      "Centre of the mouth for frames without placement meta, pixels (-1: 2/3 down)",
      -1, G_MAXINT, DEFAULT_MOUTH_Y);
  /**
   * GstThMouthCompositor:mouth-width:
   *
   * Width of the whole mouth image in frames without a placement meta, pixels
   * (-1: a quarter of the frame width).
   */
  install_double (gobject_class, PROP_MOUTH_WIDTH, "mouth-width", "Mouth width",
      "Width of the mouth image for frames without placement meta, pixels (-1: W/4)",
      -1, G_MAXINT, DEFAULT_MOUTH_WIDTH);
  /**
   * GstThMouthCompositor:mouth-height:
   *
   * Height of the mouth image in frames without a placement meta, pixels (-1:
   * from the width and the mouth image's aspect ratio).
   */
  install_double (gobject_class, PROP_MOUTH_HEIGHT, "mouth-height", "Mouth height",
      "Height of the mouth image for frames without placement meta, pixels (-1: keep aspect)",
      -1, G_MAXINT, DEFAULT_MOUTH_HEIGHT);
  /**
   * GstThMouthCompositor:mouth-angle:
   *
   * Rotation of the mouth in frames without a placement meta, degrees,
   * clockwise on screen.
   */
  install_double (gobject_class, PROP_MOUTH_ANGLE, "mouth-angle", "Mouth angle",
      "Rotation of the mouth for frames without placement meta, degrees clockwise",
      -180, 180, DEFAULT_MOUTH_ANGLE);
  /**
   * GstThMouthCompositor:feather:
   *
   * Width of the soft edge of the elliptical mask, frame pixels (0: a hard,
   * antialiased edge).
   */
  install_double (gobject_class, PROP_FEATHER, "feather", "Feather",
      "Width of the soft edge of the elliptical blend mask, pixels (0: hard edge)",
      0, 1000, DEFAULT_FEATHER);
  /**
   * GstThMouthCompositor:color-match:
   *
   * Match the patch to the background, per channel: the contrast by the
   * standard deviations over the border ring, then the remaining difference on
   * the mask's edge as a smooth membrane (means, shading), so that no seam
   * shows.
   */
  install_boolean (gobject_class, PROP_COLOR_MATCH, "color-match", "Colour match",
      "Match the mouth patch's colours to the background under its border ring",
      DEFAULT_COLOR_MATCH, GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:alpha:
   *
   * Alpha output: the video must be RGBA, BGRA, ARGB or ABGR, and the output's
   * alpha is the blend mask (transparent background, opaque mouth).
   */
  install_boolean (gobject_class, PROP_ALPHA, "alpha", "Alpha",
      "Output the blend mask as alpha: transparent background, opaque mouth (RGBA, BGRA, "
      "ARGB, ABGR video only)", DEFAULT_ALPHA, GST_PARAM_MUTABLE_READY);
  /**
   * GstThMouthCompositor:debug-overlay:
   *
   * Draw the unit, its sequence and frame, the phoneme, the viseme and the
   * costs into the frame's top left corner, and the patch's bounding box.
   */
  install_boolean (gobject_class, PROP_DEBUG_OVERLAY, "debug-overlay", "Debug overlay",
      "Draw unit, sequence, frame, phoneme, viseme, target and concatenation cost",
      DEFAULT_DEBUG_OVERLAY, GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:keep-background:
   *
   * After the units' EOS, go on with the background video, showing the rest
   * mouth (see #GstThMouthCompositor:rest-mouth), until the video ends, instead
   * of ending with the units.
   */
  install_boolean (gobject_class, PROP_KEEP_BACKGROUND, "keep-background", "Keep background",
      "After the units end, go on with the background and the rest mouth until the video "
      "ends (default: end with the units)", DEFAULT_KEEP_BACKGROUND, GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:rest-mouth:
   *
   * In silence (rest units, GAP events, holes in the units, late units, after
   * the units' end with #GstThMouthCompositor:keep-background) composite the
   * database's rest unit: a closed, neutral mouth chosen from its silence
   * frames (lib/th-rest-unit.h), so the background's own mouth, which may be
   * speaking, never shows. FALSE leaves those frames' background unchanged
   * (for a background that itself shows the mouth at rest).
   */
  install_boolean (gobject_class, PROP_REST_MOUTH, "rest-mouth", "Rest mouth",
      "Composite the database's rest unit (closed, neutral mouth) in silence, gaps and after "
      "the units end; FALSE: leave the background unchanged there",
      DEFAULT_REST_MOUTH, GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:join-blend:
   *
   * Where the speaking units jump (the frame's unit is not the recorded frame
   * after the last frame's: a join of two recorded segments), the mouth
   * image is mixed with the recorded continuation of the last unit by this
   * weight, so the join spreads over two frames as the real mouth's motion
   * does (a camera integrates over the exposure); a jump of the lips in one
   * frame is what gives a concatenated mouth away. 0: no mixing.
   */
  install_double (gobject_class, PROP_JOIN_BLEND, "join-blend", "Join blend",
      "Weight of the last unit's recorded continuation mixed into the mouth where the "
      "units jump (0: off)", 0.0, 1.0, DEFAULT_JOIN_BLEND);
  /**
   * GstThMouthCompositor:outline-clip:
   *
   * End the mask inside the background face's outline where the frame's
   * #GstThPlacementMeta carries one (speakersrc, from a database with
   * outlines): a mouth window wide enough to carry the cheeks' motion reaches
   * the jaw line on the side the head is turned to, and the ellipse alone
   * would paste the recorded jaw (or the scene behind it) over the
   * background's, a notch in the jaw, with the colour matching smearing skin
   * into the scene. The mask then stops TH_PATCH_OUTLINE_MARGIN (1.5) pixels
   * plus #GstThMouthCompositor:feather inside the outline, and nothing below
   * the chin. Where the database also knows the pasted unit's own outline
   * (th_db_unit_outline: where its recording's face ends in the mouth image)
   * the mask stays inside both. FALSE: the ellipse alone. Without either
   * outline nothing is clipped.
   */
  install_boolean (gobject_class, PROP_OUTLINE_CLIP, "outline-clip", "Outline clip",
      "End the blend mask inside the face's outline of the placement meta and of the pasted "
      "unit's recording (1.5 pixels plus the feather in), so the pasted mouth window never "
      "crosses a jaw line; FALSE: the ellipse alone", DEFAULT_OUTLINE_CLIP, GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:jaw-follow:
   *
   * Move the background's jaw to the pasted mouth's before pasting it, where
   * the frame's #GstThPlacementMeta knows the background's chin and the
   * database the unit's (th-build-db writes both into the outlines): a smooth
   * displacement field carries the background's chin to where the unit's
   * recording had it, full across the lower jaw and fading out towards the nose,
   * past the jaw's sides and down the neck (lib/th-jaw-warp.h). Without it an
   * open mouth speaks above a chin that holds still, the background take's own.
   * The chin moves at most 0.3 of its distance to the mouth's centre; under the
   * rest mouth it only closes.
   */
  install_boolean (gobject_class, PROP_JAW_FOLLOW, "jaw-follow", "Jaw follow",
      "Move the background's chin and lower jaw to where the pasted unit's recording had them "
      "(where both chins are known), so the jaw opens with the mouth", DEFAULT_JAW_FOLLOW,
      GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:kernel:
   *
   * The interpolation kernel of the warp from the mouth image into the frame
   * (one resampling; widened when the placement shrinks the image). Bicubic
   * keeps the detail of the recording that bilinear blurs.
   */
  g_object_class_install_property (gobject_class, PROP_KERNEL,
      g_param_spec_enum ("kernel", "Kernel",
          "Interpolation kernel of the warp from the mouth image into the frame",
          GST_TYPE_TH_MOUTH_COMPOSITOR_KERNEL, DEFAULT_KERNEL,
          G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));
  /**
   * GstThMouthCompositor:sharpness-match:
   *
   * Match the patch's fine detail to the background's: an unsharp mask whose
   * amount makes the Laplacian energy of the patch's luma over the border ring
   * (the skin around the mouth) equal to the background's there, never
   * blurring and at most 2.5 times the detail; it restores what resampling
   * lost so the mouth is as sharp, relative to the face, as recorded.
   */
  install_boolean (gobject_class, PROP_SHARPNESS_MATCH, "sharpness-match", "Sharpness match",
      "Sharpen the mouth patch until its fine detail in the border ring matches the "
      "background's (never blurs; bounded)", DEFAULT_SHARPNESS_MATCH, GST_PARAM_MUTABLE_PLAYING);
  /**
   * GstThMouthCompositor:cache-size:
   *
   * Decoded mouth images kept (least recently used ones go first).
   */
  g_object_class_install_property (gobject_class, PROP_CACHE_SIZE,
      g_param_spec_uint ("cache-size", "Cache size",
          "Decoded mouth images kept, least recently used dropped first (0: none)",
          0, 1000000, DEFAULT_CACHE_SIZE,
          G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));

  gst_type_mark_as_plugin_api (GST_TYPE_TH_MOUTH_COMPOSITOR_KERNEL, 0);
  gst_element_class_add_static_pad_template_with_gtype (element_class, &video_template,
                                                        GST_TYPE_AGGREGATOR_PAD);
  gst_element_class_add_static_pad_template_with_gtype (element_class, &units_template,
                                                        GST_TYPE_AGGREGATOR_PAD);
  gst_element_class_add_static_pad_template_with_gtype (element_class, &src_template,
                                                        GST_TYPE_AGGREGATOR_PAD);
  gst_element_class_set_static_metadata (element_class, "Talking-head mouth compositor",
      "Filter/Editor/Video/Compositor/Talking head",
      "Warps the selected mouth images of a speaker database into a background video and "
      "blends them in without a seam",
      "talkinghead developers");

  agg_class->aggregate = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_aggregate);
  agg_class->get_next_time = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_get_next_time);
  agg_class->sink_event = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_sink_event);
  agg_class->sink_query = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_sink_query);
  agg_class->src_query = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_src_query);
  agg_class->flush = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_flush);
  agg_class->start = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_start);
  agg_class->stop = GST_DEBUG_FUNCPTR (gst_th_mouth_compositor_stop);
  /* the output has the video pad's caps, set from its CAPS event */
  agg_class->negotiate = NULL;
}

static void
gst_th_mouth_compositor_init (GstThMouthCompositor *self)
{
  GstPadTemplate *templ;

  templ = gst_static_pad_template_get (&video_template);
  self->video_pad = g_object_new (GST_TYPE_AGGREGATOR_PAD, "name", "video",
                                  "direction", GST_PAD_SINK, "template", templ, NULL);
  gst_object_unref (templ);
  gst_element_add_pad (GST_ELEMENT (self), GST_PAD (self->video_pad));

  templ = gst_static_pad_template_get (&units_template);
  self->units_pad = g_object_new (GST_TYPE_AGGREGATOR_PAD, "name", "units",
                                  "direction", GST_PAD_SINK, "template", templ, NULL);
  gst_object_unref (templ);
  gst_element_add_pad (GST_ELEMENT (self), GST_PAD (self->units_pad));

  self->mouth_x = DEFAULT_MOUTH_X;
  self->mouth_y = DEFAULT_MOUTH_Y;
  self->mouth_width = DEFAULT_MOUTH_WIDTH;
  self->mouth_height = DEFAULT_MOUTH_HEIGHT;
  self->mouth_angle = DEFAULT_MOUTH_ANGLE;
  self->feather = DEFAULT_FEATHER;
  self->color_match = DEFAULT_COLOR_MATCH;
  self->alpha = DEFAULT_ALPHA;
  self->debug_overlay = DEFAULT_DEBUG_OVERLAY;
  self->keep_background = DEFAULT_KEEP_BACKGROUND;
  self->cache_size = DEFAULT_CACHE_SIZE;
  self->kernel = DEFAULT_KERNEL;
  self->sharpness_match = DEFAULT_SHARPNESS_MATCH;
  self->rest_mouth = DEFAULT_REST_MOUTH;
  self->join_blend = DEFAULT_JOIN_BLEND;
  self->outline_clip = DEFAULT_OUTLINE_CLIP;
  self->jaw_follow = DEFAULT_JAW_FOLLOW;
  self->jaw_scratch = g_byte_array_new ();
  th_patch_init (&self->patch);
  g_mutex_init (&self->cache_lock);
  self->cache = g_hash_table_new_full (g_direct_hash, g_direct_equal, NULL, cached_mouth_free);
  g_queue_init (&self->lru);
  gst_video_info_init (&self->info);
}
