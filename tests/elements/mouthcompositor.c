/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of mouthcompositor: negotiation of every format, the mouth at
 * its placement, rest units and gaps, holes, EOS, live lag, alpha output, no
 * seam (on speakersrc's backgrounds and on videotestsrc patterns), bad input. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>
#include <unistd.h>

#include "th-db.h"
#include "th-rest-unit.h"
#include "th-stream.h"
/* the struct only: the API type is registered by the plugin */
#include "../../plugins/gstthplacementmeta.h"

#define W 320
#define H 240
#define FRAME (40 * GST_MSECOND)
#define UNITS_CAPS TH_MOUTH_UNITS_CAPS_NAME ", framerate=25/1"
/* The seam criterion: mean absolute difference of neighbouring pixels in the
 * blend border at most this much above the background's own, in 8-bit levels. */
#define SEAM_MARGIN 2.0

static const char *all_formats[] = {
  "I420", "YV12", "NV12", "NV21", "Y42B", "Y444", "YUY2", "UYVY", "RGBA", "BGRA", "ARGB",
  "ABGR", "RGBx", "BGRx", "xRGB", "xBGR", "RGB", "BGR",
};

static char *db_path;
static ThDb *db;
static guint mw, mh;

static void
db_setup (void)
{
  GError *error = NULL;
  int fd = g_file_open_tmp ("mouthcompositor-XXXXXX.thdb", &db_path, NULL);

  fail_unless (fd >= 0);
  g_close (fd, NULL);
  fail_unless (th_db_write_random (db_path, 300, 3, &error), "%s", error ? error->message : "");
  db = th_db_open (db_path, &error);
  fail_unless (db != NULL);
  th_db_mouth_size (db, &mw, &mh);
}

static void
db_teardown (void)
{
  th_db_unref (db);
  g_unlink (db_path);
  g_free (db_path);
}

typedef struct {
  GstElement *el;
  GstHarness *v, *u;
} Comp;

static void
comp_new_db (Comp *c, const char *database, const char *props, const char *video_caps)
{
  g_autofree char *desc = g_strdup_printf ("mouthcompositor database=\"%s\" %s", database,
                                           props ? props : "");
  GError *error = NULL;

  c->el = gst_parse_launch (desc, &error);
  fail_unless (c->el != NULL, "%s", error ? error->message : "");
  c->v = gst_harness_new_with_element (c->el, "video", "src");
  c->u = gst_harness_new_with_element (c->el, "units", NULL);
  if (video_caps)
    gst_harness_set_src_caps_str (c->v, video_caps);
  gst_harness_set_src_caps_str (c->u, UNITS_CAPS);
}

static void
comp_new (Comp *c, const char *props, const char *video_caps)
{
  comp_new_db (c, db_path, props, video_caps);
}

static void
comp_free (Comp *c)
{
  gst_harness_teardown (c->u);
  gst_harness_teardown (c->v);
  gst_object_unref (c->el);
}

static GstBuffer *
unit_buffer (guint unit, guint64 frame)
{
  ThMouthUnitRecord r = { .unit = unit, .phoneme = TH_PH_AA };
  GstBuffer *buf;

  if (unit == TH_UNIT_REST) {
    r.flags = TH_MOUTH_UNIT_REST;
    r.phoneme = TH_PH_SIL;
  }
  buf = gst_buffer_new_memdup (&r, sizeof (r));
  GST_BUFFER_PTS (buf) = frame * FRAME;
  GST_BUFFER_DURATION (buf) = FRAME;
  return buf;
}

static void
info_from_string (GstVideoInfo *info, const char *caps_str)
{
  GstCaps *caps = gst_caps_from_string (caps_str);
  fail_unless (gst_video_info_from_caps (info, caps));
  gst_caps_unref (caps);
}

/* A frame of one colour: COLOR holds the component values (R G B or Y U V). */
static GstBuffer *
solid_frame (const GstVideoInfo *info, guint64 frame, const guint8 color[3])
{
  GstBuffer *buf = gst_buffer_new_allocate (NULL, GST_VIDEO_INFO_SIZE (info), NULL);
  GstVideoFrame vf;

  fail_unless (gst_video_frame_map (&vf, info, buf, GST_MAP_WRITE));
  for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS (info); c++) {
    guint8 v = c < 3 ? color[c] : 255;
    for (gint y = 0; y < GST_VIDEO_FRAME_COMP_HEIGHT (&vf, c); y++) {
      guint8 *row = (guint8 *) GST_VIDEO_FRAME_COMP_DATA (&vf, c)
                    + (gsize) y * GST_VIDEO_FRAME_COMP_STRIDE (&vf, c);
      for (gint x = 0; x < GST_VIDEO_FRAME_COMP_WIDTH (&vf, c); x++)
        row[x * GST_VIDEO_FRAME_COMP_PSTRIDE (&vf, c)] = v;
    }
  }
  gst_video_frame_unmap (&vf);
  GST_BUFFER_PTS (buf) = frame * FRAME;
  GST_BUFFER_DURATION (buf) = FRAME;
  return buf;
}

static guint8
comp_at (GstVideoFrame *vf, guint c, gint cx, gint cy)
{
  return ((guint8 *) GST_VIDEO_FRAME_COMP_DATA (vf, c))
      [(gsize) cy * GST_VIDEO_FRAME_COMP_STRIDE (vf, c) + (gsize) cx * GST_VIDEO_FRAME_COMP_PSTRIDE (vf, c)];
}

/* RGB (0..255) -> the component C of the format's colour space (BT.601 limited
 * range for YUV: the default colorimetry of SD caps). */
static double
expected_comp (const GstVideoInfo *info, guint c, const guint8 *rgb)
{
  double r = rgb[0], g = rgb[1], b = rgb[2], y;

  if (!GST_VIDEO_INFO_IS_YUV (info))
    return rgb[c];
  y = 0.299 * r + 0.587 * g + 0.114 * b;
  switch (c) {
    case 0: return 16 + 219 * y / 255;
    case 1: return 128 + 224 * (b - y) / (2 * (1 - 0.114)) / 255;
    default: return 128 + 224 * (r - y) / (2 * (1 - 0.299)) / 255;
  }
}

static double
ellipse_r (double u, double v)
{
  double dx = (u - mw / 2.0) / (mw / 2.0), dy = (v - mh / 2.0) / (mh / 2.0);
  return sqrt (dx * dx + dy * dy);
}

static gboolean
buffers_equal (GstBuffer *a, GstBuffer *b)
{
  GstMapInfo ma, mb;
  gboolean eq;

  gst_buffer_map (a, &ma, GST_MAP_READ);
  gst_buffer_map (b, &mb, GST_MAP_READ);
  eq = ma.size == mb.size && memcmp (ma.data, mb.data, ma.size) == 0;
  gst_buffer_unmap (a, &ma);
  gst_buffer_unmap (b, &mb);
  return eq;
}

#define PLACE_1TO1 \
  "mouth-x=160 mouth-y=120 mouth-width=64 mouth-height=48 feather=0 color-match=false"

/* BACKGROUND (a frame of CAPS_STR) with the database's rest mouth of its frame
 * (the unit of the rest run at the frame's number on the 25 fps units grid)
 * composited as an ordinary unit by an element with PROPS: what that rest frame
 * must look like. */
static GstBuffer *
rest_composite (const char *props, const char *caps_str, GstBuffer *background)
{
  GstBuffer *in = gst_buffer_copy_deep (background), *out;
  guint64 k = GST_BUFFER_PTS_IS_VALID (background) ? GST_BUFFER_PTS (background) / FRAME : 0;
  guint first, n = th_db_rest_run (db, &first);
  Comp c;

  GST_BUFFER_PTS (in) = 0;
  comp_new (&c, props, caps_str);
  gst_harness_push (c.u, unit_buffer (th_rest_run_unit (first, n, k), 0));
  gst_harness_push (c.v, in);
  out = gst_harness_pull (c.v);
  comp_free (&c);
  fail_if (buffers_equal (background, out), "the rest mouth changes the background");
  return out;
}

/* Catmull-Rom (Keys a = -0.5), the default kernel */
static double
catmull_rom (double x)
{
  x = fabs (x);
  if (x < 1)
    return (1.5 * x - 2.5) * x * x + 1;
  if (x < 2)
    return ((-0.5 * x + 2.5) * x - 4) * x + 2;
  return 0;
}

/* Component K of the RGB image IMG (mw x mh) sampled bicubically at (U, V),
 * image coordinates (pixel centres at + 0.5), edges repeated. */
static double
bicubic_at (const guint8 *img, double u, double v, guint k)
{
  double fx = u - 0.5, fy = v - 0.5, sum = 0;
  gint ix = (gint) floor (fx), iy = (gint) floor (fy);

  for (gint j = iy - 1; j <= iy + 2; j++)
    for (gint i = ix - 1; i <= ix + 2; i++) {
      gint x = CLAMP (i, 0, (gint) mw - 1), y = CLAMP (j, 0, (gint) mh - 1);
      sum += catmull_rom (i - fx) * catmull_rom (j - fy) * img[((gsize) y * mw + x) * 3 + k];
    }
  return sum;
}

/* ---- negotiation and pixels --------------------------------------------- */

GST_START_TEST (test_formats_negotiate)
{
  for (guint f = 0; f < G_N_ELEMENTS (all_formats); f++) {
    g_autofree char *caps_str = g_strdup_printf (
        "video/x-raw, format=%s, width=%d, height=%d, framerate=25/1", all_formats[f], W, H);
    static const guint8 color[3] = { 100, 110, 140 };
    GstCaps *in = gst_caps_from_string (caps_str), *out;
    GstVideoInfo info;
    Comp c;

    comp_new (&c, NULL, caps_str);
    info_from_string (&info, caps_str);
    gst_harness_push (c.u, unit_buffer (5, 0));
    gst_harness_push (c.v, solid_frame (&info, 0, color));
    gst_buffer_unref (gst_harness_pull (c.v));
    out = gst_pad_get_current_caps (c.v->sinkpad);
    fail_unless (out != NULL);
    fail_unless (gst_caps_is_equal (in, out), "%s: %" GST_PTR_FORMAT, all_formats[f], out);
    gst_caps_unref (in);
    gst_caps_unref (out);
    comp_free (&c);
  }
}
GST_END_TEST;

/* The mouth image of a unit lands at the placement, 1:1, in every format: inside
 * the ellipse the pixels are the mouth's (in the format's colour space, chroma
 * averaged over its block), outside they are the background's. */
GST_START_TEST (test_mouth_at_placement)
{
  guint8 *mouth = g_malloc ((gsize) mw * mh * 3);
  const guint unit = 17;
  const gint x0 = 160 - (gint) mw / 2, y0 = 120 - (gint) mh / 2;

  fail_unless (th_db_mouth_image (db, unit, mouth, NULL));
  for (guint f = 0; f < G_N_ELEMENTS (all_formats); f++) {
    g_autofree char *caps_str = g_strdup_printf (
        "video/x-raw, format=%s, width=%d, height=%d, framerate=25/1", all_formats[f], W, H);
    static const guint8 color[3] = { 40, 90, 200 };
    GstBuffer *in, *out;
    GstVideoFrame vin, vout;
    GstVideoInfo info;
    guint checked = 0;
    Comp c;

    comp_new (&c, PLACE_1TO1, caps_str);
    info_from_string (&info, caps_str);
    in = solid_frame (&info, 0, color);
    gst_harness_push (c.u, unit_buffer (unit, 0));
    gst_harness_push (c.v, gst_buffer_copy_deep (in));
    out = gst_harness_pull (c.v);
    fail_unless (gst_video_frame_map (&vin, &info, in, GST_MAP_READ));
    fail_unless (gst_video_frame_map (&vout, &info, out, GST_MAP_READ));

    for (guint k = 0; k < 3; k++) {
      gint ws = GST_VIDEO_FORMAT_INFO_W_SUB (info.finfo, k);
      gint hs = GST_VIDEO_FORMAT_INFO_H_SUB (info.finfo, k);
      for (gint cy = 0; cy < GST_VIDEO_FRAME_COMP_HEIGHT (&vout, k); cy++)
        for (gint cx = 0; cx < GST_VIDEO_FRAME_COMP_WIDTH (&vout, k); cx++) {
          double sum = 0, rmin = 10, rmax = 0;
          gint n = 0;
          guint8 got = comp_at (&vout, k, cx, cy);
          for (gint y = cy << hs; y < (cy + 1) << hs; y++)
            for (gint x = cx << ws; x < (cx + 1) << ws; x++) {
              double r = ellipse_r (x - x0 + 0.5, y - y0 + 0.5);
              rmin = MIN (rmin, r);
              rmax = MAX (rmax, r);
              if (x - x0 >= 0 && x - x0 < (gint) mw && y - y0 >= 0 && y - y0 < (gint) mh)
                sum += expected_comp (&info, k, mouth + ((gsize) (y - y0) * mw + (x - x0)) * 3);
              n++;
            }
          if (rmax < 0.8) {
            double expect = sum / n;
            fail_unless (fabs (got - expect) <= 2.0, "%s comp %u (%d, %d): %u, expected %.1f",
                         all_formats[f], k, cx, cy, got, expect);
            checked++;
          } else if (rmin > 1.0) {
            fail_unless_equals_int (got, comp_at (&vin, k, cx, cy));
          }
        }
    }
    fail_unless (checked > 500, "%s: %u pixels checked", all_formats[f], checked);
    gst_video_frame_unmap (&vin);
    gst_video_frame_unmap (&vout);
    gst_buffer_unref (in);
    gst_buffer_unref (out);
    comp_free (&c);
  }
  g_free (mouth);
}
GST_END_TEST;

/* The placement meta wins over the properties. */
GST_START_TEST (test_placement_meta)
{
  const char *caps_str = "video/x-raw, format=RGB, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 40, 90, 200 };
  const float affine[6] = { 2.f, 0.f, 20.f, 0.f, 2.f, 30.f };
  GstVideoInfo info;
  GstBuffer *in, *out;
  GstMapInfo map;
  guint8 mouth[3];
  guint8 *all = g_malloc ((gsize) mw * mh * 3);
  Comp c;

  fail_unless (th_db_mouth_image (db, 9, all, NULL));
  comp_new (&c, PLACE_1TO1, caps_str);
  info_from_string (&info, caps_str);
  in = solid_frame (&info, 0, color);
  gst_buffer_add_meta (in, gst_meta_get_info ("GstThPlacementMeta"), NULL);
  {
    GstThPlacementMeta *m = (GstThPlacementMeta *)
        gst_buffer_get_meta (in, g_type_from_name ("GstThPlacementMetaAPI"));
    memcpy (m->affine, affine, sizeof (affine));
    m->mouth_width = mw;
    m->mouth_height = mh;
  }
  gst_harness_push (c.u, unit_buffer (9, 0));
  gst_harness_push (c.v, in);
  out = gst_harness_pull (c.v);
  /* frame pixel (85, 79), centre (85.5, 79.5), is mouth (32.75, 24.75): a
   * quarter pixel past the centres of mouth pixels 32 and 24, sampled bicubically */
  for (guint k = 0; k < 3; k++)
    mouth[k] = (guint8) CLAMP (lrint (bicubic_at (all, 32.75, 24.75, k)), 0, 255);
  gst_buffer_map (out, &map, GST_MAP_READ);
  {
    const guint8 *p = map.data + (gsize) (30 + 49) * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0)
                      + (20 + 65) * 3;
    const guint8 *far = map.data + (gsize) 120 * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0) + 160 * 3;
    for (guint k = 0; k < 3; k++)
      fail_unless (abs (p[k] - mouth[k]) <= 2, "comp %u: %u vs %u", k, p[k], mouth[k]);
    /* where the properties would have put it, the background stays */
    for (guint k = 0; k < 3; k++)
      fail_unless_equals_int (far[k], color[k]);
  }
  gst_buffer_unmap (out, &map);
  fail_unless (gst_buffer_get_meta (out, g_type_from_name ("GstThPlacementMetaAPI")) != NULL,
               "the meta stays on the output");
  gst_buffer_unref (out);
  comp_free (&c);
  g_free (all);
}
GST_END_TEST;


/* mouth-angle turns the mouth clockwise on screen: at 90 degrees mouth pixel
 * (u, v) lands at (160 - (v + 0.5 - 24), 120 + (u + 0.5 - 32)). */
GST_START_TEST (test_rotation)
{
  const char *caps_str = "video/x-raw, format=RGBx, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 40, 90, 200 };
  guint8 *mouth = g_malloc ((gsize) mw * mh * 3);
  GstVideoInfo info;
  GstBuffer *out;
  GstMapInfo map;
  guint checked = 0;
  Comp c;

  fail_unless (th_db_mouth_image (db, 21, mouth, NULL));
  comp_new (&c, PLACE_1TO1 " mouth-angle=90", caps_str);
  info_from_string (&info, caps_str);
  gst_harness_push (c.u, unit_buffer (21, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  out = gst_harness_pull (c.v);
  gst_buffer_map (out, &map, GST_MAP_READ);
  for (guint v = 0; v < mh; v += 3)
    for (guint u = 0; u < mw; u += 3) {
      gint x = 160 - ((gint) v + 1 - (gint) mh / 2), y = 120 + ((gint) u - (gint) mw / 2);
      const guint8 *p = map.data + (gsize) y * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0) + x * 4;
      if (ellipse_r (u + 0.5, v + 0.5) > 0.8)
        continue;
      for (guint k = 0; k < 3; k++)
        fail_unless (abs (p[k] - mouth[((gsize) v * mw + u) * 3 + k]) <= 2,
                     "(%u, %u) comp %u: %u vs %u", u, v, k, p[k],
                     mouth[((gsize) v * mw + u) * 3 + k]);
      checked++;
    }
  fail_unless (checked > 50);
  gst_buffer_unmap (out, &map);
  gst_buffer_unref (out);
  comp_free (&c);
  g_free (mouth);
}
GST_END_TEST;

/* BACKGROUND with unit U composited alone (no last frame to join from). */
static GstBuffer *
single_composite (const char *props, const char *caps_str, GstBuffer *background, guint u)
{
  GstBuffer *in = gst_buffer_copy_deep (background), *out;
  Comp c;

  GST_BUFFER_PTS (in) = 0;
  comp_new (&c, props, caps_str);
  gst_harness_push (c.u, unit_buffer (u, 0));
  gst_harness_push (c.v, in);
  out = gst_harness_pull (c.v);
  comp_free (&c);
  return out;
}

/* A unit that continues the last one's recording is drawn as it is; at a join
 * the last unit's recorded continuation is mixed in (join-blend), unless off. */
GST_START_TEST (test_join_blend)
{
  const char *caps_str = "video/x-raw, format=I420, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  const char *const props[2] = { NULL, "join-blend=0" };
  GstVideoInfo info;
  guint a = G_MAXUINT, b;

  for (guint u = 0; u + 2 < th_db_n_units (db) && a == G_MAXUINT; u++)
    if (th_db_units_consecutive (db, u, u + 1) && th_db_units_consecutive (db, u + 1, u + 2))
      a = u;
  fail_unless (a != G_MAXUINT, "no recorded run of three frames in the random database");
  b = a + 40;  /* another place of the database: no continuation of a + 1 */
  fail_if (th_db_units_consecutive (db, a + 1, b));

  for (guint p = 0; p < 2; p++) {
    GstBuffer *in[3], *out[3], *alone1, *alone2;
    Comp c;
    info_from_string (&info, caps_str);
    comp_new (&c, props[p], caps_str);
    for (guint f = 0; f < 3; f++) {
      in[f] = solid_frame (&info, f, color);
      gst_harness_push (c.u, unit_buffer (f == 2 ? b : a + f, f));
      gst_harness_push (c.v, gst_buffer_ref (in[f]));
      out[f] = gst_harness_pull (c.v);
    }
    alone1 = single_composite (props[p], caps_str, in[1], a + 1);
    alone2 = single_composite (props[p], caps_str, in[2], b);
    fail_unless (buffers_equal (alone1, out[1]), "a recorded continuation is drawn as it is");
    if (p == 0)
      fail_if (buffers_equal (alone2, out[2]), "a join mixes in the continuation");
    else
      fail_unless (buffers_equal (alone2, out[2]), "join-blend=0: no mixing");
    for (guint f = 0; f < 3; f++) {
      gst_buffer_unref (in[f]);
      gst_buffer_unref (out[f]);
    }
    gst_buffer_unref (alone1);
    gst_buffer_unref (alone2);
    comp_free (&c);
  }
}
GST_END_TEST;

/* ---- rest, gaps, holes, EOS ---------------------------------------------- */

/* Rest units and GAP events show the rest mouth: exactly the rest unit
 * composited; with rest-mouth=false the background stays as it is. */
GST_START_TEST (test_rest_mouth)
{
  const char *caps_str = "video/x-raw, format=I420, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *in, *out, *rest;
  Comp c;

  info_from_string (&info, caps_str);
  in = solid_frame (&info, 0, color);
  rest = rest_composite (NULL, caps_str, in);
  gst_buffer_unref (in);

  comp_new (&c, NULL, caps_str);
  /* a rest unit */
  in = solid_frame (&info, 0, color);
  gst_harness_push (c.u, unit_buffer (TH_UNIT_REST, 0));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_unless (buffers_equal (rest, out), "a rest unit shows the rest mouth");
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  /* a GAP event: the rest run's next frame */
  in = solid_frame (&info, 1, color);
  gst_buffer_unref (rest);
  rest = rest_composite (NULL, caps_str, in);
  fail_unless (gst_harness_push_event (c.u, gst_event_new_gap (FRAME, FRAME)));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_unless (buffers_equal (rest, out), "a gap shows the rest mouth");
  fail_unless_equals_uint64 (GST_BUFFER_PTS (out), FRAME);
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  /* and a speaking unit shows another mouth */
  in = solid_frame (&info, 2, color);
  gst_harness_push (c.u, unit_buffer (th_db_rest_unit (db) == 3 ? 4 : 3, 2));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_if (buffers_equal (in, out));
  fail_if (buffers_equal (rest, out));
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  comp_free (&c);

  /* rest-mouth=false: rest frames pass through untouched */
  comp_new (&c, "rest-mouth=false", caps_str);
  in = solid_frame (&info, 0, color);
  gst_harness_push (c.u, unit_buffer (TH_UNIT_REST, 0));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_unless (buffers_equal (in, out));
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  in = solid_frame (&info, 1, color);
  fail_unless (gst_harness_push_event (c.u, gst_event_new_gap (FRAME, FRAME)));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_unless (buffers_equal (in, out));
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  comp_free (&c);
  gst_buffer_unref (rest);
}
GST_END_TEST;

/* A hole in the units (frame 1 has none, frame 2's unit has come) is the rest
 * mouth; units at half the video rate cover two frames each. */
GST_START_TEST (test_hole_and_rates)
{
  const char *caps_str = "video/x-raw, format=RGBA, width=320, height=240, framerate=50/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *in[6], *out[6], *rest;
  Comp c;

  /* (a cache of one image: every new unit evicts the last) */
  comp_new (&c, "cache-size=1", caps_str);
  info_from_string (&info, caps_str);
  for (guint i = 0; i < 6; i++) {
    in[i] = solid_frame (&info, 0, color);
    GST_BUFFER_PTS (in[i]) = i * FRAME / 2;
    GST_BUFFER_DURATION (in[i]) = FRAME / 2;
  }
  /* (the hole is units frame 1, 40-80 ms) */
  rest = rest_composite (NULL, caps_str, in[2]);
  /* units 0 (0-40 ms) and 2 (80-120 ms) at 25 fps: video frames 0, 1 | 2, 3 | 4, 5 */
  gst_harness_push (c.u, unit_buffer (5, 0));
  for (guint i = 0; i < 6; i++) {
    /* (the units pad queues one unit: push the next once the last is over) */
    gst_harness_push (c.v, gst_buffer_ref (in[i]));
    if (i == 2)
      gst_harness_push (c.u, unit_buffer (6, 2));
    out[i] = gst_harness_pull (c.v);
  }
  fail_if (buffers_equal (in[0], out[0]));
  fail_unless (buffers_equal (out[0], out[1]), "one unit for two frames");
  fail_unless (buffers_equal (rest, out[2]), "the hole shows the rest mouth");
  fail_unless (buffers_equal (rest, out[3]), "the hole shows the rest mouth");
  gst_buffer_unref (rest);
  fail_if (buffers_equal (in[4], out[4]));
  fail_unless (buffers_equal (out[4], out[5]));
  fail_if (buffers_equal (out[0], out[4]), "another unit, another mouth");
  for (guint i = 0; i < 6; i++) {
    gst_buffer_unref (in[i]);
    gst_buffer_unref (out[i]);
  }
  comp_free (&c);
}
GST_END_TEST;

static void
wait_eos (GstHarness *h)
{
  GstEvent *ev;
  while ((ev = gst_harness_pull_event (h))) {
    gboolean eos = GST_EVENT_TYPE (ev) == GST_EVENT_EOS;
    gst_event_unref (ev);
    if (eos)
      return;
  }
  fail ("no EOS");
}

/* Units EOS ends the output after the last unit; with keep-background the
 * background goes on. */
GST_START_TEST (test_units_eos)
{
  const char *caps_str = "video/x-raw, format=NV12, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *in, *out;
  Comp c;

  info_from_string (&info, caps_str);

  comp_new (&c, NULL, caps_str);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  gst_buffer_unref (gst_harness_pull (c.v));
  fail_unless (gst_harness_push_event (c.u, gst_event_new_eos ()));
  gst_harness_push (c.v, solid_frame (&info, 1, color));
  wait_eos (c.v);
  fail_unless_equals_int (gst_harness_buffers_in_queue (c.v), 0);
  comp_free (&c);

  comp_new (&c, "keep-background=true", caps_str);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  gst_buffer_unref (gst_harness_pull (c.v));
  fail_unless (gst_harness_push_event (c.u, gst_event_new_eos ()));
  in = solid_frame (&info, 1, color);
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  {
    GstBuffer *rest = rest_composite (NULL, caps_str, in);
    fail_unless (buffers_equal (rest, out), "the rest mouth after the units' end");
    gst_buffer_unref (rest);
  }
  gst_buffer_unref (in);
  gst_buffer_unref (out);
  /* frames after that too */
  in = solid_frame (&info, 2, color);
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_if (buffers_equal (in, out), "the rest mouth, not the background");
  gst_buffer_unref (in);
  gst_buffer_unref (out);
  fail_unless (gst_harness_push_event (c.v, gst_event_new_eos ()));
  wait_eos (c.v);
  comp_free (&c);
}
GST_END_TEST;

/* Video EOS ends the output even with units left. */
GST_START_TEST (test_video_eos)
{
  const char *caps_str = "video/x-raw, format=BGRA, width=64, height=48, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  Comp c;

  info_from_string (&info, caps_str);
  comp_new (&c, NULL, caps_str);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  gst_buffer_unref (gst_harness_pull (c.v));
  gst_harness_push (c.u, unit_buffer (6, 1));
  fail_unless (gst_harness_push_event (c.v, gst_event_new_eos ()));
  wait_eos (c.v);
  comp_free (&c);
}
GST_END_TEST;

/* Live: the element adds a frame of latency; when the unit of a frame has not
 * come by its deadline the last unit is held for two frames, then the rest
 * mouth shows. */
GST_START_TEST (test_live_late_units)
{
  const char *caps_str = "video/x-raw, format=I420, width=160, height=120, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *in, *out[4];
  GstClockTime latency;
  Comp c;

  info_from_string (&info, caps_str);
  comp_new (&c, NULL, caps_str);
  gst_harness_set_upstream_latency (c.v, 0);
  gst_harness_set_upstream_latency (c.u, 0);
  gst_harness_use_testclock (c.v);

  in = solid_frame (&info, 0, color);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, gst_buffer_copy_deep (in));
  out[0] = gst_harness_pull (c.v);
  /* known once the video caps are in */
  latency = gst_harness_query_latency (c.v);
  fail_unless_equals_uint64 (latency, FRAME);
  fail_if (buffers_equal (in, out[0]));
  for (guint i = 1; i < 4; i++) {
    GstBuffer *frame = solid_frame (&info, i, color);
    gst_harness_push (c.v, frame);
    /* no unit: the element times out on the clock */
    fail_unless (gst_harness_crank_single_clock_wait (c.v));
    out[i] = gst_harness_pull (c.v);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (out[i]), i * FRAME);
  }
  fail_unless (buffers_equal (out[0], out[1]), "held");
  fail_unless (buffers_equal (out[0], out[2]), "held");
  {
    GstBuffer *at3 = solid_frame (&info, 3, color), *rest = rest_composite (NULL, caps_str, at3);
    fail_unless (buffers_equal (rest, out[3]), "then the rest mouth");
    gst_buffer_unref (rest);
    gst_buffer_unref (at3);
  }
  for (guint i = 0; i < 4; i++)
    gst_buffer_unref (out[i]);
  gst_buffer_unref (in);
  comp_free (&c);
}
GST_END_TEST;


/* A caps change on the video pad: the output follows, in the new format. */
GST_START_TEST (test_caps_change)
{
  const char *caps1 = "video/x-raw, format=I420, width=320, height=240, framerate=25/1";
  const char *caps2 = "video/x-raw, format=BGRx, width=160, height=120, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info1, info2;
  GstBuffer *in, *out;
  GstCaps *caps, *expect;
  Comp c;

  info_from_string (&info1, caps1);
  info_from_string (&info2, caps2);
  comp_new (&c, NULL, caps1);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, solid_frame (&info1, 0, color));
  gst_buffer_unref (gst_harness_pull (c.v));
  gst_harness_set_src_caps_str (c.v, caps2);
  in = solid_frame (&info2, 1, color);
  gst_harness_push (c.u, unit_buffer (6, 1));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_unless_equals_int (gst_buffer_get_size (out), GST_VIDEO_INFO_SIZE (&info2));
  fail_if (buffers_equal (in, out));
  caps = gst_pad_get_current_caps (c.v->sinkpad);
  expect = gst_caps_from_string (caps2);
  fail_unless (gst_caps_is_equal (caps, expect), "%" GST_PTR_FORMAT, caps);
  gst_caps_unref (caps);
  gst_caps_unref (expect);
  gst_buffer_unref (in);
  gst_buffer_unref (out);
  comp_free (&c);
}
GST_END_TEST;

/* A flush (a seek, a barge-in) drops what was queued and starts afresh. */
GST_START_TEST (test_flush)
{
  const char *caps_str = "video/x-raw, format=RGBA, width=160, height=120, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *in, *out;
  GstSegment segment;
  guint32 seqnum = gst_util_seqnum_next ();
  GstEvent *ev;
  Comp c;

  info_from_string (&info, caps_str);
  comp_new (&c, NULL, caps_str);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  gst_buffer_unref (gst_harness_pull (c.v));
  /* a unit for frame 1 waits; then both pads flush */
  gst_harness_push (c.u, unit_buffer (7, 1));
  for (guint k = 0; k < 2; k++) {
    GstHarness *h = k == 0 ? c.v : c.u;
    ev = gst_event_new_flush_start ();
    gst_event_set_seqnum (ev, seqnum);
    fail_unless (gst_harness_push_event (h, ev));
  }
  for (guint k = 0; k < 2; k++) {
    GstHarness *h = k == 0 ? c.v : c.u;
    ev = gst_event_new_flush_stop (TRUE);
    gst_event_set_seqnum (ev, seqnum);
    fail_unless (gst_harness_push_event (h, ev));
    gst_segment_init (&segment, GST_FORMAT_TIME);
    fail_unless (gst_harness_push_event (h, gst_event_new_segment (&segment)));
  }
  /* frame 0 again, with a rest unit: the flushed unit 7 is gone */
  in = solid_frame (&info, 0, color);
  gst_harness_push (c.u, unit_buffer (TH_UNIT_REST, 0));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_unless_equals_uint64 (GST_BUFFER_PTS (out), 0);
  {
    GstBuffer *rest = rest_composite (NULL, caps_str, in);
    fail_unless (buffers_equal (rest, out), "the rest mouth, not unit 7");
    gst_buffer_unref (rest);
  }
  gst_buffer_unref (in);
  gst_buffer_unref (out);
  comp_free (&c);
}
GST_END_TEST;

/* ---- sharpness -------------------------------------------------------------- */

/* RGB frame of grain: the sharp skin of a real recording. */
static GstBuffer *
grain_frame (const GstVideoInfo *info)
{
  GstBuffer *buf = gst_buffer_new_allocate (NULL, GST_VIDEO_INFO_SIZE (info), NULL);
  GstMapInfo map;

  gst_buffer_map (buf, &map, GST_MAP_WRITE);
  for (gint y = 0; y < GST_VIDEO_INFO_HEIGHT (info); y++)
    for (gint x = 0; x < GST_VIDEO_INFO_WIDTH (info); x++)
      for (guint c = 0; c < 3; c++) {
        guint32 h = (guint32) (x * 73856093u) ^ (guint32) (y * 19349663u) ^ (c * 83492791u);
        h ^= h >> 13;
        h *= 0x5bd1e995;
        h ^= h >> 15;
        map.data[y * GST_VIDEO_INFO_PLANE_STRIDE (info, 0) + x * 3 + c] = 140 + h % 41 - 20;
      }
  gst_buffer_unmap (buf, &map);
  GST_BUFFER_PTS (buf) = 0;
  GST_BUFFER_DURATION (buf) = FRAME;
  return buf;
}

/* Laplacian variance of the red channel inside the middle of the mouth. */
static double
mouth_detail (GstBuffer *buf, const GstVideoInfo *info)
{
  gint stride = GST_VIDEO_INFO_PLANE_STRIDE (info, 0);
  double s = 0, ss = 0;
  GstMapInfo map;
  guint n = 0;

  gst_buffer_map (buf, &map, GST_MAP_READ);
  for (gint y = 100; y < 140; y++)
    for (gint x = 120; x < 200; x++) {
      const guint8 *p = map.data + y * stride + x * 3;
      double l = (double) p[-3] + p[3] + p[-stride] + p[stride] - 4.0 * p[0];
      s += l;
      ss += l * l;
      n++;
    }
  gst_buffer_unmap (buf, &map);
  return ss / n - (s / n) * (s / n);
}

/* sharpness-match puts the detail that a 2x warp loses back, to the grain of
 * the background; on a flat background it changes nothing. */
GST_START_TEST (test_sharpness_match)
{
  const char *caps_str = "video/x-raw, format=RGB, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstBuffer *out[2][2];
  GstVideoInfo info;

  info_from_string (&info, caps_str);
  for (guint m = 0; m < 2; m++) {
    g_autofree char *props = g_strdup_printf ("mouth-x=160 mouth-y=120 mouth-width=128 "
                                              "sharpness-match=%s", m ? "true" : "false");
    for (guint b = 0; b < 2; b++) {
      Comp c;
      comp_new (&c, props, caps_str);
      gst_harness_push (c.u, unit_buffer (5, 0));
      gst_harness_push (c.v, b ? grain_frame (&info) : solid_frame (&info, 0, color));
      out[m][b] = gst_harness_pull (c.v);
      comp_free (&c);
    }
  }
  fail_unless (buffers_equal (out[0][0], out[1][0]), "a flat background: nothing to match");
  {
    double plain = mouth_detail (out[0][1], &info), matched = mouth_detail (out[1][1], &info);
    fail_unless (matched > 1.5 * plain, "detail %.1f matched, %.1f plain", matched, plain);
  }
  for (guint m = 0; m < 2; m++)
    for (guint b = 0; b < 2; b++)
      gst_buffer_unref (out[m][b]);
}
GST_END_TEST;

/* ---- alpha and the overlay ------------------------------------------------ */

GST_START_TEST (test_alpha)
{
  const char *caps_str = "video/x-raw, format=RGBA, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *out;
  GstMapInfo map;
  gint stride;
  Comp c;

  info_from_string (&info, caps_str);
  stride = GST_VIDEO_INFO_PLANE_STRIDE (&info, 0);
  comp_new (&c, "alpha=true " PLACE_1TO1, caps_str);
  gst_harness_push (c.u, unit_buffer (5, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  out = gst_harness_pull (c.v);
  gst_buffer_map (out, &map, GST_MAP_READ);
  fail_unless_equals_int (map.data[5 * stride + 5 * 4 + 3], 0);         /* background */
  fail_unless_equals_int (map.data[96 * stride + 128 * 4 + 3], 0);      /* patch corner */
  fail_unless_equals_int (map.data[120 * stride + 160 * 4 + 3], 255);   /* mouth */
  gst_buffer_unmap (out, &map);
  gst_buffer_unref (out);
  /* rest: the rest mouth is opaque too */
  gst_harness_push (c.u, unit_buffer (TH_UNIT_REST, 1));
  gst_harness_push (c.v, solid_frame (&info, 1, color));
  out = gst_harness_pull (c.v);
  gst_buffer_map (out, &map, GST_MAP_READ);
  fail_unless_equals_int (map.data[5 * stride + 5 * 4 + 3], 0);
  fail_unless_equals_int (map.data[120 * stride + 160 * 4 + 3], 255);
  gst_buffer_unmap (out, &map);
  gst_buffer_unref (out);
  comp_free (&c);
  /* without the rest mouth: transparent everywhere */
  comp_new (&c, "alpha=true rest-mouth=false " PLACE_1TO1, caps_str);
  gst_harness_push (c.u, unit_buffer (TH_UNIT_REST, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  out = gst_harness_pull (c.v);
  gst_buffer_map (out, &map, GST_MAP_READ);
  fail_unless_equals_int (map.data[120 * stride + 160 * 4 + 3], 0);
  gst_buffer_unmap (out, &map);
  gst_buffer_unref (out);
  comp_free (&c);

  /* alpha output needs video with alpha */
  comp_new (&c, "alpha=true", NULL);
  {
    GstCaps *caps = gst_caps_from_string (
        "video/x-raw, format=I420, width=320, height=240, framerate=25/1");
    fail_if (gst_pad_peer_query_accept_caps (c.v->srcpad, caps));
    gst_caps_unref (caps);
    caps = gst_caps_from_string ("video/x-raw, format=BGRA, width=320, height=240, framerate=25/1");
    fail_unless (gst_pad_peer_query_accept_caps (c.v->srcpad, caps));
    gst_caps_unref (caps);
  }
  comp_free (&c);
}
GST_END_TEST;

GST_START_TEST (test_debug_overlay)
{
  const char *caps_str = "video/x-raw, format=NV12, width=320, height=240, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBuffer *in, *out;
  GstMapInfo map;
  guint white = 0;
  Comp c;

  info_from_string (&info, caps_str);
  comp_new (&c, "debug-overlay=true", caps_str);
  in = solid_frame (&info, 0, color);
  gst_harness_push (c.u, unit_buffer (TH_UNIT_REST, 0));
  gst_harness_push (c.v, gst_buffer_ref (in));
  out = gst_harness_pull (c.v);
  fail_if (buffers_equal (in, out), "the overlay draws even on a rest frame");
  gst_buffer_map (out, &map, GST_MAP_READ);
  for (guint y = 0; y < 12; y++)
    for (guint x = 0; x < 40; x++)
      white += map.data[y * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0) + x] == 235;
  fail_unless (white > 10, "text in the top left corner");
  gst_buffer_unmap (out, &map);
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  comp_free (&c);
}
GST_END_TEST;

/* ---- no seam --------------------------------------------------------------- */

/* Mean absolute difference of horizontally and vertically neighbouring pixels
 * (all three channels of packed RGB) in the blend border: the pixels whose
 * distance to the mask's edge is between -1.5 and FEATHER + 1.5 frame pixels,
 * for the output and for the background itself. */
static void
seam_metric (const guint8 *out, const guint8 *bg, gint w, gint h, gint stride,
             const float a[6], double feather, double *m_out, double *m_bg)
{
  double det = (double) a[0] * a[4] - (double) a[1] * a[3], s = sqrt (fabs (det));
  double r_min = MIN (mw, mh) / 2.0 * s;   /* smaller radius in frame pixels */
  guint8 *band = g_malloc0 ((gsize) w * h);
  double so = 0, sb = 0;
  guint64 n = 0;

  for (gint y = 0; y < h; y++)
    for (gint x = 0; x < w; x++) {
      double X = x + 0.5 - a[2], Y = y + 0.5 - a[5];
      double u = (a[4] * X - a[1] * Y) / det, v = (-a[3] * X + a[0] * Y) / det;
      double d = (1.0 - ellipse_r (u, v)) * r_min;
      band[(gsize) y * w + x] = d >= -1.5 && d <= feather + 1.5;
    }
  for (gint y = 0; y < h; y++)
    for (gint x = 0; x < w; x++) {
      if (!band[(gsize) y * w + x])
        continue;
      for (guint dir = 0; dir < 2; dir++) {
        gint x2 = x + (dir == 0), y2 = y + (dir == 1);
        if (x2 >= w || y2 >= h || !band[(gsize) y2 * w + x2])
          continue;
        for (guint c = 0; c < 3; c++) {
          gsize p = (gsize) y * stride + x * 3 + c, q = (gsize) y2 * stride + x2 * 3 + c;
          so += abs (out[p] - out[q]);
          sb += abs (bg[p] - bg[q]);
        }
        n += 3;
      }
    }
  g_free (band);
  fail_unless (n > 100, "the border has pixels");
  *m_out = so / n;
  *m_bg = sb / n;
}

/* Composites UNITS over BACKGROUND (RGB), returns the worst seam excess (output
 * metric minus background metric) and the means over the units. */
static double
measure_seams (const char *database, const char *props, GstBuffer *background, const float a[6],
               double feather, const guint *units, guint n_units, double *mean_out,
               double *mean_bg)
{
  GstCaps *caps;
  GstVideoInfo info;
  double worst = -G_MAXDOUBLE, so = 0, sb = 0;
  Comp c;

  comp_new_db (&c, database, props, NULL);
  caps = gst_caps_new_simple ("video/x-raw", "format", G_TYPE_STRING, "RGB", "width", G_TYPE_INT,
                              W, "height", G_TYPE_INT, H, "framerate", GST_TYPE_FRACTION, 25, 1,
                              NULL);
  fail_unless (gst_video_info_from_caps (&info, caps));
  gst_harness_set_src_caps (c.v, caps);
  for (guint i = 0; i < n_units; i++) {
    GstBuffer *in = gst_buffer_copy_deep (background), *out;
    GstMapInfo mi, mo;
    double m_out, m_bg;

    GST_BUFFER_PTS (in) = i * FRAME;
    GST_BUFFER_DURATION (in) = FRAME;
    gst_harness_push (c.u, unit_buffer (units[i], i));
    gst_harness_push (c.v, in);
    out = gst_harness_pull (c.v);
    gst_buffer_map (background, &mi, GST_MAP_READ);
    gst_buffer_map (out, &mo, GST_MAP_READ);
    seam_metric (mo.data, mi.data, W, H, GST_VIDEO_INFO_PLANE_STRIDE (&info, 0), a, feather,
                 &m_out, &m_bg);
    gst_buffer_unmap (out, &mo);
    gst_buffer_unmap (background, &mi);
    gst_buffer_unref (out);
    worst = MAX (worst, m_out - m_bg);
    so += m_out;
    sb += m_bg;
  }
  comp_free (&c);
  *mean_out = so / n_units;
  *mean_bg = sb / n_units;
  return worst;
}

static const guint seam_units[] = { 0, 13, 42, 77, 101, 150, 199, 250 };

/* A W x H RGB frame from a launch line ending in raw video. */
static GstBuffer *
first_frame (const char *launch)
{
  GstHarness *h = gst_harness_new_parse (launch);
  GstBuffer *buf;
  GstBuffer *copy;

  gst_harness_play (h);
  buf = gst_harness_pull (h);
  fail_unless (buf != NULL);
  /* a deep copy, and the pulled one back to its pool (the leaks tracer counts it) */
  copy = gst_buffer_copy_deep (buf);
  gst_buffer_unref (buf);
  gst_harness_teardown (h);
  return copy;
}

/* speakersrc's background of the random database (its placement meta). */
GST_START_TEST (test_seam_speakersrc_random)
{
  g_autofree char *launch = g_strdup_printf (
      "speakersrc database=\"%s\" ! videoscale ! capsfilter caps=video/x-raw,format=RGB,width=%d,height=%d",
      db_path, W, H);
  GstBuffer *bg = first_frame (launch);
  GstThPlacementMeta *meta =
      (GstThPlacementMeta *) gst_buffer_get_meta (bg, g_type_from_name ("GstThPlacementMetaAPI"));
  double worst, m_out, m_bg;

  fail_unless (meta != NULL);
  worst = measure_seams (db_path, NULL, bg, meta->affine, 4.0, seam_units,
                         G_N_ELEMENTS (seam_units), &m_out, &m_bg);
  g_print ("seam, speakersrc random database: border %.3f, background %.3f, worst excess %.3f "
           "(margin %.1f)\n", m_out, m_bg, worst, SEAM_MARGIN);
  fail_unless (worst <= SEAM_MARGIN, "seam %.3f above the background's %.3f", worst, m_bg);

  /* the measure sees a seam: no colour matching and a hard edge */
  worst = measure_seams (db_path, "feather=0 color-match=false", bg, meta->affine, 0.0,
                         seam_units, G_N_ELEMENTS (seam_units), &m_out, &m_bg);
  g_print ("seam, same without colour matching or feather: border %.3f, background %.3f\n",
           m_out, m_bg);
  fail_unless (worst > SEAM_MARGIN, "a hard unmatched edge shows (%.3f)", worst);
  gst_buffer_unref (bg);
}
GST_END_TEST;

/* A textured background (shading, a fine pattern and noise) from speakersrc. */
GST_START_TEST (test_seam_speakersrc_textured)
{
  ThDbRandomOptions options;
  g_autoptr (ThDbWriter) writer = NULL;
  g_autofree char *path = NULL, *launch = NULL;
  guint8 *rgb = g_malloc ((gsize) W * H * 3);
  const float s = 2.f;
  const float placement[6] = { s, 0, W / 2.f - s * 32, 0, s, H * 0.7f - s * 24 };
  GRand *rand = g_rand_new_with_seed (9);
  GError *error = NULL;
  GstBuffer *bg;
  GstThPlacementMeta *meta;
  double worst, m_out, m_bg;
  int fd;

  th_db_random_options_init (&options, 300, 3);
  options.n_background = 0;
  writer = th_db_writer_new_random (&options);
  for (gint y = 0; y < H; y++)
    for (gint x = 0; x < W; x++) {
      double shade = 0.75 + 0.25 * sin (x * 0.021 + y * 0.013) - 0.1 * y / H;
      double fine = 6 * sin (x * 0.9) * sin (y * 0.7);
      for (guint c = 0; c < 3; c++) {
        static const double base[3] = { 210, 155, 135 };
        double v = base[c] * shade + fine + g_rand_int_range (rand, -5, 6);
        rgb[((gsize) y * W + x) * 3 + c] = (guint8) CLAMP (v, 0, 255);
      }
    }
  fail_unless (th_db_writer_add_background_frame (writer, W, H, rgb, placement, &error));
  fd = g_file_open_tmp ("mouthcompositor-XXXXXX.thdb", &path, NULL);
  g_close (fd, NULL);
  fail_unless (th_db_writer_write (writer, path, &error));

  launch = g_strdup_printf ("speakersrc database=\"%s\" ! capsfilter caps=video/x-raw,format=RGB", path);
  bg = first_frame (launch);
  meta = (GstThPlacementMeta *) gst_buffer_get_meta (bg,
                                                     g_type_from_name ("GstThPlacementMetaAPI"));
  fail_unless (meta != NULL);
  worst = measure_seams (path, NULL, bg, meta->affine, 4.0, seam_units,
                         G_N_ELEMENTS (seam_units), &m_out, &m_bg);
  g_print ("seam, speakersrc textured background: border %.3f, background %.3f, worst excess "
           "%.3f (margin %.1f)\n", m_out, m_bg, worst, SEAM_MARGIN);
  fail_unless (worst <= SEAM_MARGIN, "seam %.3f above the background's %.3f", worst, m_bg);
  gst_buffer_unref (bg);
  g_unlink (path);
  g_free (rgb);
  g_rand_free (rand);
}
GST_END_TEST;

/* videotestsrc patterns, placed by the properties. */
GST_START_TEST (test_seam_videotestsrc)
{
  static const char *patterns[] = { "gradient", "colors", "circular", "pinwheel", "smpte" };
  const float s = 2.f;
  const float a[6] = { s, 0, 160 - s * 32, 0, s, 150 - s * 24 };

  for (guint p = 0; p < G_N_ELEMENTS (patterns); p++) {
    g_autofree char *launch = g_strdup_printf (
        "videotestsrc pattern=%s ! capsfilter caps=video/x-raw,format=RGB,width=%d,height=%d,framerate=25/1",
        patterns[p], W, H);
    GstBuffer *bg = first_frame (launch);
    double worst, m_out, m_bg;

    worst = measure_seams (db_path, "mouth-x=160 mouth-y=150 mouth-width=128", bg, a, 4.0,
                           seam_units, G_N_ELEMENTS (seam_units), &m_out, &m_bg);
    g_print ("seam, videotestsrc pattern=%s: border %.3f, background %.3f, worst excess %.3f "
             "(margin %.1f)\n", patterns[p], m_out, m_bg, worst, SEAM_MARGIN);
    fail_unless (worst <= SEAM_MARGIN, "%s: seam %.3f above the background's %.3f", patterns[p],
                 worst, m_bg);
    gst_buffer_unref (bg);
  }
}
GST_END_TEST;

/* ---- bad input ------------------------------------------------------------ */

static GstMessage *
wait_error (GstBus *bus)
{
  GstMessage *msg = gst_bus_timed_pop_filtered (bus, 20 * GST_SECOND, GST_MESSAGE_ERROR);
  fail_unless (msg != NULL, "an error message");
  return msg;
}

static gboolean
error_mentions (GstMessage *msg, const char *text)
{
  GError *error = NULL;
  char *debug = NULL;
  gboolean found;

  gst_message_parse_error (msg, &error, &debug);
  found = strstr (error->message, text) || (debug && strstr (debug, text));
  if (!found)
    g_printerr ("error \"%s\" (%s) lacks \"%s\"\n", error->message, debug, text);
  g_error_free (error);
  g_free (debug);
  return found;
}

GST_START_TEST (test_bad_database)
{
  static const char *databases[] = { NULL, "/nonexistent/speaker.thdb", "random:x" };
  g_autofree char *garbage = NULL;
  int fd = g_file_open_tmp ("mouthcompositor-XXXXXX.thdb", &garbage, NULL);

  fail_unless (write (fd, "nothing", 7) == 7);
  g_close (fd, NULL);
  for (guint i = 0; i < G_N_ELEMENTS (databases) + 1; i++) {
    GstElement *el = gst_element_factory_make ("mouthcompositor", NULL);
    GstBus *bus = gst_bus_new ();
    GstMessage *msg;
    const char *name = i < G_N_ELEMENTS (databases) ? databases[i] : garbage;

    gst_element_set_bus (el, bus);
    if (name)
      g_object_set (el, "database", name, NULL);
    fail_unless_equals_int (gst_element_set_state (el, GST_STATE_PAUSED),
                            GST_STATE_CHANGE_FAILURE);
    msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    fail_unless (msg != NULL);
    fail_unless (error_mentions (msg, "database"));
    gst_message_unref (msg);
    gst_element_set_state (el, GST_STATE_NULL);
    gst_element_set_bus (el, NULL);
    gst_object_unref (bus);
    gst_object_unref (el);
  }
  g_unlink (garbage);
}
GST_END_TEST;

GST_START_TEST (test_bad_caps)
{
  GstCaps *caps;
  GstBus *bus;
  GstMessage *msg;
  GstElement *el;
  GstHarness *v, *u;
  g_autofree char *desc = g_strdup_printf ("mouthcompositor database=\"%s\"", db_path);

  /* video in a format the element does not take */
  el = gst_parse_launch (desc, NULL);
  v = gst_harness_new_with_element (el, "video", "src");
  caps = gst_caps_from_string ("video/x-raw, format=GRAY8, width=320, height=240, framerate=25/1");
  fail_if (gst_pad_peer_query_accept_caps (v->srcpad, caps));
  gst_caps_unref (caps);
  caps = gst_caps_from_string ("audio/x-raw, format=S16LE, rate=8000, channels=1");
  fail_if (gst_pad_peer_query_accept_caps (v->srcpad, caps));
  gst_caps_unref (caps);
  gst_harness_teardown (v);
  gst_object_unref (el);
  {
    /* in a pipeline: the link fails */
    g_autofree char *launch = g_strdup_printf (
        "videotestsrc ! video/x-raw,format=GRAY8 ! mouthcompositor database=\"%s\" ! fakesink",
        db_path);
    GError *error = NULL;
    GstElement *pipeline = gst_parse_launch (launch, &error);
    fail_unless (error != NULL && g_error_matches (error, GST_PARSE_ERROR, GST_PARSE_ERROR_LINK));
    g_error_free (error);
    gst_clear_object (&pipeline);
  }

  /* units without a framerate: a negotiation error that says so */
  el = gst_parse_launch (desc, NULL);
  bus = gst_bus_new ();
  gst_element_set_bus (el, bus);
  v = gst_harness_new_with_element (el, "video", "src");
  u = gst_harness_new_with_element (el, "units", NULL);
  caps = gst_caps_from_string (TH_MOUTH_UNITS_CAPS_NAME);
  gst_pad_push_event (u->srcpad, gst_event_new_caps (caps));
  gst_caps_unref (caps);
  {
    GstSegment segment;
    gst_segment_init (&segment, GST_FORMAT_TIME);
    gst_pad_push_event (u->srcpad, gst_event_new_segment (&segment));
  }
  msg = wait_error (bus);
  fail_unless (error_mentions (msg, "framerate"));
  gst_message_unref (msg);
  gst_harness_teardown (u);
  gst_harness_teardown (v);
  gst_element_set_bus (el, NULL);
  gst_object_unref (bus);
  gst_object_unref (el);

  /* another stream type on the units pad */
  el = gst_parse_launch (desc, NULL);
  u = gst_harness_new_with_element (el, "units", NULL);
  caps = gst_caps_from_string ("text/x-raw, format=utf8");
  fail_if (gst_pad_peer_query_accept_caps (u->srcpad, caps));
  gst_caps_unref (caps);
  gst_harness_teardown (u);
  gst_object_unref (el);
}
GST_END_TEST;

/* A unit the database does not have (unitselect on another database). */
GST_START_TEST (test_unknown_unit)
{
  const char *caps_str = "video/x-raw, format=I420, width=160, height=120, framerate=25/1";
  static const guint8 color[3] = { 100, 110, 140 };
  GstVideoInfo info;
  GstBus *bus = gst_bus_new ();
  GstMessage *msg;
  Comp c;

  info_from_string (&info, caps_str);
  comp_new (&c, NULL, caps_str);
  gst_element_set_bus (c.el, bus);
  gst_harness_push (c.u, unit_buffer (100000, 0));
  gst_harness_push (c.v, solid_frame (&info, 0, color));
  msg = wait_error (bus);
  fail_unless (error_mentions (msg, "not in the speaker database"));
  gst_message_unref (msg);
  gst_element_set_bus (c.el, NULL);
  comp_free (&c);
  gst_object_unref (bus);
}
GST_END_TEST;

static Suite *
mouthcompositor_suite (void)
{
  Suite *s = suite_create ("mouthcompositor");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_checked_fixture (tc, db_setup, db_teardown);
  tcase_add_test (tc, test_formats_negotiate);
  tcase_add_test (tc, test_mouth_at_placement);
  tcase_add_test (tc, test_placement_meta);
  tcase_add_test (tc, test_rotation);
  tcase_add_test (tc, test_rest_mouth);
  tcase_add_test (tc, test_join_blend);
  tcase_add_test (tc, test_hole_and_rates);
  tcase_add_test (tc, test_units_eos);
  tcase_add_test (tc, test_video_eos);
  tcase_add_test (tc, test_live_late_units);
  tcase_add_test (tc, test_caps_change);
  tcase_add_test (tc, test_flush);
  tcase_add_test (tc, test_sharpness_match);
  tcase_add_test (tc, test_alpha);
  tcase_add_test (tc, test_debug_overlay);
  tcase_add_test (tc, test_seam_speakersrc_random);
  tcase_add_test (tc, test_seam_speakersrc_textured);
  tcase_add_test (tc, test_seam_videotestsrc);
  tcase_add_test (tc, test_bad_database);
  tcase_add_test (tc, test_bad_caps);
  tcase_add_test (tc, test_unknown_unit);
  return s;
}

GST_CHECK_MAIN (mouthcompositor);
