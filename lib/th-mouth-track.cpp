/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mouth-track.cpp: face finding (Haar), head-motion compensation (ECC) and
 * normalized mouth extraction over OpenCV, behind the C API of th-mouth-track.h. */
#include "th-mouth-track.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/video/tracking.hpp>

extern "C" {
G_DEFINE_QUARK (th-mouth-track-error-quark, th_mouth_track_error)
}

/* Proportions of a frontal face in the Haar face box (measured on GRID s1 and
 * typical of haarcascade_frontalface_default): the mouth centre lies at 0.775 of
 * the box height, the lips are 0.28 box widths wide and 0.13 high. */
#define MOUTH_Y_IN_FACE 0.775f
#define MOUTH_W_IN_FACE 0.28f
#define MOUTH_H_IN_FACE 0.13f
/* The rigid part of the face ends this many mouth widths above the lips: below it
 * lips, jaw and chin move with speech. */
#define RIGID_MARGIN 0.15f

struct _ThMouthReference {
  gint refcount;
  ThMouthTrackParams params;
  guint width, height;
  ThRect face, mouth;
  float window[6];                 /* normalized window -> reference frame */
  cv::Rect crop;                   /* the template: the face box in the reference */
  std::vector<cv::Mat> templ;      /* CV_32F gray, one per pyramid level */
  std::vector<cv::Mat> templ_mask; /* CV_8U 0/255, template coordinates */
};

struct _ThMouthTracker {
  ThMouthReference *ref;
  cv::Mat warp;       /* CV_32F 2x3: template coordinates -> frame coordinates */
  gboolean first;     /* the next frame starts a recording: search coarse to fine */
};

extern "C" void
th_mouth_track_params_init (ThMouthTrackParams *params)
{
  g_return_if_fail (params != NULL);
  params->mouth_width = 64;
  params->mouth_height = 48;
  params->window_scale = 1.6f;
  params->model = TH_MOTION_EUCLIDEAN;
  params->pyramid_levels = 3;
  params->max_iterations = 60;
  params->epsilon = 1e-5;
  params->register_from = 0.52f;
}

extern "C" const char *
th_mouth_cascade_dir (void)
{
  const char *env = g_getenv ("TH_HAARCASCADES_DIR");
  static const char *const dirs[] = {
    "/usr/share/opencv4/haarcascades",
    "/usr/share/opencv/haarcascades",
  };
  if (env != NULL && *env != '\0')
    return env;
  for (const char *d : dirs)
    if (g_file_test (d, G_FILE_TEST_IS_DIR))
      return d;
  return dirs[0];
}

/* ---- affine helpers ---------------------------------------------------- */

extern "C" void
th_affine_compose (const float a[6], const float b[6], float c[6])
{
  float r[6];
  r[0] = a[0] * b[0] + a[1] * b[3];
  r[1] = a[0] * b[1] + a[1] * b[4];
  r[2] = a[0] * b[2] + a[1] * b[5] + a[2];
  r[3] = a[3] * b[0] + a[4] * b[3];
  r[4] = a[3] * b[1] + a[4] * b[4];
  r[5] = a[3] * b[2] + a[4] * b[5] + a[5];
  for (int i = 0; i < 6; i++)
    c[i] = r[i];
}

extern "C" gboolean
th_affine_invert (const float a[6], float inv[6])
{
  double det = (double) a[0] * a[4] - (double) a[1] * a[3];
  double r[6];
  if (!std::isfinite (det) || std::fabs (det) < 1e-12)
    return FALSE;
  r[0] = a[4] / det;
  r[1] = -a[1] / det;
  r[3] = -a[3] / det;
  r[4] = a[0] / det;
  r[2] = -(r[0] * a[2] + r[1] * a[5]);
  r[5] = -(r[3] * a[2] + r[4] * a[5]);
  for (int i = 0; i < 6; i++)
    inv[i] = (float) r[i];
  return TRUE;
}

extern "C" void
th_affine_apply (const float a[6], float x, float y, float *px, float *py)
{
  *px = a[0] * x + a[1] * y + a[2];
  *py = a[3] * x + a[4] * y + a[5];
}

/* OpenCV puts pixel centres on integers, the database on half-integers: an affine
 * map between pixel coordinates in OpenCV's convention becomes T(+0.5) o M o T(-0.5)
 * in the database's. */
static void
affine_cv_to_db (const float cv[6], float db[6])
{
  for (int i = 0; i < 6; i++)
    db[i] = cv[i];
  db[2] = cv[2] + 0.5f - 0.5f * (cv[0] + cv[1]);
  db[5] = cv[5] + 0.5f - 0.5f * (cv[3] + cv[4]);
}

static void
affine_db_to_cv (const float db[6], float cv[6])
{
  for (int i = 0; i < 6; i++)
    cv[i] = db[i];
  cv[2] = db[2] - 0.5f + 0.5f * (db[0] + db[1]);
  cv[5] = db[5] - 0.5f + 0.5f * (db[3] + db[4]);
}

/* ---- images ------------------------------------------------------------ */

static cv::Mat
rgb_mat (const guint8 *rgb, guint width, guint height)
{
  return cv::Mat ((int) height, (int) width, CV_8UC3, const_cast<guint8 *> (rgb));
}

static cv::Mat
gray_float (const guint8 *rgb, guint width, guint height)
{
  cv::Mat gray, f;
  cv::cvtColor (rgb_mat (rgb, width, height), gray, cv::COLOR_RGB2GRAY);
  gray.convertTo (f, CV_32F);
  return f;
}

static gboolean
rect_valid (const ThRect *r, guint width, guint height)
{
  return r != NULL && std::isfinite (r->x) && std::isfinite (r->y) && std::isfinite (r->w) &&
         std::isfinite (r->h) && r->w >= 2 && r->h >= 2 && r->x > -r->w &&
         r->y > -r->h && r->x < (float) width && r->y < (float) height;
}

/* ---- face finding ------------------------------------------------------ */

namespace {
struct Cascades {
  std::string dir;
  cv::CascadeClassifier face_default, face_alt2;
};
}

/* CascadeClassifier is not safe to share between threads: one per thread. */
static Cascades *
thread_cascades (const char *dir, GError **error)
{
  static thread_local std::unique_ptr<Cascades> cache;
  if (!cache || cache->dir != dir) {
    auto c = std::make_unique<Cascades> ();
    std::string d (dir);
    c->dir = d;
    try {
      c->face_default.load (d + "/haarcascade_frontalface_default.xml");
      c->face_alt2.load (d + "/haarcascade_frontalface_alt2.xml");
    } catch (const cv::Exception &e) {
      g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_CASCADE,
                   "cannot load the Haar cascades of %s: %s", dir, e.what ());
      return nullptr;
    }
    if (c->face_default.empty () && c->face_alt2.empty ()) {
      g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_CASCADE,
                   "no Haar face cascade (haarcascade_frontalface_default.xml) in %s "
                   "(Debian: opencv-data; or set TH_HAARCASCADES_DIR)", dir);
      return nullptr;
    }
    cache = std::move (c);
  }
  return cache.get ();
}

extern "C" gboolean
th_mouth_find_face (const guint8 *rgb, guint width, guint height, const char *cascade_dir,
                    ThRect *face, ThRect *mouth, GError **error)
{
  g_return_val_if_fail (rgb != NULL && face != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  Cascades *c = thread_cascades (cascade_dir ? cascade_dir : th_mouth_cascade_dir (), error);
  if (c == nullptr)
    return FALSE;

  cv::Mat gray, eq;
  cv::cvtColor (rgb_mat (rgb, width, height), gray, cv::COLOR_RGB2GRAY);
  cv::equalizeHist (gray, eq);
  int min_side = (int) std::max (24u, std::min (width, height) / 8);
  std::vector<cv::Rect> faces;
  try {
    if (!c->face_default.empty ())
      c->face_default.detectMultiScale (eq, faces, 1.1, 4, 0, cv::Size (min_side, min_side));
    if (faces.empty () && !c->face_alt2.empty ())
      c->face_alt2.detectMultiScale (eq, faces, 1.1, 3, 0, cv::Size (min_side, min_side));
  } catch (const cv::Exception &e) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_NO_FACE,
                 "face detection failed: %s", e.what ());
    return FALSE;
  }
  if (faces.empty ()) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_NO_FACE,
                 "face not found");
    return FALSE;
  }
  cv::Rect best = faces[0];
  for (const cv::Rect &r : faces)
    if (r.area () > best.area ())
      best = r;
  face->x = (float) best.x;
  face->y = (float) best.y;
  face->w = (float) best.width;
  face->h = (float) best.height;

  if (mouth != NULL) {
    /* the lip line is the darkest horizontal band of the lower face, between the
     * nose and the chin, over the central part of the mouth */
    float cx = face->x + 0.5f * face->w;
    float cy = face->y + MOUTH_Y_IN_FACE * face->h;
    int x0 = std::max (0, (int) std::lround (cx - 0.1f * face->w));
    int x1 = std::min ((int) width - 1, (int) std::lround (cx + 0.1f * face->w));
    int y0 = std::max (1, (int) std::lround (face->y + 0.68f * face->h));
    int y1 = std::min ((int) height - 2, (int) std::lround (face->y + 0.88f * face->h));
    double best_mean = G_MAXDOUBLE;
    int best_y = -1;
    for (int y = y0; y <= y1 && x1 > x0; y++) {
      double sum = 0;
      for (int dy = -1; dy <= 1; dy++) {
        const guint8 *row = gray.ptr<guint8> (y + dy);
        for (int x = x0; x <= x1; x++)
          sum += row[x];
      }
      if (sum < best_mean) {
        best_mean = sum;
        best_y = y;
      }
    }
    if (best_y >= 0)
      cy = (float) best_y;
    mouth->w = MOUTH_W_IN_FACE * face->w;
    mouth->h = MOUTH_H_IN_FACE * face->w;
    mouth->x = cx - 0.5f * (mouth->w - 1);
    mouth->y = cy - 0.5f * (mouth->h - 1);
  }
  return TRUE;
}

extern "C" void
th_mouth_face_from_mouth (const ThRect *mouth, guint width, guint height, ThRect *face)
{
  float cx = mouth->x + 0.5f * (mouth->w - 1);
  float cy = mouth->y + 0.5f * (mouth->h - 1);
  float fw = mouth->w / MOUTH_W_IN_FACE;
  /* the inner face: the silhouette against the background moves with the head's
   * rotation unlike a plane, so the registered box stays inside the cheeks */
  float iw = 0.78f * fw;
  float x0 = std::max (0.f, cx - 0.5f * iw);
  float y0 = std::max (0.f, cy - MOUTH_Y_IN_FACE * fw);
  float x1 = std::min ((float) width, cx + 0.5f * iw);
  float y1 = std::min ((float) height, cy + (1 - MOUTH_Y_IN_FACE) * fw);
  face->x = x0;
  face->y = y0;
  face->w = std::max (0.f, x1 - x0);
  face->h = std::max (0.f, y1 - y0);
}

/* ---- reference --------------------------------------------------------- */

extern "C" ThMouthReference *
th_mouth_reference_new (const ThMouthTrackParams *params, const guint8 *rgb, guint width,
                        guint height, const ThRect *face, const ThRect *mouth, GError **error)
{
  g_return_val_if_fail (rgb != NULL && face != NULL && mouth != NULL, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  ThMouthTrackParams p;
  if (params != NULL)
    p = *params;
  else
    th_mouth_track_params_init (&p);
  if (p.mouth_width < 8 || p.mouth_height < 8 || p.mouth_width > 1024 ||
      p.mouth_height > 1024 || !(p.window_scale > 0.5f && p.window_scale < 10.f) ||
      p.pyramid_levels < 1 || p.pyramid_levels > 6 || p.max_iterations < 1 ||
      !(p.register_from >= 0.f && p.register_from < 0.9f)) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "bad tracking parameters (mouth %ux%u, window %.2f, %u levels)",
                 p.mouth_width, p.mouth_height, p.window_scale, p.pyramid_levels);
    return NULL;
  }
  if (width < 16 || height < 16 || !rect_valid (mouth, width, height) ||
      !rect_valid (face, width, height)) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "mouth %.0f,%.0f,%.0fx%.0f or face %.0f,%.0f,%.0fx%.0f outside the %ux%u frame",
                 mouth->x, mouth->y, mouth->w, mouth->h, face->x, face->y, face->w, face->h,
                 width, height);
    return NULL;
  }

  cv::Rect crop ((int) std::floor (face->x), (int) std::floor (face->y),
                 (int) std::ceil (face->w), (int) std::ceil (face->h));
  crop &= cv::Rect (0, 0, (int) width, (int) height);
  float rigid_end = mouth->y - RIGID_MARGIN * mouth->w; /* rows below are not rigid */
  int rigid_rows = std::min (crop.height, (int) std::floor (rigid_end) - crop.y);
  if (crop.width < 16 || rigid_rows < 12) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "the face above the mouth is too small to register (%dx%d pixels)",
                 crop.width, rigid_rows);
    return NULL;
  }

  ThMouthReference *ref = new _ThMouthReference ();
  ref->refcount = 1;
  ref->params = p;
  ref->width = width;
  ref->height = height;
  ref->face = *face;
  ref->mouth = *mouth;
  ref->crop = crop;

  /* the window: centred on the mouth, window_scale mouth widths wide */
  float cx = mouth->x + 0.5f * (mouth->w - 1);
  float cy = mouth->y + 0.5f * (mouth->h - 1);
  float s = p.window_scale * mouth->w / (float) p.mouth_width;
  ref->window[0] = s;
  ref->window[1] = 0;
  ref->window[2] = cx - 0.5f * (float) (p.mouth_width - 1) * s;
  ref->window[3] = 0;
  ref->window[4] = s;
  ref->window[5] = cy - 0.5f * (float) (p.mouth_height - 1) * s;

  cv::Mat gray = gray_float (rgb, width, height);
  cv::Mat t = gray (crop).clone ();
  cv::Mat m = cv::Mat::zeros (crop.height, crop.width, CV_8U);
  m.rowRange (0, rigid_rows).setTo (255);
  {
    /* Register on the nose and cheeks only (register_from): measured on the
     * synthetic speaker (8 clips), the mean placement error is 1.15 px with the
     * whole upper face and 0.55 px with the rows below 52% of the face height. */
    int upper = std::min (rigid_rows, (int) std::ceil (face->y + p.register_from * face->h) - crop.y);
    if (upper > 0 && rigid_rows - upper >= 12)
      m.rowRange (0, upper).setTo (0);
  }
  ref->templ.push_back (t);
  ref->templ_mask.push_back (m);
  for (guint l = 1; l < p.pyramid_levels; l++) {
    cv::Mat tl, ml, ml8;
    cv::pyrDown (ref->templ.back (), tl);
    cv::Mat mf;
    ref->templ_mask.back ().convertTo (mf, CV_32F);
    cv::pyrDown (mf, ml);
    cv::threshold (ml, ml, 254.0, 255.0, cv::THRESH_BINARY);
    ml.convertTo (ml8, CV_8U);
    if (tl.cols < 8 || tl.rows < 8)
      break;
    ref->templ.push_back (tl);
    ref->templ_mask.push_back (ml8);
  }
  return ref;
}

extern "C" ThMouthReference *
th_mouth_reference_ref (ThMouthReference *ref)
{
  g_return_val_if_fail (ref != NULL, NULL);
  g_atomic_int_inc (&ref->refcount);
  return ref;
}

extern "C" void
th_mouth_reference_unref (ThMouthReference *ref)
{
  if (ref != NULL && g_atomic_int_dec_and_test (&ref->refcount))
    delete ref;
}

extern "C" const ThMouthTrackParams *
th_mouth_reference_params (const ThMouthReference *ref)
{
  return &ref->params;
}

extern "C" void
th_mouth_reference_placement (const ThMouthReference *ref, float placement[6])
{
  affine_cv_to_db (ref->window, placement);
}

extern "C" void
th_mouth_reference_face (const ThMouthReference *ref, ThRect *face)
{
  *face = ref->face;
}

extern "C" void
th_mouth_reference_mouth (const ThMouthReference *ref, ThRect *mouth)
{
  *mouth = ref->mouth;
}

/* ---- tracker ----------------------------------------------------------- */

extern "C" ThMouthTracker *
th_mouth_tracker_new (ThMouthReference *ref)
{
  g_return_val_if_fail (ref != NULL, NULL);
  ThMouthTracker *t = new _ThMouthTracker ();
  t->ref = th_mouth_reference_ref (ref);
  th_mouth_tracker_start (t, NULL);
  return t;
}

extern "C" void
th_mouth_tracker_free (ThMouthTracker *tracker)
{
  if (tracker == NULL)
    return;
  th_mouth_reference_unref (tracker->ref);
  delete tracker;
}

extern "C" void
th_mouth_tracker_start (ThMouthTracker *tracker, const ThRect *face)
{
  const ThMouthReference *ref = tracker->ref;
  float dx = 0, dy = 0;
  if (face != NULL) {
    dx = (face->x + 0.5f * face->w) - (ref->face.x + 0.5f * ref->face.w);
    dy = (face->y + 0.5f * face->h) - (ref->face.y + 0.5f * ref->face.h);
  }
  /* template pixel u is reference pixel u + crop origin */
  tracker->warp = (cv::Mat_<float> (2, 3) << 1, 0, ref->crop.x + dx, 0, 1, ref->crop.y + dy);
  tracker->first = TRUE;
}

static int
cv_motion (ThMotionModel m)
{
  switch (m) {
  case TH_MOTION_TRANSLATION:
    return cv::MOTION_TRANSLATION;
  case TH_MOTION_EUCLIDEAN:
    return cv::MOTION_EUCLIDEAN;
  case TH_MOTION_AFFINE:
  default:
    return cv::MOTION_AFFINE;
  }
}

/* ECC coarse to fine over LEVELS levels, from and into WARP (full resolution). */
static double
register_frame (const ThMouthReference *ref, const cv::Mat &gray, cv::Mat &warp, guint levels,
                GError **error)
{
  levels = std::min<guint> (levels, (guint) ref->templ.size ());
  std::vector<cv::Mat> pyr (levels);
  pyr[0] = gray;
  for (guint l = 1; l < levels; l++)
    cv::pyrDown (pyr[l - 1], pyr[l]);

  cv::Mat w = warp.clone ();
  double score = 0;
  for (int l = (int) levels - 1; l >= 0; l--) {
    float f = 1.f / (float) (1 << l);
    cv::Mat wl = w.clone ();
    wl.at<float> (0, 2) *= f;
    wl.at<float> (1, 2) *= f;
    /* the mask lives in frame coordinates: the template's mask moved by the guess */
    cv::Mat in_mask;
    cv::warpAffine (ref->templ_mask[l], in_mask, wl, pyr[l].size (), cv::INTER_NEAREST,
                    cv::BORDER_CONSTANT, cv::Scalar (0));
    try {
      cv::TermCriteria crit (cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                             (int) ref->params.max_iterations, ref->params.epsilon);
      score = cv::findTransformECC (ref->templ[l], pyr[l], wl, cv_motion (ref->params.model),
                                    crit, in_mask, l == 0 ? 3 : 1);
    } catch (const cv::Exception &e) {
      g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_LOST,
                   "registration failed: %s", e.err.c_str ());
      return -2;
    }
    wl.at<float> (0, 2) /= f;
    wl.at<float> (1, 2) /= f;
    w = wl;
  }
  for (int i = 0; i < 6; i++)
    if (!std::isfinite (w.at<float> (i / 3, i % 3))) {
      g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_LOST,
                   "registration diverged");
      return -2;
    }
  warp = w;
  return score;
}

extern "C" gboolean
th_mouth_tracker_process (ThMouthTracker *tracker, const guint8 *rgb, guint width,
                          guint height, float motion[6], float placement[6],
                          guint8 *mouth_rgb, double *score, GError **error)
{
  g_return_val_if_fail (tracker != NULL && rgb != NULL && placement != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);
  const ThMouthReference *ref = tracker->ref;

  if (width != ref->width || height != ref->height) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "frame of %ux%u, the reference is %ux%u", width, height, ref->width,
                 ref->height);
    return FALSE;
  }

  cv::Mat gray = gray_float (rgb, width, height);
  guint levels = tracker->first ? ref->params.pyramid_levels : 2;
  double s = register_frame (ref, gray, tracker->warp, levels, error);
  gboolean ok = s > -2;
  tracker->first = FALSE;

  /* reference -> frame = warp o (reference -> template: minus the crop origin) */
  float a[6], t[6] = { 1, 0, (float) -ref->crop.x, 0, 1, (float) -ref->crop.y };
  for (int i = 0; i < 6; i++)
    a[i] = tracker->warp.at<float> (i / 3, i % 3);
  float p[6];
  th_affine_compose (a, t, a);
  if (motion != NULL)
    affine_cv_to_db (a, motion);
  th_affine_compose (a, ref->window, p);
  affine_cv_to_db (p, placement);
  if (score != NULL)
    *score = ok ? s : 0;
  if (mouth_rgb != NULL)
    th_mouth_extract (rgb, width, height, placement, ref->params.mouth_width,
                      ref->params.mouth_height, mouth_rgb, NULL);
  return ok;
}

extern "C" gboolean
th_mouth_extract (const guint8 *rgb, guint width, guint height, const float placement[6],
                  guint out_w, guint out_h, guint8 *out, GError **error)
{
  g_return_val_if_fail (rgb != NULL && placement != NULL && out != NULL, FALSE);
  for (int i = 0; i < 6; i++)
    if (!std::isfinite (placement[i])) {
      g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                   "placement is not finite");
      return FALSE;
    }
  float p[6];
  affine_db_to_cv (placement, p);
  cv::Mat m = (cv::Mat_<double> (2, 3) << p[0], p[1], p[2], p[3], p[4], p[5]);
  cv::Mat dst ((int) out_h, (int) out_w, CV_8UC3, out);
  cv::warpAffine (rgb_mat (rgb, width, height), dst, m, dst.size (),
                  cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return TRUE;
}
