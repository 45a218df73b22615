/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-landmarks.cpp: dlib's HOG face detector and 68-point shape predictor behind
 * the C API of th-landmarks.h.
 *
 * The shape model is read here rather than through dlib::shape_predictor, in the
 * same serialization (dlib/image_processing/shape_predictor.h, version 1), for two
 * things its operator() throws away: sub-pixel points (it rounds them to whole
 * pixels, a third of a pixel on GRID's 40 px mouths) and the mean shape, which
 * gives each frame's face box back from its points (the box that hints the next
 * frame, in the predictor's own frame of reference). The cascade is dlib's. */
#include "th-landmarks.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>

/* images under this many rows are upsampled once for detection: dlib's frontal
 * detector finds faces of 80 px and more */
#define UPSAMPLE_BELOW_ROWS 480
/* the rigid points: brows, nose, eyes */
#define RIGID_FIRST 17
#define RIGID_LAST 47

namespace {

struct ShapeModel {
  dlib::matrix<float, 0, 1> initial_shape;  /* mean shape, box-normalized [0, 1] */
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
};

/* db coordinates of a box: u in [0, 1] maps onto the centres of its first and last
 * pixel, as dlib's unnormalizing_tform does for its inclusive rectangles */
struct BoxMap {
  float x0, y0, sx, sy;
  dlib::vector<float, 2> operator() (const dlib::vector<float, 2> &u) const
  {
    return dlib::vector<float, 2> (x0 + u.x () * sx, y0 + u.y () * sy);
  }
};

}

struct _ThLandmarker {
  std::shared_ptr<const ShapeModel> model;
  dlib::frontal_face_detector detector;
  dlib::array2d<unsigned char> gray, up;
  std::vector<float> features;
};

extern "C" const char *
th_landmarks_default_model (void)
{
  const char *env = g_getenv ("TH_DLIB_SHAPE_MODEL");
  if (env != NULL && *env != '\0')
    return env;
  return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

/* One copy of each model file per process: it is 100 MB and read-only once loaded. */
static std::shared_ptr<const ShapeModel>
load_model (const std::string &path, GError **error)
{
  static std::mutex lock;
  static std::map<std::string, std::weak_ptr<const ShapeModel>> cache;
  std::lock_guard<std::mutex> guard (lock);

  auto hit = cache.find (path);
  if (hit != cache.end ())
    if (auto m = hit->second.lock ())
      return m;

  std::ifstream in (path, std::ios::binary);
  if (!in) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_MODEL,
                 "cannot open the face landmark model %s: %s (Debian: apt-get install "
                 "libdlib-data; or set TH_DLIB_SHAPE_MODEL to a dlib 68-point "
                 "shape_predictor file)", path.c_str (), g_strerror (errno));
    return nullptr;
  }
  auto m = std::make_shared<ShapeModel> ();
  try {
    int version = 0;
    dlib::deserialize (version, in);
    if (version != 1)
      throw dlib::serialization_error ("not a version 1 shape_predictor");
    dlib::deserialize (m->initial_shape, in);
    dlib::deserialize (m->forests, in);
    dlib::deserialize (m->anchor_idx, in);
    dlib::deserialize (m->deltas, in);
  } catch (const std::exception &e) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_MODEL,
                 "%s is not a dlib shape predictor (%s): reinstall libdlib-data "
                 "(apt-get install --reinstall libdlib-data) or set TH_DLIB_SHAPE_MODEL",
                 path.c_str (), e.what ());
    return nullptr;
  }
  if (m->initial_shape.size () != 2 * TH_LANDMARKS_N || m->forests.empty () ||
      m->anchor_idx.size () != m->forests.size () || m->deltas.size () != m->forests.size ()) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_MODEL,
                 "%s has %ld points, not the %d of the iBUG 300-W markup "
                 "(shape_predictor_68_face_landmarks.dat, Debian libdlib-data)",
                 path.c_str (), (long) m->initial_shape.size () / 2, TH_LANDMARKS_N);
    return nullptr;
  }
  /* every split must index a feature of its level, as dlib's trainer guarantees */
  for (size_t l = 0; l < m->forests.size (); l++)
    for (const auto &tree : m->forests[l])
      for (const auto &s : tree.splits)
        if (s.idx1 >= m->deltas[l].size () || s.idx2 >= m->deltas[l].size () ||
            tree.leaf_values.size () != tree.splits.size () + 1) {
          g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_MODEL,
                       "%s: inconsistent regression tree at level %zu", path.c_str (), l);
          return nullptr;
        }
  std::shared_ptr<const ShapeModel> shared = m;
  cache[path] = shared;
  return shared;
}

extern "C" ThLandmarker *
th_landmarker_new (const char *model_path, GError **error)
{
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);
  auto model = load_model (model_path ? model_path : th_landmarks_default_model (), error);
  if (!model)
    return NULL;
  ThLandmarker *lm = new _ThLandmarker ();
  lm->model = model;
  lm->detector = dlib::get_frontal_face_detector ();
  return lm;
}

extern "C" void
th_landmarker_free (ThLandmarker *lm)
{
  delete lm;
}

static dlib::vector<float, 2>
shape_point (const dlib::matrix<float, 0, 1> &s, unsigned long i)
{
  return dlib::vector<float, 2> (s (2 * i), s (2 * i + 1));
}

/* dlib's cascade (shape_predictor::operator()) with a real-valued box and points. */
static void
predict (ThLandmarker *lm, const BoxMap &box, float *xs, float *ys)
{
  const ShapeModel &m = *lm->model;
  const dlib::array2d<unsigned char> &img = lm->gray;
  const long w = img.nc (), h = img.nr ();
  dlib::matrix<float, 0, 1> shape = m.initial_shape;

  for (size_t level = 0; level < m.forests.size (); level++) {
    const dlib::matrix<float, 2, 2> tform = dlib::matrix_cast<float> (
        dlib::impl::find_tform_between_shapes (m.initial_shape, shape).get_m ());
    const auto &anchor = m.anchor_idx[level];
    const auto &delta = m.deltas[level];
    lm->features.resize (delta.size ());
    for (size_t i = 0; i < delta.size (); i++) {
      /* the nearest pixel: db coordinates floor to pixel indices */
      dlib::vector<float, 2> p = box (tform * delta[i] + shape_point (shape, anchor[i]));
      long px = (long) std::floor (p.x ()), py = (long) std::floor (p.y ());
      lm->features[i] = (px >= 0 && py >= 0 && px < w && py < h) ? img[py][px] : 0;
    }
    unsigned long leaf;
    for (const auto &tree : m.forests[level])
      shape += tree (lm->features, leaf);
  }
  for (unsigned long i = 0; i < TH_LANDMARKS_N; i++) {
    dlib::vector<float, 2> p = box (shape_point (shape, i));
    xs[i] = p.x ();
    ys[i] = p.y ();
  }
}

static BoxMap
box_map (const ThRect &r)
{
  /* db box [x, x+w): its first pixel's centre is x + 0.5, its last x + w - 0.5 */
  return BoxMap { r.x + 0.5f, r.y + 0.5f, r.w - 1, r.h - 1 };
}

/* The mean of the predictions in the box scaled by 0.96, 1 and 1.04 about its
 * centre: the cascade's answer moves with the box, and the average is steadier.
 * Measured on the synthetic speaker (inner-lip gap against the true lip gap, one
 * sentence) r = 0.940 with one box and 0.953 with three; on GRID bbaf2n the
 * frame-to-frame second difference of the lip points falls from 0.81 to 0.69 px.
 * Seven boxes (also shifted by 2%) gave 0.961 at more than twice the time. */
static void
predict_averaged (ThLandmarker *lm, const ThRect &face, ThLandmarks *out)
{
  static const float scales[] = { 1.f, 0.96f, 1.04f };
  const int n = G_N_ELEMENTS (scales);
  float xs[TH_LANDMARKS_N], ys[TH_LANDMARKS_N];

  for (int i = 0; i < TH_LANDMARKS_N; i++)
    out->x[i] = out->y[i] = 0;
  for (int j = 0; j < n; j++) {
    ThRect b;
    b.w = face.w * scales[j];
    b.h = face.h * scales[j];
    b.x = face.x + 0.5f * (face.w - b.w);
    b.y = face.y + 0.5f * (face.h - b.h);
    predict (lm, box_map (b), xs, ys);
    for (int i = 0; i < TH_LANDMARKS_N; i++) {
      out->x[i] += xs[i] / n;
      out->y[i] += ys[i] / n;
    }
  }
}

/* The face box that puts the mean shape's brows, nose and eyes onto the points
 * (least squares, similarity). Jaw and lips move with speech: fitted on all 68
 * points the box follows the mouth, and on the synthetic speaker the inner-lip
 * gap's correlation with the truth falls from 0.94 to 0.91. */
static void
fit_box (const ShapeModel &m, const ThLandmarks *lm, ThRect *face)
{
  std::vector<dlib::dpoint> from, to;
  for (unsigned long i = RIGID_FIRST; i <= RIGID_LAST; i++) {
    from.push_back (dlib::dpoint (m.initial_shape (2 * i), m.initial_shape (2 * i + 1)));
    to.push_back (dlib::dpoint (lm->x[i], lm->y[i]));
  }
  dlib::point_transform_affine t = dlib::find_similarity_transform (from, to);
  double s = std::sqrt (std::fabs (dlib::det (t.get_m ())));
  dlib::dpoint c = t (dlib::dpoint (0.5, 0.5));
  face->w = face->h = (float) (s + 1);
  face->x = (float) (c.x () - 0.5 * face->w);
  face->y = (float) (c.y () - 0.5 * face->h);
}

extern "C" gboolean
th_landmarker_detect (ThLandmarker *lm, const guint8 *rgb, guint width, guint height,
                      const ThRect *face_hint, ThLandmarks *out, GError **error)
{
  g_return_val_if_fail (lm != NULL && rgb != NULL && out != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (width < 16 || height < 16) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "a %ux%u image is too small to find a face in", width, height);
    return FALSE;
  }
  if (face_hint != NULL &&
      !(std::isfinite (face_hint->x) && std::isfinite (face_hint->y) &&
        std::isfinite (face_hint->w) && std::isfinite (face_hint->h) && face_hint->w >= 8 &&
        face_hint->h >= 8 && face_hint->x + face_hint->w > 0 && face_hint->y + face_hint->h > 0 &&
        face_hint->x < (float) width && face_hint->y < (float) height)) {
    g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_INVALID,
                 "face hint %.1f,%.1f %.1fx%.1f is outside the %ux%u image", face_hint->x,
                 face_hint->y, face_hint->w, face_hint->h, width, height);
    return FALSE;
  }

  /* gray as dlib's get_pixel_intensity takes an RGB pixel: the channel mean */
  lm->gray.set_size (height, width);
  for (guint y = 0; y < height; y++) {
    const guint8 *row = rgb + (gsize) y * width * 3;
    for (guint x = 0; x < width; x++)
      lm->gray[y][x] = (unsigned char) ((row[3 * x] + row[3 * x + 1] + row[3 * x + 2]) / 3);
  }

  ThRect face;
  if (face_hint != NULL) {
    face = *face_hint;
  } else {
    std::vector<dlib::rectangle> dets;
    bool up = height < UPSAMPLE_BELOW_ROWS;
    if (up) {
      dlib::pyramid_up (lm->gray, lm->up, dlib::pyramid_down<2> ());
      dets = lm->detector (lm->up);
    } else {
      dets = lm->detector (lm->gray);
    }
    if (dets.empty ()) {
      g_set_error (error, TH_MOUTH_TRACK_ERROR, TH_MOUTH_TRACK_ERROR_NO_FACE,
                   "no frontal face found in the %ux%u image", width, height);
      return FALSE;
    }
    dlib::rectangle best = dets[0];
    for (const auto &r : dets)
      if (r.area () > best.area ())
        best = r;
    if (up) {
      dlib::pyramid_down<2> pyr;
      dlib::drectangle d = pyr.rect_down (dlib::drectangle (best));
      /* inclusive pixel-centre corners -> db box */
      face.x = (float) d.left ();
      face.y = (float) d.top ();
      face.w = (float) (d.right () - d.left () + 1);
      face.h = (float) (d.bottom () - d.top () + 1);
    } else {
      face.x = (float) best.left ();
      face.y = (float) best.top ();
      face.w = (float) best.width ();
      face.h = (float) best.height ();
    }
  }

  predict_averaged (lm, face, out);
  if (face_hint != NULL)
    fit_box (*lm->model, out, &out->face);
  else
    out->face = face;
  return TRUE;
}

static float
dist (const ThLandmarks *lm, int a, int b)
{
  return std::hypot (lm->x[a] - lm->x[b], lm->y[a] - lm->y[b]);
}

extern "C" void
th_lip_geometry (const ThLandmarks *lm, ThLipGeometry *geo)
{
  g_return_if_fail (lm != NULL && geo != NULL);
  geo->inner_gap = (dist (lm, 61, 67) + dist (lm, 62, 66) + dist (lm, 63, 65)) / 3;
  geo->outer_gap = (dist (lm, 50, 58) + dist (lm, 51, 57) + dist (lm, 52, 56)) / 3;
  geo->width = dist (lm, 48, 54);
  double area = 0;
  for (int i = 60; i < 68; i++) {
    int j = i == 67 ? 60 : i + 1;
    area += (double) lm->x[i] * lm->y[j] - (double) lm->x[j] * lm->y[i];
  }
  geo->inner_area = (float) std::fabs (0.5 * area);
  geo->center_x = (lm->x[48] + lm->x[54] + lm->x[60] + lm->x[64]) / 4;
  geo->center_y = (lm->y[48] + lm->y[54] + lm->y[60] + lm->y[64]) / 4;
  geo->angle = std::atan2 (lm->y[54] - lm->y[48], lm->x[54] - lm->x[48]);
}

extern "C" void
th_landmarks_lip_box (const ThLandmarks *lm, ThRect *mouth)
{
  g_return_if_fail (lm != NULL && mouth != NULL);
  float x0 = lm->x[48], x1 = x0, y0 = lm->y[48], y1 = y0;
  for (int i = 49; i < 60; i++) {
    x0 = std::min (x0, lm->x[i]);
    x1 = std::max (x1, lm->x[i]);
    y0 = std::min (y0, lm->y[i]);
    y1 = std::max (y1, lm->y[i]);
  }
  mouth->x = x0 - 0.5f;
  mouth->y = y0 - 0.5f;
  mouth->w = x1 - x0 + 1;
  mouth->h = y1 - y0 + 1;
}
