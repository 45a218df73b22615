/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-bench-sharpness: how sharp the composited mouth is in the face, against
 * the recording itself, for mouthcompositor's kernels and detail matching.
 *
 *   th-bench-sharpness DATABASE [--frames N] [--own SEQUENCE] [--png PREFIX]
 *
 * The figure is the focus measure of the realism evaluation: the variance of
 * the 4-neighbour Laplacian of the luma over the mouth (an ellipse of 0.64 x
 * 0.5 of the mouth image's box around its centre, where the lips are) divided
 * by the same over the cheeks (the two upper corners of the mouth image's box
 * outside the blend ellipse: skin the compositor never touches), per frame,
 * averaged over the frames as variances (mouth mean / cheek mean).
 *
 * - recording: the database's background frames themselves (the speaker's own
 *   mouth, as recorded, in its own face);
 * - then each setting of mouthcompositor on the same frames (speakersrc, RGB,
 *   with the placement of each frame), the mouth of another unit every frame
 *   (unit 7919 i + 13 modulo the selectable units, as in speech), and the rest
 *   mouth;
 * - with --own SEQUENCE, the recorded sentence whose frames the background
 *   track is (th-build-db's reference clip, e.g. GRID's bbaf2n): frame i gets
 *   that sentence's unit of frame i, its own mouth, so that what is lost is
 *   only what the analysis and the compositor's resampling lose.
 *
 * It prints each setting's ratio and its fraction of the recording's (the
 * target: 1, i.e. the mouth as sharp relative to the cheek as recorded). With
 * --png the first frame of each setting is written, cropped to the mouth box
 * and enlarged 4x, to PREFIX-SETTING.png.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gst/gst.h>
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/video/video.h>

#include "th-db-png.h"
#include "th-db.h"
#include "th-sharpness.h"
#include "th-stream.h"

static int n_frames = 150;
static char *png_prefix = NULL;
static char *own = NULL;

static GOptionEntry entries[] = {
  { "frames", 'n', 0, G_OPTION_ARG_INT, &n_frames,
    "Background frames measured (150; at most the track's)", "N" },
  { "own", 0, 0, G_OPTION_ARG_STRING, &own,
    "Also composite this sequence's own units (the background track's sentence)", "SEQUENCE" },
  { "png", 0, 0, G_OPTION_ARG_FILENAME, &png_prefix,
    "Write the first frame's mouth of each setting to PREFIX-SETTING.png", "PREFIX" },
  { NULL }
};

typedef enum { OTHER, REST, OWN } Mouths;

typedef struct {
  const char *name;
  const char *kernel;      /* mouthcompositor's kernel property */
  gboolean sharpness;      /* its sharpness-match */
  Mouths mouths;           /* which units */
} Setting;

static const Setting settings[] = {
  { "bilinear", "bilinear", FALSE, OTHER },
  { "bicubic", "bicubic", FALSE, OTHER },
  { "lanczos3", "lanczos3", FALSE, OTHER },
  { "bicubic+match", "bicubic", TRUE, OTHER },
  { "lanczos3+match", "lanczos3", TRUE, OTHER },
  { "rest bicubic+match", "bicubic", TRUE, REST },
  { "own bilinear", "bilinear", FALSE, OWN },
  { "own bicubic", "bicubic", FALSE, OWN },
  { "own bicubic+match", "bicubic", TRUE, OWN },
  { "own lanczos3+match", "lanczos3", TRUE, OWN },
};

/* Region masks of one frame from its placement: 1 mouth, 2 cheek, 0 neither. */
static void
regions (const float a[6], guint mw, guint mh, guint w, guint h, guint8 *mask)
{
  double det = (double) a[0] * a[4] - (double) a[1] * a[3];

  for (guint y = 0; y < h; y++)
    for (guint x = 0; x < w; x++) {
      double X = x + 0.5 - a[2], Y = y + 0.5 - a[5];
      double u = (a[4] * X - a[1] * Y) / det, v = (-a[3] * X + a[0] * Y) / det;
      double eu = (u - mw / 2.0) / (mw / 2.0), ev = (v - mh / 2.0) / (mh / 2.0);
      double mu = (u - mw / 2.0) / (0.32 * mw), mv = (v - mh / 2.0) / (0.25 * mh);
      guint8 r = 0;
      if (mu * mu + mv * mv <= 1.0)
        r = 1;
      else if (u >= 0 && u < mw && v >= 0 && v < 0.35 * mh && eu * eu + ev * ev > 1.1)
        r = 2;
      mask[(gsize) y * w + x] = r;
    }
}

/* Focus measures of one RGB frame: mouth and cheek Laplacian variances. */
static void
measure (const guint8 *rgb, gsize stride, const float a[6], guint mw, guint mh, guint w,
         guint h, double *mouth, double *cheek)
{
  g_autofree guint8 *luma = g_malloc ((gsize) w * h);
  g_autofree guint8 *mask = g_malloc ((gsize) w * h);
  g_autofree guint8 *only = g_malloc ((gsize) w * h);
  ThPlane plane = { luma, w, 1, (gint) w, (gint) h, 0, 0 };

  for (guint y = 0; y < h; y++)
    for (guint x = 0; x < w; x++) {
      const guint8 *p = rgb + y * stride + x * 3;
      luma[(gsize) y * w + x] = (guint8) CLAMP (lrint (0.299 * p[0] + 0.587 * p[1]
                                                       + 0.114 * p[2]), 0, 255);
    }
  regions (a, mw, mh, w, h, mask);
  for (gsize k = 0; k < (gsize) w * h; k++)
    only[k] = mask[k] == 1;
  *mouth = th_laplacian_variance (&plane, only, w, NULL);
  for (gsize k = 0; k < (gsize) w * h; k++)
    only[k] = mask[k] == 2;
  *cheek = th_laplacian_variance (&plane, only, w, NULL);
}

/* The mouth box of frame RGB enlarged 4x, as PNG. */
static void
write_crop (const char *name, const guint8 *rgb, gsize stride, const float a[6], guint mw,
            guint mh, guint w, guint h)
{
  g_autofree char *path = g_strdup_printf ("%s-%s.png", png_prefix, name);
  gint x0 = (gint) floor (a[2]), y0 = (gint) floor (a[5]);
  gint cw = (gint) ceil (a[0] * mw) + 1, ch = (gint) ceil (a[4] * mh) + 1;
  g_autofree guint8 *out = g_malloc0 ((gsize) cw * 4 * ch * 4 * 3);
  GError *error = NULL;

  for (gint y = 0; y < ch * 4; y++)
    for (gint x = 0; x < cw * 4; x++) {
      gint sx = CLAMP (x0 + x / 4, 0, (gint) w - 1), sy = CLAMP (y0 + y / 4, 0, (gint) h - 1);
      memcpy (out + ((gsize) y * cw * 4 + x) * 3, rgb + sy * stride + sx * 3, 3);
    }
  if (!th_db_png_write (path, out, cw * 4, ch * 4, &error)) {
    g_printerr ("th-bench-sharpness: %s\n", error->message);
    g_clear_error (&error);
  }
}

static GstElement *
make (GstElement *bin, const char *factory, const char *name)
{
  GstElement *e = gst_element_factory_make (factory, name);
  if (!e) {
    g_printerr ("th-bench-sharpness: no element %s (GST_PLUGIN_PATH=build/plugins?)\n",
                factory);
    exit (1);
  }
  gst_bin_add (GST_BIN (bin), e);
  return e;
}

/* Runs one setting over N frames; mean mouth and cheek variances. */
static gboolean
run_setting (const Setting *s, const char *database, const ThDb *db, guint n, guint own_first,
             double *mouth, double *cheek)
{
  GstElement *pipeline = gst_pipeline_new (NULL);
  GstElement *src = make (pipeline, "speakersrc", NULL);
  GstElement *caps = make (pipeline, "capsfilter", NULL);
  GstElement *comp = make (pipeline, "mouthcompositor", NULL);
  GstElement *sink = make (pipeline, "appsink", NULL);
  GstElement *units = make (pipeline, "appsrc", NULL);
  GstCaps *vcaps = gst_caps_from_string ("video/x-raw, format=RGB");
  GstCaps *ucaps;
  guint n_sel = th_db_n_selectable_units (db), mw, mh, got = 0;
  gboolean ok = TRUE;
  guint fps_n, fps_d;

  th_db_mouth_size (db, &mw, &mh);
  th_db_fps (db, &fps_n, &fps_d);
  ucaps = gst_caps_new_simple (TH_MOUTH_UNITS_CAPS_NAME, "framerate", GST_TYPE_FRACTION,
                               (gint) fps_n, (gint) fps_d, NULL);
  g_object_set (src, "database", database, "num-buffers", (gint) n, NULL);
  g_object_set (caps, "caps", vcaps, NULL);
  gst_util_set_object_arg (G_OBJECT (comp), "kernel", s->kernel);
  g_object_set (comp, "database", database, "sharpness-match", s->sharpness, NULL);
  g_object_set (sink, "sync", FALSE, NULL);
  g_object_set (units, "caps", ucaps, "format", GST_FORMAT_TIME, "max-bytes", (guint64) 0, NULL);
  gst_caps_unref (vcaps);
  gst_caps_unref (ucaps);
  if (!gst_element_link_many (src, caps, comp, sink, NULL)
      || !gst_element_link_pads (units, "src", comp, "units")) {
    g_printerr ("th-bench-sharpness: could not link the pipeline\n");
    gst_object_unref (pipeline);
    return FALSE;
  }
  for (guint i = 0; i < n; i++) {
    ThMouthUnitRecord r = { .unit = (guint) (((guint64) i * 7919 + 13) % MAX (n_sel, 1)),
                            .phoneme = TH_PH_AA };
    GstBuffer *buf;
    if (s->mouths == OWN)
      r.unit = own_first + i;
    if (s->mouths == REST) {
      r.unit = TH_UNIT_REST;
      r.flags = TH_MOUTH_UNIT_REST;
      r.phoneme = TH_PH_SIL;
    }
    buf = gst_buffer_new_memdup (&r, sizeof (r));
    GST_BUFFER_PTS (buf) = gst_util_uint64_scale (i, GST_SECOND * fps_d, fps_n);
    GST_BUFFER_DURATION (buf) = gst_util_uint64_scale (i + 1, GST_SECOND * fps_d, fps_n)
                                - GST_BUFFER_PTS (buf);
    gst_app_src_push_buffer (GST_APP_SRC (units), buf);
  }
  gst_app_src_end_of_stream (GST_APP_SRC (units));

  *mouth = *cheek = 0;
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  for (;;) {
    GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink));
    GstVideoFrame frame;
    GstVideoInfo info;
    float a[6];
    double m, c;
    if (!sample)
      break;
    gst_video_info_from_caps (&info, gst_sample_get_caps (sample));
    if (!gst_video_frame_map (&frame, &info, gst_sample_get_buffer (sample), GST_MAP_READ)) {
      gst_sample_unref (sample);
      ok = FALSE;
      break;
    }
    th_db_background_placement (db, got, a);
    measure (GST_VIDEO_FRAME_PLANE_DATA (&frame, 0), GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0), a,
             mw, mh, info.width, info.height, &m, &c);
    if (got == 0 && png_prefix) {
      g_autofree char *name = g_strdelimit (g_strdup (s->name), " +", '-');
      write_crop (name, GST_VIDEO_FRAME_PLANE_DATA (&frame, 0),
                  GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0), a, mw, mh, info.width, info.height);
    }
    *mouth += m;
    *cheek += c;
    got++;
    gst_video_frame_unmap (&frame);
    gst_sample_unref (sample);
  }
  {
    GstBus *bus = gst_element_get_bus (pipeline);
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      GError *error = NULL;
      gst_message_parse_error (msg, &error, NULL);
      g_printerr ("th-bench-sharpness: %s: %s\n", s->name, error->message);
      g_error_free (error);
      gst_message_unref (msg);
      ok = FALSE;
    }
    gst_object_unref (bus);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
  if (got == 0)
    ok = FALSE;
  *mouth /= MAX (got, 1);
  *cheek /= MAX (got, 1);
  return ok;
}

int
main (int argc, char **argv)
{
  GOptionContext *context = g_option_context_new ("DATABASE - mouth sharpness against the cheek");
  GError *error = NULL;
  g_autoptr (ThDb) db = NULL;
  guint n, w, h, mw, mh, own_first = 0, own_n = 0;
  double rec_mouth = 0, rec_cheek = 0, rec_ratio;
  g_autofree guint8 *rgb = NULL;

  g_option_context_add_main_entries (context, entries, NULL);
  g_option_context_add_group (context, gst_init_get_option_group ());
  if (!g_option_context_parse (context, &argc, &argv, &error) || argc != 2) {
    g_printerr ("th-bench-sharpness: %s\n", error ? error->message : "give one database");
    return 2;
  }
  g_option_context_free (context);
  db = th_db_open (argv[1], &error);
  if (!db) {
    g_printerr ("th-bench-sharpness: %s\n", error->message);
    return 1;
  }
  n = MIN ((guint) MAX (n_frames, 1), th_db_n_background_frames (db));
  if (n == 0) {
    g_printerr ("th-bench-sharpness: %s has no background frames to measure on\n", argv[1]);
    return 1;
  }
  if (own) {
    gint s = th_db_find_sequence (db, own);
    if (s < 0) {
      g_printerr ("th-bench-sharpness: no sequence %s in %s\n", own, argv[1]);
      return 1;
    }
    th_db_sequence_units (db, (guint) s, &own_first, &own_n);
    if (own_n < n) {
      g_printerr ("th-bench-sharpness: %s has %u units, fewer than the %u frames measured\n",
                  own, own_n, n);
      return 1;
    }
  }
  th_db_background_size (db, &w, &h);
  th_db_mouth_size (db, &mw, &mh);
  rgb = g_malloc ((gsize) w * h * 3);
  for (guint i = 0; i < n; i++) {
    float a[6];
    double m, c;
    if (!th_db_background_frame (db, i, rgb, a, &error)) {
      g_printerr ("th-bench-sharpness: %s\n", error->message);
      return 1;
    }
    measure (rgb, (gsize) w * 3, a, mw, mh, w, h, &m, &c);
    if (i == 0 && png_prefix)
      write_crop ("recording", rgb, (gsize) w * 3, a, mw, mh, w, h);
    rec_mouth += m / n;
    rec_cheek += c / n;
  }
  rec_ratio = rec_mouth / MAX (rec_cheek, 1e-9);
  g_print ("th-bench-sharpness: %s, %u background frames of %ux%u, mouth images %ux%u\n",
           argv[1], n, w, h, mw, mh);
  g_print ("Laplacian variance of the luma, mouth / cheek (fraction of the recording's)\n");
  g_print ("  %-20s mouth %8.1f  cheek %8.1f  ratio %6.3f\n", "recording", rec_mouth, rec_cheek,
           rec_ratio);
  gst_init (NULL, NULL);
  for (guint k = 0; k < G_N_ELEMENTS (settings); k++) {
    double m, c, ratio;
    if (settings[k].mouths == OWN && !own)
      continue;
    if (!run_setting (&settings[k], argv[1], db, n, own_first, &m, &c))
      return 1;
    ratio = m / MAX (c, 1e-9);
    g_print ("  %-20s mouth %8.1f  cheek %8.1f  ratio %6.3f  (%.2f)\n", settings[k].name, m, c,
             ratio, ratio / MAX (rec_ratio, 1e-9));
  }
  return 0;
}
