/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of mouthcompositor's outline clip: with the face's outline on
 * the placement meta the mask ends inside it, in every format and in the alpha
 * output; outline-clip=false and frames without an outline keep the ellipse;
 * the meta keeps its outline through copies and scales; end to end, speakersrc
 * attaches a database's background outlines and the mouth stays inside them;
 * the pasted unit's own outline clips too. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>

#include "th-db.h"
#include "th-patch.h"
#include "th-rest-unit.h"
#include "th-stream.h"
/* the struct only: the API type is registered by the plugin */
#include "../../plugins/gstthplacementmeta.h"

#define FRAME (40 * GST_MSECOND)
#define UNITS_CAPS TH_MOUTH_UNITS_CAPS_NAME ", framerate=25/1"
#define UNIT 9

/* The placement: 2x at (20, 30), mouth u -> frame x = 2 u + 20, v -> 2 v + 30.
 * The outline: the face's left edge at u = 20 (frame x 60), its right one
 * beyond the mouth image, rows 6 and 7 below the chin. With the default
 * feather (4) the mask ends 5.5 pixels inside: frame pixels x <= 65 and (from
 * row 6's centre, v = 39) y >= 108 keep the background. */
static const float affine[6] = { 2.f, 0.f, 20.f, 0.f, 2.f, 30.f };
#define CUT_X 65
#define CUT_Y 108

static const char *all_formats[] = {
  "I420", "YV12", "NV12", "NV21", "Y42B", "Y444", "YUY2", "UYVY", "RGBA", "BGRA", "ARGB",
  "ABGR", "RGBx", "BGRx", "xRGB", "xBGR", "RGB", "BGR",
};

static char *db_path;
/* where write_outline_db puts unit 1's chin (the background's: v 40) */
static float unit1_chin_v = 43.f;
/* and unit 0's (the rest mouth), alone on its outline; NaN: unit 0 has none */
static float unit0_chin_v = NAN;
static guint mw, mh;

static void
db_setup (void)
{
  GError *error = NULL;
  int fd = g_file_open_tmp ("mouthcompositor-outline-XXXXXX.thdb", &db_path, NULL);
  ThDb *db;
  GstElement *el;

  /* loads the plugin, which registers the meta */
  el = gst_element_factory_make ("mouthcompositor", NULL);
  fail_unless (el != NULL);
  gst_object_unref (el);
  fail_unless (gst_meta_get_info ("GstThPlacementMeta") != NULL);
  fail_unless (fd >= 0);
  g_close (fd, NULL);
  fail_unless (th_db_write_random (db_path, 300, 3, &error), "%s", error ? error->message : "");
  db = th_db_open (db_path, &error);
  fail_unless (db != NULL);
  th_db_mouth_size (db, &mw, &mh);
  th_db_unref (db);
  fail_unless (mw == 64 && mh == 48, "the random database's mouth images are 64 x 48");
}

static void
db_teardown (void)
{
  g_unlink (db_path);
  g_free (db_path);
}

static void
test_outline (ThOutline *o, float scale)
{
  th_outline_unknown (o);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    o->left[k] = 20.f * scale;
    o->right[k] = 70.f * scale;
  }
  o->left[6] = o->right[6] = o->left[7] = o->right[7] = 32.f * scale;
  /* the chin, at frame row 110 (rows from 108 keep the background) */
  o->chin_u = 32.f * scale;
  o->chin_v = 40.f * scale;
}

/* A frame of CAPS_STR, one colour (component values, alpha 255), with the
 * placement meta (for a mouth image MW_META wide, the map scaled to it) and the
 * outline when WITH_OUTLINE. */
static GstBuffer *
background (const GstVideoInfo *info, guint mw_meta, gboolean with_outline)
{
  static const guint8 color[3] = { 40, 90, 200 };
  GstBuffer *buf = gst_buffer_new_allocate (NULL, GST_VIDEO_INFO_SIZE (info), NULL);
  float k = (float) mw / mw_meta;
  GstThPlacementMeta *m;
  GstVideoFrame vf;

  fail_unless (gst_video_frame_map (&vf, info, buf, GST_MAP_WRITE));
  for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS (info); c++)
    for (gint y = 0; y < GST_VIDEO_FRAME_COMP_HEIGHT (&vf, c); y++) {
      guint8 *row = (guint8 *) GST_VIDEO_FRAME_COMP_DATA (&vf, c)
                    + (gsize) y * GST_VIDEO_FRAME_COMP_STRIDE (&vf, c);
      for (gint x = 0; x < GST_VIDEO_FRAME_COMP_WIDTH (&vf, c); x++)
        row[x * GST_VIDEO_FRAME_COMP_PSTRIDE (&vf, c)] = c < 3 ? color[c] : 255;
    }
  gst_video_frame_unmap (&vf);
  GST_BUFFER_PTS (buf) = 0;
  GST_BUFFER_DURATION (buf) = FRAME;
  m = (GstThPlacementMeta *) gst_buffer_add_meta (buf, gst_meta_get_info ("GstThPlacementMeta"),
                                                 NULL);
  fail_unless (m != NULL);
  fail_if (m->has_outline, "a new meta has no outline");
  m->affine[0] = affine[0] * k;
  m->affine[1] = affine[1] * k;
  m->affine[2] = affine[2];
  m->affine[3] = affine[3] * k;
  m->affine[4] = affine[4] * k;
  m->affine[5] = affine[5];
  m->mouth_width = mw_meta;
  m->mouth_height = mh * mw_meta / mw;
  if (with_outline) {
    test_outline (&m->outline, 1.f / k);
    m->has_outline = TRUE;
  }
  return buf;
}

static GstBuffer *
unit_buffer_flags (guint unit, guint32 flags)
{
  ThMouthUnitRecord r = { .unit = unit, .phoneme = TH_PH_AA, .flags = flags };
  GstBuffer *buf = gst_buffer_new_memdup (&r, sizeof (r));

  GST_BUFFER_PTS (buf) = 0;
  GST_BUFFER_DURATION (buf) = FRAME;
  return buf;
}

static GstBuffer *
unit_buffer (guint unit)
{
  return unit_buffer_flags (unit, 0);
}

/* IN through a mouthcompositor on database DB with PROPS, showing the unit
 * record RECORD. */
static GstBuffer *
composite_record (const char *db, GstBuffer *record, const char *props, const char *caps_str,
                  GstBuffer *in)
{
  g_autofree char *desc = g_strdup_printf ("mouthcompositor database=\"%s\" %s", db, props);
  GError *error = NULL;
  GstElement *el = gst_parse_launch (desc, &error);
  GstHarness *v, *u;
  GstBuffer *out;

  fail_unless (el != NULL, "%s", error ? error->message : "");
  v = gst_harness_new_with_element (el, "video", "src");
  u = gst_harness_new_with_element (el, "units", NULL);
  gst_harness_set_src_caps_str (v, caps_str);
  gst_harness_set_src_caps_str (u, UNITS_CAPS);
  gst_harness_push (u, record);
  gst_harness_push (v, in);
  out = gst_harness_pull (v);
  fail_unless (out != NULL);
  gst_harness_teardown (u);
  gst_harness_teardown (v);
  gst_object_unref (el);
  return out;
}

/* ... showing unit U. */
static GstBuffer *
composite_unit (const char *db, guint unit, const char *props, const char *caps_str,
                GstBuffer *in)
{
  return composite_record (db, unit_buffer (unit), props, caps_str, in);
}

static GstBuffer *
composite (const char *props, const char *caps_str, GstBuffer *in)
{
  return composite_unit (db_path, UNIT, props, caps_str, in);
}

typedef struct {
  guint changed_beyond;   /* samples beyond the outline that differ from the input */
  guint checked_beyond;   /* samples wholly beyond it */
  gboolean mouth_shows;   /* the sample at the mouth's centre differs */
} Diff;

/* OUT against IN, per component sample: those whose frame pixels all lie
 * beyond the outline (x <= CUT_X or y >= CUT_Y), and the mouth's centre. */
static Diff
compare (const GstVideoInfo *info, GstBuffer *in, GstBuffer *out, guint n_comp)
{
  GstVideoFrame a, b;
  Diff d = { 0, 0, FALSE };

  fail_unless (gst_video_frame_map (&a, info, in, GST_MAP_READ));
  fail_unless (gst_video_frame_map (&b, info, out, GST_MAP_READ));
  for (guint c = 0; c < n_comp; c++) {
    const GstVideoFormatInfo *f = info->finfo;
    gint ws = GST_VIDEO_FORMAT_INFO_W_SUB (f, c), hs = GST_VIDEO_FORMAT_INFO_H_SUB (f, c);
    for (gint cy = 0; cy < GST_VIDEO_FRAME_COMP_HEIGHT (&a, c); cy++)
      for (gint cx = 0; cx < GST_VIDEO_FRAME_COMP_WIDTH (&a, c); cx++) {
        gsize off = (gsize) cy * GST_VIDEO_FRAME_COMP_STRIDE (&a, c)
                    + (gsize) cx * GST_VIDEO_FRAME_COMP_PSTRIDE (&a, c);
        gsize offb = (gsize) cy * GST_VIDEO_FRAME_COMP_STRIDE (&b, c)
                     + (gsize) cx * GST_VIDEO_FRAME_COMP_PSTRIDE (&b, c);
        guint8 va = ((guint8 *) GST_VIDEO_FRAME_COMP_DATA (&a, c))[off];
        guint8 vb = ((guint8 *) GST_VIDEO_FRAME_COMP_DATA (&b, c))[offb];
        gint x_last = ((cx + 1) << ws) - 1, y_first = cy << hs;
        if (x_last <= CUT_X || y_first >= CUT_Y) {
          d.checked_beyond++;
          d.changed_beyond += va != vb;
        }
        if (cx == (84 >> ws) && cy == (78 >> hs) && va != vb)
          d.mouth_shows = TRUE;
      }
  }
  gst_video_frame_unmap (&a);
  gst_video_frame_unmap (&b);
  return d;
}

/* Every format: beyond the outline the background is unchanged, the mouth
 * shows inside; outline-clip=false pastes beyond it (the outline cuts the
 * ellipse), and so does a frame without an outline. */
GST_START_TEST (test_clip_all_formats)
{
  for (guint f = 0; f < G_N_ELEMENTS (all_formats); f++) {
    g_autofree char *caps_str = g_strdup_printf (
        "video/x-raw, format=%s, width=320, height=240, framerate=25/1", all_formats[f]);
    GstVideoInfo info;
    GstCaps *caps = gst_caps_from_string (caps_str);
    GstBuffer *in, *ref, *out;
    Diff d;

    fail_unless (gst_video_info_from_caps (&info, caps));
    gst_caps_unref (caps);

    in = background (&info, mw, TRUE);
    ref = gst_buffer_copy_deep (in);
    out = composite ("", caps_str, in);
    d = compare (&info, ref, out, 3);
    fail_unless (d.checked_beyond > 5000, "%s", all_formats[f]);
    fail_unless_equals_int (d.changed_beyond, 0);
    fail_unless (d.mouth_shows, "%s: the mouth shows inside the outline", all_formats[f]);
    gst_buffer_unref (out);

    out = composite ("outline-clip=false", caps_str, gst_buffer_ref (ref));
    d = compare (&info, ref, out, 3);
    fail_unless (d.changed_beyond > 100, "%s: outline-clip=false changed only %u samples",
                 all_formats[f], d.changed_beyond);
    gst_buffer_unref (out);

    in = background (&info, mw, FALSE);
    out = composite ("", caps_str, in);
    d = compare (&info, ref, out, 3);
    fail_unless (d.changed_beyond > 100, "%s: no outline, no clip", all_formats[f]);
    gst_buffer_unref (out);
    gst_buffer_unref (ref);
  }
}
GST_END_TEST;

/* The alpha output is the clipped mask: transparent beyond the outline. */
GST_START_TEST (test_clip_alpha)
{
  const char *caps_str = "video/x-raw, format=RGBA, width=320, height=240, framerate=25/1";
  GstVideoInfo info;
  GstCaps *caps = gst_caps_from_string (caps_str);
  GstBuffer *out;
  GstMapInfo map;
  guint opaque_beyond[2] = { 0, 0 };

  fail_unless (gst_video_info_from_caps (&info, caps));
  gst_caps_unref (caps);
  for (guint pass = 0; pass < 2; pass++) {
    out = composite (pass ? "alpha=true outline-clip=false" : "alpha=true", caps_str,
                     background (&info, mw, TRUE));
    gst_buffer_map (out, &map, GST_MAP_READ);
    for (gint y = 0; y < 240; y++)
      for (gint x = 0; x < 320; x++)
        if (x <= CUT_X || y >= CUT_Y)
          opaque_beyond[pass] += map.data[(gsize) y * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0)
                                          + x * 4 + 3] != 0;
    fail_unless_equals_int (map.data[78 * GST_VIDEO_INFO_PLANE_STRIDE (&info, 0) + 84 * 4 + 3],
                            255);
    gst_buffer_unmap (out, &map);
    gst_buffer_unref (out);
  }
  fail_unless_equals_int (opaque_beyond[0], 0);
  fail_unless (opaque_beyond[1] > 100);
}
GST_END_TEST;

/* A meta for a mouth image twice the database's (map and outline with it) is
 * the same clip. */
GST_START_TEST (test_clip_meta_scale)
{
  const char *caps_str = "video/x-raw, format=RGB, width=320, height=240, framerate=25/1";
  GstVideoInfo info;
  GstCaps *caps = gst_caps_from_string (caps_str);
  GstBuffer *a, *b;
  GstMapInfo ma, mb;

  fail_unless (gst_video_info_from_caps (&info, caps));
  gst_caps_unref (caps);
  a = composite ("", caps_str, background (&info, mw, TRUE));
  b = composite ("", caps_str, background (&info, 2 * mw, TRUE));
  gst_buffer_map (a, &ma, GST_MAP_READ);
  gst_buffer_map (b, &mb, GST_MAP_READ);
  fail_unless (ma.size == mb.size && memcmp (ma.data, mb.data, ma.size) == 0);
  gst_buffer_unmap (a, &ma);
  gst_buffer_unmap (b, &mb);
  gst_buffer_unref (a);
  gst_buffer_unref (b);
}
GST_END_TEST;

/* The meta's outline survives a buffer copy and a scale (it is in mouth image
 * coordinates: the map scales, the outline stays). */
GST_START_TEST (test_meta_transforms)
{
  GstVideoInfo in_info, out_info;
  GstBuffer *in, *copy, *scaled;
  GstThPlacementMeta *m;
  GstVideoMetaTransform trans = { &in_info, &out_info };
  ThOutline o;

  gst_video_info_set_format (&in_info, GST_VIDEO_FORMAT_RGB, 320, 240);
  gst_video_info_set_format (&out_info, GST_VIDEO_FORMAT_RGB, 640, 480);
  in = background (&in_info, mw, TRUE);
  test_outline (&o, 1.f);

  copy = gst_buffer_copy (in);
  m = (GstThPlacementMeta *) gst_buffer_get_meta (copy, g_type_from_name ("GstThPlacementMetaAPI"));
  fail_unless (m != NULL && m->has_outline);
  fail_unless (memcmp (&m->outline, &o, sizeof (o)) == 0);
  gst_buffer_unref (copy);

  scaled = gst_buffer_new ();
  {
    GstMeta *src = gst_buffer_get_meta (in, g_type_from_name ("GstThPlacementMetaAPI"));
    fail_unless (src->info->transform_func (scaled, src, in,
                                            gst_video_meta_transform_scale_get_quark (), &trans));
  }
  m = (GstThPlacementMeta *) gst_buffer_get_meta (scaled,
                                                  g_type_from_name ("GstThPlacementMetaAPI"));
  fail_unless (m != NULL && m->has_outline);
  fail_unless (memcmp (&m->outline, &o, sizeof (o)) == 0);
  fail_unless (m->affine[0] == 4.f && m->affine[2] == 40.f);
  gst_buffer_unref (scaled);

  /* without an outline, none on the copy */
  gst_buffer_unref (in);
  in = background (&in_info, mw, FALSE);
  copy = gst_buffer_copy (in);
  m = (GstThPlacementMeta *) gst_buffer_get_meta (copy, g_type_from_name ("GstThPlacementMetaAPI"));
  fail_unless (m != NULL && !m->has_outline);
  gst_buffer_unref (copy);
  gst_buffer_unref (in);
}
GST_END_TEST;

/* A database of two units (a gradient mouth) and three 320 x 240 background
 * frames, one colour each, placed like the others here: frame 0 with the test
 * outline, frame 1 without one, frame 2 cut at u = 30 (frame x 80) instead. */
static char *
write_outline_db (gboolean unit_outline)
{
  const guint groups[1] = { 2 };
  g_autoptr (ThDbWriter) writer = th_db_writer_new (25, 1, 64, 48, 1, groups);
  g_autofree guint8 *mouth = g_malloc (64 * 48 * 3);
  g_autofree guint8 *bg = g_malloc ((gsize) 320 * 240 * 3);
  const float features[2] = { 0.5f, 0.25f }, geometry[TH_DB_N_GEOMETRY] = { 1, 2, 3, 4 };
  GError *error = NULL;
  ThOutline o;
  char *path;
  guint seq;
  int fd;

  for (guint v = 0; v < 48; v++)
    for (guint u = 0; u < 64; u++) {
      guint8 *px = mouth + ((gsize) v * 64 + u) * 3;
      px[0] = 220;
      px[1] = (guint8) (40 + 2 * u);
      px[2] = (guint8) (30 + 3 * v);
    }
  seq = th_db_writer_add_sequence (writer, "s0", FALSE);
  fail_unless (th_db_writer_add_unit (writer, seq, 0, TH_PH_AA, features, geometry, mouth, &error));
  fail_unless (th_db_writer_add_unit (writer, seq, 1, TH_PH_M, features, geometry, mouth, &error));
  for (guint i = 0; i < 3; i++) {
    for (gsize k = 0; k < (gsize) 320 * 240; k++) {
      bg[k * 3 + 0] = (guint8) (40 + 10 * i);
      bg[k * 3 + 1] = 90;
      bg[k * 3 + 2] = 200;
    }
    fail_unless (th_db_writer_add_background_frame (writer, 320, 240, bg, affine, &error));
  }
  test_outline (&o, 1.f);
  th_db_writer_set_background_outline (writer, 0, &o);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++)
    o.left[k] = 30.f;
  th_db_writer_set_background_outline (writer, 2, &o);
  if (unit_outline) {
    /* unit 1's recording: its face ends at u = 30 on the left (frame x 80) */
    th_outline_unknown (&o);
    for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
      o.left[k] = 30.f;
      o.right[k] = 80.f;
    }
    /* its chin 3 mouth pixels lower than the background's (6 frame pixels) */
    o.chin_u = 32.f;
    o.chin_v = unit1_chin_v;
    th_db_writer_set_unit_outline (writer, seq, 1, &o);
    if (!isnan (unit0_chin_v)) {
      th_outline_unknown (&o);
      o.chin_u = 32.f;
      o.chin_v = unit0_chin_v;
      th_db_writer_set_unit_outline (writer, seq, 0, &o);
    }
  }
  fd = g_file_open_tmp ("mouthcompositor-outline-XXXXXX.thdb", &path, NULL);
  fail_unless (fd >= 0);
  g_close (fd, NULL);
  fail_unless (th_db_writer_write (writer, path, &error), "%s", error ? error->message : "");
  return path;
}

/* speakersrc ! mouthcompositor on that database: each frame's mouth ends
 * inside that frame's outline (the background beyond it is the database's
 * frame, exactly), the frame without one keeps the ellipse. */
GST_START_TEST (test_speakersrc_outline)
{
  g_autofree char *path = write_outline_db (FALSE);
  g_autofree char *desc = g_strdup_printf (
      "speakersrc database=\"%s\" loop-mode=restart num-buffers=3 ! video/x-raw, format=RGB ! "
      "mouthcompositor database=\"%s\"", path, path);
  const gint cut_x[3] = { CUT_X, -1, 20 + 2 * 30 + 5 }; /* frame 1: none */
  GstHarness *h = gst_harness_new_parse (desc);
  g_autofree guint8 *bg = g_malloc ((gsize) 320 * 240 * 3);
  GError *error = NULL;
  ThDb *db = th_db_open (path, &error);

  fail_unless (db != NULL, "%s", error ? error->message : "");
  gst_harness_set_src_caps_str (h, UNITS_CAPS);
  gst_harness_play (h);
  for (guint f = 0; f < 3; f++) {
    GstBuffer *units = unit_buffer (0);
    GST_BUFFER_PTS (units) = f * FRAME;
    fail_unless_equals_int (gst_harness_push (h, units), GST_FLOW_OK);
  }
  gst_harness_push_event (h, gst_event_new_eos ());
  for (guint f = 0; f < 3; f++) {
    GstBuffer *out = gst_harness_pull (h);
    GstThPlacementMeta *m = (GstThPlacementMeta *) gst_buffer_get_meta (
        out, g_type_from_name ("GstThPlacementMetaAPI"));
    guint changed_beyond = 0, changed_left = 0, changed_inside = 0;
    GstMapInfo map;

    fail_unless (out != NULL);
    fail_unless (m != NULL);
    fail_unless_equals_int (m->has_outline, f != 1);
    fail_unless (th_db_background_frame (db, f, bg, NULL, &error));
    gst_buffer_map (out, &map, GST_MAP_READ);
    for (gint y = 0; y < 240; y++)
      for (gint x = 0; x < 320; x++)
        for (guint c = 0; c < 3; c++) {
          gboolean differs = map.data[(gsize) y * 960 + x * 3 + c] != bg[((gsize) y * 320 + x) * 3 + c];
          if (x <= (cut_x[f] >= 0 ? cut_x[f] : CUT_X))
            changed_left += differs;
          if (x <= cut_x[f] || (f == 0 && y >= CUT_Y))
            changed_beyond += differs;
          else if (x > 90 && y < CUT_Y)
            changed_inside += differs;
        }
    /* the mouth shows inside */
    fail_unless (changed_inside > 500, "frame %u: %u samples of the mouth", f, changed_inside);
    gst_buffer_unmap (out, &map);
    if (f == 1)
      fail_unless (changed_left > 100, "frame 1 has no outline: the ellipse reaches x <= %d",
                   CUT_X);
    else
      fail_unless_equals_int (changed_beyond, 0);
    gst_buffer_unref (out);
  }
  gst_harness_teardown (h);
  th_db_unref (db);
  g_unlink (path);
}
GST_END_TEST;

/* Samples of RGB frame OUT that differ from IN at x <= CUT (and y >= CUT_Y
 * when CHIN) and inside (x > 90, y < CUT_Y). */
static void
changed_rgb (GstBuffer *in, GstBuffer *out, gint cut, gboolean chin, guint *beyond,
             guint *inside)
{
  GstMapInfo a, b;

  *beyond = *inside = 0;
  gst_buffer_map (in, &a, GST_MAP_READ);
  gst_buffer_map (out, &b, GST_MAP_READ);
  for (gint y = 0; y < 240; y++)
    for (gint x = 0; x < 320; x++)
      for (guint c = 0; c < 3; c++) {
        gsize q = (gsize) y * 960 + x * 3 + c;
        if (x <= cut || (chin && y >= CUT_Y))
          *beyond += a.data[q] != b.data[q];
        else if (x > 90 && y < CUT_Y)
          *inside += a.data[q] != b.data[q];
      }
  gst_buffer_unmap (in, &a);
  gst_buffer_unmap (out, &b);
}

/* The unit's own outline (th_db_unit_outline) clips too: with the
 * background's, the mask stays inside both; without it, inside the unit's;
 * a unit without one, only the background's; outline-clip=false, neither. */
GST_START_TEST (test_unit_outline)
{
  const char *caps_str = "video/x-raw, format=RGB, width=320, height=240, framerate=25/1";
  g_autofree char *path = write_outline_db (TRUE);
  const gint unit_cut = 20 + 2 * 30 + 5; /* frame x 80, 5.5 in */
  GstVideoInfo info;
  GstCaps *caps = gst_caps_from_string (caps_str);
  GstBuffer *in, *out;
  guint beyond, inside;

  fail_unless (gst_video_info_from_caps (&info, caps));
  gst_caps_unref (caps);

  /* both: the unit's left edge (further in), the background's chin */
  in = background (&info, mw, TRUE);
  out = composite_unit (path, 1, "", caps_str, gst_buffer_ref (in));
  changed_rgb (in, out, unit_cut, TRUE, &beyond, &inside);
  fail_unless_equals_int (beyond, 0);
  fail_unless (inside > 500);
  gst_buffer_unref (out);
  /* unit 0 has none: the background's edge alone, so more shows left of the unit's */
  out = composite_unit (path, 0, "", caps_str, gst_buffer_ref (in));
  changed_rgb (in, out, CUT_X, TRUE, &beyond, &inside);
  fail_unless_equals_int (beyond, 0);
  changed_rgb (in, out, unit_cut, TRUE, &beyond, &inside);
  fail_unless (beyond > 50, "unit 0 is clipped by the background's outline only (%u)", beyond);
  gst_buffer_unref (out);
  gst_buffer_unref (in);

  /* a background without an outline: the unit's own */
  in = background (&info, mw, FALSE);
  out = composite_unit (path, 1, "", caps_str, gst_buffer_ref (in));
  changed_rgb (in, out, unit_cut, FALSE, &beyond, &inside);
  fail_unless_equals_int (beyond, 0);
  fail_unless (inside > 500);
  gst_buffer_unref (out);
  /* outline-clip=false: the ellipse */
  out = composite_unit (path, 1, "outline-clip=false", caps_str, gst_buffer_ref (in));
  changed_rgb (in, out, unit_cut, FALSE, &beyond, &inside);
  fail_unless (beyond > 100);
  gst_buffer_unref (out);
  gst_buffer_unref (in);
  g_unlink (path);
}
GST_END_TEST;

/* Where component 0 of column X crosses the middle of 40 .. 240 going down
 * (frame rows), in OUT. */
static float
edge_row (const GstVideoInfo *info, GstBuffer *out, gint x)
{
  GstVideoFrame f;
  float row = NAN;

  fail_unless (gst_video_frame_map (&f, info, out, GST_MAP_READ));
  for (gint y = CUT_Y; y < GST_VIDEO_FRAME_COMP_HEIGHT (&f, 0); y++) {
    const guint8 *d = GST_VIDEO_FRAME_COMP_DATA (&f, 0);
    gint st = GST_VIDEO_FRAME_COMP_STRIDE (&f, 0), ps = GST_VIDEO_FRAME_COMP_PSTRIDE (&f, 0);
    float a = d[(y - 1) * st + x * ps], b = d[y * st + x * ps];
    if (a < 140.f && b >= 140.f) {
      row = y - 1 + 0.5f + (140.f - a) / (b - a);
      break;
    }
  }
  gst_video_frame_unmap (&f);
  return row;
}

/* jaw-follow: the background's chin (row 110, its edge below the mask) moves to
 * the unit's, 6 frame pixels lower, in RGB and in I420's luma; a unit without a
 * chin, or jaw-follow=false, leaves it. */
GST_START_TEST (test_jaw_follow)
{
  static const char *formats[] = { "RGB", "I420" };
  g_autofree char *path = write_outline_db (TRUE);

  for (guint i = 0; i < G_N_ELEMENTS (formats); i++) {
    g_autofree char *caps_str = g_strdup_printf (
        "video/x-raw, format=%s, width=320, height=240, framerate=25/1", formats[i]);
    GstCaps *caps = gst_caps_from_string (caps_str);
    GstVideoInfo info;
    GstVideoFrame f;
    GstBuffer *in, *out;

    fail_unless (gst_video_info_from_caps (&info, caps));
    gst_caps_unref (caps);
    in = background (&info, mw, TRUE);
    /* the chin's edge: component 0 bright from frame row 110 down */
    fail_unless (gst_video_frame_map (&f, &info, in, GST_MAP_WRITE));
    for (gint y = 110; y < 240; y++)
      for (gint x = 0; x < 320; x++)
        ((guint8 *) GST_VIDEO_FRAME_COMP_DATA (&f, 0))[y * GST_VIDEO_FRAME_COMP_STRIDE (&f, 0)
                                                       + x * GST_VIDEO_FRAME_COMP_PSTRIDE (&f, 0)]
            = 240;
    gst_video_frame_unmap (&f);
    fail_unless (fabsf (edge_row (&info, in, 84) - 110.f) < 0.01f);

    out = composite_unit (path, 1, "", caps_str, gst_buffer_ref (in));
    fail_unless (fabsf (edge_row (&info, out, 84) - 116.f) < 0.3f, "%s: the chin at %.2f",
                 formats[i], edge_row (&info, out, 84));
    /* far to the side (past the jaw) it stays */
    fail_unless (fabsf (edge_row (&info, out, 2) - 110.f) < 0.01f);
    gst_buffer_unref (out);
    out = composite_unit (path, 1, "jaw-follow=false", caps_str, gst_buffer_ref (in));
    fail_unless (fabsf (edge_row (&info, out, 84) - 110.f) < 0.01f);
    gst_buffer_unref (out);
    out = composite_unit (path, 0, "", caps_str, gst_buffer_ref (in));
    fail_unless (fabsf (edge_row (&info, out, 84) - 110.f) < 0.01f, "unit 0 has no chin");
    gst_buffer_unref (out);
    gst_buffer_unref (in);
  }
  g_unlink (path);
}
GST_END_TEST;

/* At rest the jaw only closes: the rest mouth (unit 0, the database's rest run)
 * with its chin 3 mouth pixels below the background's leaves the background's
 * jaw; with it 3 above, the jaw closes up to it. */
GST_START_TEST (test_jaw_at_rest)
{
  const char *caps_str = "video/x-raw, format=RGB, width=320, height=240, framerate=25/1";
  GstCaps *caps = gst_caps_from_string (caps_str);
  GstVideoInfo info;

  fail_unless (gst_video_info_from_caps (&info, caps));
  gst_caps_unref (caps);
  for (int closing = 0; closing <= 1; closing++) {
    g_autofree char *path = NULL;
    GstBuffer *in, *out;
    GstVideoFrame f;
    ThDb *db;
    guint first, n;

    unit0_chin_v = closing ? 37.f : 43.f;
    path = write_outline_db (TRUE);
    db = th_db_open (path, NULL);
    fail_unless (db != NULL);
    n = th_db_rest_run (db, &first);
    fail_unless (n >= 1 && th_rest_run_unit (first, n, 0) == 0, "the rest mouth is unit 0");
    th_db_unref (db);

    in = background (&info, mw, TRUE);
    fail_unless (gst_video_frame_map (&f, &info, in, GST_MAP_WRITE));
    for (gint y = 110; y < 240; y++)
      for (gint x = 0; x < 320; x++)
        ((guint8 *) GST_VIDEO_FRAME_COMP_DATA (&f, 0))[y * GST_VIDEO_FRAME_COMP_STRIDE (&f, 0)
                                                       + x * GST_VIDEO_FRAME_COMP_PSTRIDE (&f, 0)]
            = 240;
    gst_video_frame_unmap (&f);
    out = composite_record (path, unit_buffer_flags (0, TH_MOUTH_UNIT_REST), "", caps_str,
                            gst_buffer_ref (in));
    if (closing)
      fail_unless (edge_row (&info, out, 84) < 104.5f || isnan (edge_row (&info, out, 84)),
                   "the jaw closes at rest (the chin's edge at %.2f)", edge_row (&info, out, 84));
    else
      fail_unless (fabsf (edge_row (&info, out, 84) - 110.f) < 0.01f,
                   "the jaw opens at rest (the chin's edge at %.2f)", edge_row (&info, out, 84));
    gst_buffer_unref (out);
    gst_buffer_unref (in);
    g_unlink (path);
  }
  unit0_chin_v = NAN;
}
GST_END_TEST;

/* At a join the continuation of the last unit is mixed in: its outline clips
 * too. Unit 1 then unit 0 (not its successor): the second frame mixes in
 * unit 1 (which has no successor itself) and so ends inside unit 1's outline,
 * though unit 0 has none; with join-blend=0 nothing is mixed and nothing clips. */
GST_START_TEST (test_join_outline)
{
  const char *caps_str = "video/x-raw, format=RGB, width=320, height=240, framerate=25/1";
  g_autofree char *path = write_outline_db (TRUE);
  const gint unit_cut = 20 + 2 * 30 + 5;
  GstVideoInfo info;
  GstCaps *caps = gst_caps_from_string (caps_str);

  fail_unless (gst_video_info_from_caps (&info, caps));
  gst_caps_unref (caps);
  for (guint pass = 0; pass < 2; pass++) {
    g_autofree char *desc = g_strdup_printf ("mouthcompositor database=\"%s\" join-blend=%s",
                                             path, pass ? "0" : "0.5");
    GstElement *el = gst_parse_launch (desc, NULL);
    GstHarness *v = gst_harness_new_with_element (el, "video", "src");
    GstHarness *u = gst_harness_new_with_element (el, "units", NULL);
    GstBuffer *in = background (&info, mw, FALSE), *out, *units;
    guint beyond, inside;

    gst_harness_set_src_caps_str (v, caps_str);
    gst_harness_set_src_caps_str (u, UNITS_CAPS);
    for (guint f = 0; f < 2; f++) {
      GstBuffer *frame = gst_buffer_copy_deep (in);
      units = unit_buffer (f == 0 ? 1 : 0);
      GST_BUFFER_PTS (units) = GST_BUFFER_PTS (frame) = f * FRAME;
      gst_harness_push (u, units);
      gst_harness_push (v, frame);
      out = gst_harness_pull (v);
      fail_unless (out != NULL);
      if (f == 1) {
        changed_rgb (in, out, unit_cut, FALSE, &beyond, &inside);
        if (pass == 0) {
          fail_unless_equals_int (beyond, 0);
        } else {
          fail_unless (beyond > 100, "no join, no clip (%u)", beyond);
        }
        fail_unless (inside > 500);
      }
      gst_buffer_unref (out);
    }
    gst_buffer_unref (in);
    gst_harness_teardown (u);
    gst_harness_teardown (v);
    gst_object_unref (el);
  }
  g_unlink (path);
}
GST_END_TEST;

static Suite *
mouthcompositor_outline_suite (void)
{
  Suite *s = suite_create ("mouthcompositor-outline");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_checked_fixture (tc, db_setup, db_teardown);
  tcase_add_test (tc, test_clip_all_formats);
  tcase_add_test (tc, test_clip_alpha);
  tcase_add_test (tc, test_clip_meta_scale);
  tcase_add_test (tc, test_meta_transforms);
  tcase_add_test (tc, test_speakersrc_outline);
  tcase_add_test (tc, test_unit_outline);
  tcase_add_test (tc, test_join_outline);
  tcase_add_test (tc, test_jaw_follow);
  tcase_add_test (tc, test_jaw_at_rest);
  return s;
}

GST_CHECK_MAIN (mouthcompositor_outline);
