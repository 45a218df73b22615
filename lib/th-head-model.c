/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-head-model.c: procedural geometry of the synthetic speaker's head. */
#include "th-head-model.h"

#include <math.h>
#include <string.h>

/* Grid of the face surface: columns around the mouth, rows from the back of the
 * mouth cavity (row 0) over the lips to the back of the head. */
#define COLS 128
#define ROWS_CAVITY 10
#define ROWS_LIPS 14
#define ROWS_SKIN 10
#define ROWS_HEAD 104
#define ROW_INNER ROWS_CAVITY                    /* the inner lip contour */
#define ROW_OUTER (ROWS_CAVITY + ROWS_LIPS - 1)  /* the outer lip contour */
#define ROW_RING (ROW_OUTER + ROWS_SKIN)         /* where the mouth region ends */
#define ROWS (ROW_RING + ROWS_HEAD)
#define MOUTH_REACH 0.43f  /* rad from the mouth axis covered by the mouth rows */

#define JAW_MAX 0.19f      /* rad, jaw rotation at jaw = 1 */
#define GAP_MAX 2.2f       /* cm, lip gap at lip_open = 1 */

static const float skin_rgb[3] = { 0.87f, 0.66f, 0.55f };
static const float lip_rgb[3] = { 0.74f, 0.36f, 0.37f };
static const float hair_rgb[3] = { 0.17f, 0.11f, 0.07f };

struct _ThHeadModel {
  ThMesh *face, *tongue, *lids;
  ThMesh *upper_teeth, *lower_teeth, *eyes, *rigid, *torso;
  float jaw_matrix[16];
  /* mouth frame at rest */
  float M[3], u[3], v[3], w[3];
  float jaw_pivot[3];
  /* rest positions of the head rows (which never deform but for the jaw) */
  float head_rest[ROWS_HEAD + 1][COLS][3];
  float head_jaw[ROWS_HEAD + 1][COLS];
  float head_hair[ROWS_HEAD + 1][COLS];
  float eye_centre[2][3];
};

/* ---- small vector helpers ------------------------------------------------ */

static inline float clampf (float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }
static inline float smooth (float e0, float e1, float x)
{
  float t = clampf ((x - e0) / (e1 - e0), 0.f, 1.f);
  return t * t * (3.f - 2.f * t);
}
static inline float lerpf (float a, float b, float t) { return a + (b - a) * t; }
static inline float dot3 (const float a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void normalize3 (float a[3])
{
  float l = sqrtf (dot3 (a, a));
  if (l > 0) { a[0] /= l; a[1] /= l; a[2] /= l; }
}
static inline void cross3 (const float a[3], const float b[3], float o[3])
{
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}
static inline float gauss2 (float dx, float sx, float dy, float sy)
{
  return expf (-(dx * dx) / (sx * sx) - (dy * dy) / (sy * sy));
}

/* ---- meshes ---------------------------------------------------------------- */

ThMesh *
th_mesh_new (void)
{
  ThMesh *m = g_new0 (ThMesh, 1);
  m->vertices = g_array_new (FALSE, TRUE, sizeof (ThVertex));
  m->indices = g_array_new (FALSE, FALSE, sizeof (guint32));
  return m;
}

void
th_mesh_free (ThMesh *mesh)
{
  if (mesh == NULL)
    return;
  g_array_unref (mesh->vertices);
  g_array_unref (mesh->indices);
  g_free (mesh);
}

void
th_mesh_clear (ThMesh *mesh)
{
  g_array_set_size (mesh->vertices, 0);
  g_array_set_size (mesh->indices, 0);
}

static guint32
mesh_add (ThMesh *m, const float p[3], const float c[3], ThHeadPart part)
{
  ThVertex v = { { p[0], p[1], p[2] }, { 0, 0, 0 }, { c[0], c[1], c[2] }, part };
  g_array_append_val (m->vertices, v);
  return m->vertices->len - 1;
}

static void
mesh_tri (ThMesh *m, guint32 a, guint32 b, guint32 c)
{
  guint32 t[3] = { a, b, c };
  g_array_append_vals (m->indices, t, 3);
}

/* Triangles of a ROWS x COLS vertex grid starting at FIRST; columns wrap if asked. */
static void
mesh_grid (ThMesh *m, guint32 first, guint rows, guint cols, gboolean wrap)
{
  guint ncols = wrap ? cols : cols - 1;
  for (guint r = 0; r + 1 < rows; r++)
    for (guint c = 0; c < ncols; c++) {
      guint32 a = first + r * cols + c, b = first + r * cols + (c + 1) % cols;
      guint32 d = a + cols, e = b + cols;
      mesh_tri (m, a, b, e);
      mesh_tri (m, a, e, d);
    }
}

/* Smooth normals: area-weighted triangle normals; FLIP turns them over. */
static void
mesh_normals (ThMesh *m, guint32 first, gboolean flip)
{
  ThVertex *v = (ThVertex *) m->vertices->data;
  const guint32 *ix = (const guint32 *) m->indices->data;

  for (guint i = first; i < m->vertices->len; i++)
    memset (v[i].n, 0, sizeof v[i].n);
  for (guint t = 0; t + 2 < m->indices->len; t += 3) {
    float e1[3], e2[3], n[3];
    if (ix[t] < first)
      continue;
    for (int k = 0; k < 3; k++) {
      e1[k] = v[ix[t + 1]].p[k] - v[ix[t]].p[k];
      e2[k] = v[ix[t + 2]].p[k] - v[ix[t]].p[k];
    }
    cross3 (e1, e2, n);
    for (int j = 0; j < 3; j++)
      for (int k = 0; k < 3; k++)
        v[ix[t + j]].n[k] += flip ? -n[k] : n[k];
  }
  for (guint i = first; i < m->vertices->len; i++)
    normalize3 (v[i].n);
}

/* An ellipsoid with radii R around C, turned by ROLL about z; COLOUR_FN may
 * colour by the unit-sphere position (the iris of an eye). */
typedef void (*ColourFn) (const float unit[3], float rgb[3]);

static void
mesh_ellipsoid (ThMesh *m, const float c[3], const float r[3], float roll,
                const float rgb[3], ThHeadPart part, ColourFn colour_fn, guint rows, guint cols)
{
  guint32 first = m->vertices->len;
  float cr = cosf (roll), sr = sinf (roll);

  for (guint i = 0; i < rows; i++) {
    float a = G_PI * i / (rows - 1);
    for (guint j = 0; j < cols; j++) {
      float b = 2 * G_PI * j / cols;
      /* pole towards +z, so an eye's iris sits at the pole */
      float unit[3] = { sinf (a) * cosf (b), sinf (a) * sinf (b), cosf (a) };
      float x = unit[0] * r[0], y = unit[1] * r[1];
      float p[3] = { c[0] + cr * x - sr * y, c[1] + sr * x + cr * y, c[2] + unit[2] * r[2] };
      float col[3] = { rgb[0], rgb[1], rgb[2] };
      if (colour_fn)
        colour_fn (unit, col);
      mesh_add (m, p, col, part);
    }
  }
  mesh_grid (m, first, rows, cols, TRUE);
  /* the grid runs clockwise seen from outside: flip */
  mesh_normals (m, first, TRUE);
}

/* A box given by its centre, half sizes and yaw, as 8 shared corners: the
 * smoothed normals round it off like a tooth. */
static void
mesh_box (ThMesh *m, const float c[3], const float h[3], float yaw, const float rgb[3],
          ThHeadPart part, const float M[3], const float u[3], const float v[3],
          const float w[3])
{
  static const guint8 faces[6][4] = {
    { 0, 1, 3, 2 }, { 4, 6, 7, 5 }, { 0, 4, 5, 1 }, { 2, 3, 7, 6 }, { 0, 2, 6, 4 }, { 1, 5, 7, 3 },
  };
  guint32 first = m->vertices->len;
  float cy = cosf (yaw), sy = sinf (yaw);

  for (int i = 0; i < 8; i++) {
    float lx = (i & 1 ? 1 : -1) * h[0], ly = (i & 2 ? 1 : -1) * h[1], lz = (i & 4 ? 1 : -1) * h[2];
    /* mouth-frame coordinates, then the head frame */
    float x = c[0] + cy * lx + sy * lz, y = c[1] + ly, z = c[2] - sy * lx + cy * lz;
    float p[3];
    for (int k = 0; k < 3; k++)
      p[k] = M[k] + x * u[k] + y * v[k] + z * w[k];
    mesh_add (m, p, rgb, part);
  }
  for (int f = 0; f < 6; f++) {
    mesh_tri (m, first + faces[f][0], first + faces[f][1], first + faces[f][2]);
    mesh_tri (m, first + faces[f][0], first + faces[f][2], first + faces[f][3]);
  }
  mesh_normals (m, first, FALSE);
  {
    /* orient outwards whatever the winding came out as */
    ThVertex *vx = &g_array_index (m->vertices, ThVertex, first);
    float cen[3] = { 0, 0, 0 }, s = 0;
    for (int i = 0; i < 8; i++)
      for (int k = 0; k < 3; k++)
        cen[k] += vx[i].p[k] / 8;
    for (int i = 0; i < 8; i++) {
      float d[3] = { vx[i].p[0] - cen[0], vx[i].p[1] - cen[1], vx[i].p[2] - cen[2] };
      s += dot3 (d, vx[i].n);
    }
    if (s < 0)
      for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++)
          vx[i].n[k] = -vx[i].n[k];
  }
}

/* ---- the head surface ----------------------------------------------------- */

/* The skin along direction D from the skull centre, with the face's features as
 * displacements; *HAIR is how much of it is hair. EYE_SOCKETS off gives the
 * surface the eyeballs are fitted to. */
static void
head_surface_full (const float d[3], float out[3], float *hair, gboolean eye_sockets)
{
  float a = 7.3f, b = d[1] > 0 ? 10.2f : 10.6f, c = d[2] > 0 ? 9.3f : 9.9f;
  float low = clampf (-d[1] / 0.85f, 0.f, 1.f);
  float r, x, y, front, disp, h, thr;

  /* the jaw narrows the lower face towards the chin */
  a *= 1.f - 0.24f * low * low * (0.4f + 0.6f * MAX (d[2], 0.f));
  r = 1.f / sqrtf ((d[0] * d[0]) / (a * a) + (d[1] * d[1]) / (b * b) + (d[2] * d[2]) / (c * c));
  out[0] = d[0] * r;
  out[1] = d[1] * r;
  out[2] = d[2] * r;

  x = out[0];
  y = out[1];
  front = smooth (0.25f, 0.75f, d[2]);
  disp = 0.f;
  {
    /* nose: a ridge from the bridge to the tip, the tip's ball, the wings */
    float ax = fabsf (x);
    float hgt = y > -1.0f ? lerpf (2.2f, 0.35f, clampf ((y + 1.0f) / 4.0f, 0, 1))
                             * smooth (4.4f, 3.0f, y)
                          : 2.2f * smooth (-2.2f, -1.0f, y);
    float wid = lerpf (1.0f, 0.65f, clampf ((y + 1.0f) / 4.0f, 0, 1));
    disp += hgt * expf (-(x * x) / (wid * wid));
    disp += 0.35f * gauss2 (x, 0.6f, y + 0.9f, 0.6f);
    disp += 0.75f * gauss2 (ax - 1.2f, 0.55f, y + 1.55f, 0.5f);
    if (eye_sockets)
      disp -= 1.05f * gauss2 (ax - 3.15f, 1.9f, y - 2.3f, 1.0f);
    disp += 0.45f * gauss2 (ax - 2.9f, 2.6f, y - 3.8f, 0.7f);    /* brow ridge */
    disp += 0.55f * gauss2 (ax - 4.0f, 1.5f, y - 0.2f, 1.3f);    /* cheekbones */
    disp += 0.75f * gauss2 (x, 2.8f, y + 4.7f, 2.1f);           /* around the mouth */
    disp += 0.75f * gauss2 (x, 1.9f, y + 8.4f, 1.1f);           /* chin */
    disp -= 0.25f * gauss2 (x, 1.5f, y + 6.5f, 0.5f);           /* below the lower lip */
    disp -= 0.12f * gauss2 (ax - 0.45f, 0.25f, y + 3.0f, 0.9f);  /* philtrum ridges' groove */
  }
  out[2] += front * disp;

  /* hair: over the forehead's top, lower at the sides and the back */
  thr = 0.55f - 0.95f * MAX (0.f, 0.35f - d[2]);
  h = smooth (thr - 0.02f, thr + 0.07f, d[1]);
  for (int k = 0; k < 3; k++)
    out[k] += 0.7f * h * d[k];
  if (hair)
    *hair = h;
}

static void
head_surface (const float d[3], float out[3], float *hair)
{
  head_surface_full (d, out, hair, TRUE);
}

/* The surface point on the ray from the skull centre through the mouth-plane
 * point (x, y). */
static void
surface_through (const ThHeadModel *m, float x, float y, float out[3])
{
  float d[3];
  for (int k = 0; k < 3; k++)
    d[k] = m->M[k] + x * m->u[k] + y * m->v[k];
  normalize3 (d);
  head_surface (d, out, NULL);
}

/* Direction at angle THETA around the mouth axis, PHI away from it. */
static void
mouth_direction (const ThHeadModel *m, float theta, float phi, float d[3])
{
  for (int k = 0; k < 3; k++)
    d[k] = cosf (phi) * m->w[k] + sinf (phi) * (cosf (theta) * m->u[k] + sinf (theta) * m->v[k]);
}

/* How much of the jaw's rotation a skin point follows. */
static float
spatial_jaw_weight (const ThHeadModel *m, const float p[3])
{
  return smooth (m->M[1] + 0.6f, m->M[1] - 2.4f, p[1]) * smooth (-3.5f, 1.5f, p[2]);
}

static void
jaw_apply (const ThHeadModel *m, const float p[3], float weight, float out[3])
{
  const float *J = m->jaw_pivot;
  const float *R = m->jaw_matrix;
  float q[3] = { p[0] - J[0], p[1] - J[1], p[2] - J[2] };
  float r[3] = {
    R[0] * q[0] + R[4] * q[1] + R[8] * q[2] + J[0],
    R[1] * q[0] + R[5] * q[1] + R[9] * q[2] + J[1],
    R[2] * q[0] + R[6] * q[1] + R[10] * q[2] + J[2],
  };
  for (int k = 0; k < 3; k++)
    out[k] = lerpf (p[k], r[k], weight);
}

static void
set_jaw (ThHeadModel *m, float angle)
{
  /* rotation about x through the pivot: positive angles drop the chin; the
   * matrix holds the rotation only, jaw_apply and the pieces add the pivot */
  float c = cosf (angle), s = sinf (angle);
  float *R = m->jaw_matrix;
  memset (R, 0, 16 * sizeof (float));
  R[0] = 1;
  R[5] = c; R[6] = s;
  R[9] = -s; R[10] = c;
  R[15] = 1;
}

/* The 4x4 transform of the jaw pieces: pivot, rotation, pivot back. */
static void
jaw_piece_matrix (const ThHeadModel *m, float out[16])
{
  const float *J = m->jaw_pivot;
  memcpy (out, m->jaw_matrix, 16 * sizeof (float));
  for (int k = 0; k < 3; k++)
    out[12 + k] = J[k] - (out[k] * J[0] + out[4 + k] * J[1] + out[8 + k] * J[2]);
}

/* ---- rigid parts ---------------------------------------------------------- */

static void
eye_colour (const float unit[3], float rgb[3])
{
  float a = acosf (clampf (unit[2], -1, 1));
  if (a < 0.2f) {
    rgb[0] = 0.03f; rgb[1] = 0.03f; rgb[2] = 0.03f;
  } else if (a < 0.47f) {
    float t = (a - 0.2f) / 0.27f;
    rgb[0] = lerpf (0.20f, 0.34f, t); rgb[1] = lerpf (0.13f, 0.24f, t); rgb[2] = lerpf (0.07f, 0.14f, t);
  } else {
    rgb[0] = 0.93f; rgb[1] = 0.91f; rgb[2] = 0.88f;
  }
}

static void
build_teeth (ThHeadModel *m)
{
  static const float upper_w[8] = { 0.50f, 0.52f, 0.58f, 0.76f, 0.76f, 0.58f, 0.52f, 0.50f };
  static const float lower_w[8] = { 0.48f, 0.50f, 0.50f, 0.52f, 0.52f, 0.50f, 0.50f, 0.48f };
  const float ivory[3] = { 0.95f, 0.93f, 0.86f };
  float x;

  x = 0;
  for (int i = 0; i < 8; i++)
    x += upper_w[i];
  x = -x / 2;
  for (int i = 0; i < 8; i++) {
    float cx = x + upper_w[i] / 2;
    float c[3] = { cx, 0.36f, -0.78f - 0.3f * cx * cx };
    float h[3] = { upper_w[i] / 2 - 0.03f, 0.52f - 0.08f * fabsf (cx), 0.2f };
    mesh_box (m->upper_teeth, c, h, -atanf (0.6f * cx), ivory, TH_PART_TEETH, m->M, m->u, m->v, m->w);
    x += upper_w[i];
  }
  x = 0;
  for (int i = 0; i < 8; i++)
    x += lower_w[i];
  x = -x / 2;
  for (int i = 0; i < 8; i++) {
    float cx = x + lower_w[i] / 2;
    float c[3] = { cx, -0.62f, -1.05f - 0.3f * cx * cx };
    float h[3] = { lower_w[i] / 2 - 0.03f, 0.5f, 0.18f };
    mesh_box (m->lower_teeth, c, h, -atanf (0.6f * cx), ivory, TH_PART_TEETH, m->M, m->u, m->v, m->w);
    x += lower_w[i];
  }
}

static void
build_rigid (ThHeadModel *m)
{
  const float white[3] = { 1, 1, 1 };
  const float brow_rgb[3] = { 0.16f, 0.10f, 0.06f };
  const float shirt[3] = { 0.22f, 0.30f, 0.42f };

  for (int s = 0; s < 2; s++) {
    float sx = s ? 1.f : -1.f;
    float d[3] = { sx * 3.15f, 2.3f, 8.2f }, p[3];
    normalize3 (d);
    head_surface_full (d, p, NULL, FALSE);
    m->eye_centre[s][0] = sx * 3.15f;
    m->eye_centre[s][1] = 2.3f;
    m->eye_centre[s][2] = p[2] - 1.12f;
    {
      float r[3] = { 1.2f, 1.2f, 1.2f };
      mesh_ellipsoid (m->eyes, m->eye_centre[s], r, 0, white, TH_PART_EYE, eye_colour, 20, 28);
    }
    {
      float bd[3] = { sx * 3.2f, 3.95f, 8.0f }, bp[3];
      float r[3] = { 1.75f, 0.24f, 0.35f };
      normalize3 (bd);
      head_surface (bd, bp, NULL);
      bp[2] += 0.05f;
      mesh_ellipsoid (m->rigid, bp, r, sx * -0.12f, brow_rgb, TH_PART_HAIR, NULL, 10, 20);
    }
    {
      float c[3] = { sx * 7.0f, 0.2f, -0.6f }, r[3] = { 0.75f, 2.8f, 1.7f };
      mesh_ellipsoid (m->rigid, c, r, sx * 0.08f, skin_rgb, TH_PART_SKIN, NULL, 14, 20);
    }
  }
  {
    /* neck: an ellipsoid long enough to reach into the torso */
    float c[3] = { 0, -13.5f, -1.4f }, r[3] = { 4.7f, 8.5f, 4.6f };
    mesh_ellipsoid (m->rigid, c, r, 0, skin_rgb, TH_PART_SKIN, NULL, 24, 32);
  }
  {
    float c[3] = { 0, -26.5f, -3.f }, r[3] = { 20.f, 9.5f, 9.f };
    mesh_ellipsoid (m->torso, c, r, 0, shirt, TH_PART_OTHER, NULL, 24, 40);
  }
  (void) white;
}

/* ---- the face -------------------------------------------------------------- */

static void
init_head_rows (ThHeadModel *m)
{
  for (int r = 0; r <= ROWS_HEAD; r++) {
    float phi = lerpf (MOUTH_REACH, (float) G_PI, (float) r / ROWS_HEAD);
    for (int c = 0; c < COLS; c++) {
      float theta = 2 * G_PI * c / COLS, d[3];
      /* keep the last row off the pole so its normals stay defined */
      mouth_direction (m, theta, MIN (phi, (float) G_PI - 1e-3f), d);
      head_surface (d, m->head_rest[r][c], &m->head_hair[r][c]);
      m->head_jaw[r][c] = spatial_jaw_weight (m, m->head_rest[r][c]);
    }
  }
}

/* The lip shape of a frame, in mouth-plane cm. */
typedef struct {
  float w_in, w_out;      /* half widths of the contours */
  float gap_up, lo_pre;   /* upper inner contour height; lower one before the jaw */
  float expo;             /* contour roundness */
  float thick_up, thick_lo;
  float protrude, tuck;   /* lips forward; lower lip back under the teeth */
} LipShape;

static void
lip_shape (const ThHeadModel *m, const ThArticulators *a, LipShape *s, float jaw_angle)
{
  const float *v = a->v;
  float gap = clampf (v[TH_ART_LIP_OPEN], 0, 1) * GAP_MAX;
  float closure = clampf (v[TH_ART_CLOSURE], 0, 1);
  float round = clampf (v[TH_ART_ROUND], 0, 1), width = clampf (v[TH_ART_WIDTH], 0, 1);
  float lab = clampf (v[TH_ART_LABIODENTAL], 0, 1);
  float up;

  gap *= 1.f - closure;
  up = MIN (0.3f * gap + 0.35f * clampf (v[TH_ART_UPPER_LIP], 0, 1) * (1.f - closure), gap);
  s->w_in = 2.25f * (1.f + 0.28f * (width - 0.35f) - 0.30f * round);
  s->w_out = s->w_in + 0.12f;
  s->gap_up = up;
  s->protrude = 0.65f * round;
  s->tuck = 0.45f * lab;
  {
    /* the jaw carries the lower lip down; the lower lip makes up the rest, so
     * a closure closes the lips even with the jaw open. Solved on the real
     * geometry (surface, lip roll, jaw) by a few fixed-point steps. */
    float target = gap - up - 0.05f * lab, u[3], l[3], p[3], d[3];
    surface_through (m, 0, up, u);
    s->lo_pre = -target;
    for (int it = 0; it < 4; it++) {
      float got;
      surface_through (m, 0, s->lo_pre, p);
      for (int k = 0; k < 3; k++)
        p[k] -= s->tuck * m->w[k];
      jaw_apply (m, p, 1.f, l);
      for (int k = 0; k < 3; k++)
        d[k] = u[k] - l[k];
      got = dot3 (d, m->v);
      s->lo_pre += got - (target + up);
    }
  }
  (void) jaw_angle;
  s->expo = 1.3f - 0.75f * round;
  s->thick_up = 0.70f * (1.f + 0.35f * round - 0.12f * (width - 0.35f));
  s->thick_lo = 0.85f * (1.f + 0.30f * round - 0.12f * (width - 0.35f)) * (1.f - 0.25f * lab);
}

static void
contours (const LipShape *s, float theta, float in[2], float out[2])
{
  float ct = cosf (theta), st = sinf (theta);
  float shape = powf (fabsf (st), s->expo);
  float xi = s->w_in * ct, xo = s->w_out * ct;
  float t = clampf (fabsf (xo) / s->w_out, 0, 1);
  in[0] = xi;
  out[0] = xo;
  if (st >= 0) {
    float ax = fabsf (xo);
    /* the cupid's bow: two peaks beside a dip in the middle */
    float bow = 1.f + 0.14f * expf (-powf ((ax - 0.5f) / 0.32f, 2)) - 0.12f * expf (-powf (ax / 0.22f, 2));
    in[1] = s->gap_up * shape;
    out[1] = in[1] + (s->thick_up * powf (MAX (0.f, 1.f - t * t), 0.6f) * bow + 0.03f);
  } else {
    in[1] = s->lo_pre * shape;
    out[1] = in[1] - (s->thick_lo * powf (MAX (0.f, 1.f - t * t), 0.5f) + 0.03f);
  }
}

static void
mouth_to_head (const ThHeadModel *m, float x, float y, float z, float p[3])
{
  for (int k = 0; k < 3; k++)
    p[k] = m->M[k] + x * m->u[k] + y * m->v[k] + z * m->w[k];
}

static void
build_face (ThHeadModel *m, const ThFaceState *st, ThFaceMeasure *meas)
{
  ThMesh *f = m->face;
  LipShape s;
  float jaw = clampf (st->art.v[TH_ART_JAW], 0, 1) * JAW_MAX;
  ThVertex *vx;

  set_jaw (m, jaw);
  lip_shape (m, &st->art, &s, jaw);
  th_mesh_clear (f);
  g_array_set_size (f->vertices, ROWS * COLS);
  vx = (ThVertex *) f->vertices->data;

  for (int c = 0; c < COLS; c++) {
    float theta = 2 * G_PI * c / COLS;
    float in[2], out[2], pin[3], ring[3], ring_xy[2], d[3];
    float lower = smooth (0.3f, -0.3f, sinf (theta));
    float sign = sinf (theta) >= 0 ? 1.f : -1.f;
    float zin;

    contours (&s, theta, in, out);
    mouth_direction (m, theta, MOUTH_REACH, d);
    memcpy (ring, m->head_rest[0][c], sizeof ring);
    ring_xy[0] = (ring[0] - m->M[0]) * m->u[0] + (ring[1] - m->M[1]) * m->u[1] + (ring[2] - m->M[2]) * m->u[2];
    ring_xy[1] = (ring[0] - m->M[0]) * m->v[0] + (ring[1] - m->M[1]) * m->v[1] + (ring[2] - m->M[2]) * m->v[2];
    surface_through (m, in[0], in[1], pin);
    zin = (pin[0] - m->M[0]) * m->w[0] + (pin[1] - m->M[1]) * m->w[1] + (pin[2] - m->M[2]) * m->w[2];
    zin += -0.15f + s.protrude - (sign < 0 ? s.tuck : 0);

    for (int r = 0; r < ROW_RING; r++) {
      ThVertex *v = &vx[r * COLS + c];
      float p[3], rgb[3], weight = lower;
      ThHeadPart part;

      if (r < ROW_INNER) {
        /* the cavity: a bag from the inner lip contour back into the head */
        float q = (float) r / ROW_INNER, bulge = 4.f * q * (1.f - q);
        mouth_to_head (m, in[0] * sqrtf (q) * (0.85f + 0.15f * q),
                       in[1] * q + sign * 1.5f * bulge * (0.6f + 0.4f * fabsf (sinf (theta))),
                       zin - 3.6f * (1.f - q), p);
        for (int k = 0; k < 3; k++)
          rgb[k] = lerpf (0.03f, k == 0 ? 0.30f : 0.08f, q * q);
        part = TH_PART_CAVITY;
      } else if (r <= ROW_OUTER) {
        /* the lips: from the inner contour over the red to the outer one */
        float q = (float) (r - ROW_INNER) / (ROW_OUTER - ROW_INNER);
        float x = lerpf (in[0], out[0], q), y = lerpf (in[1], out[1], q);
        float full = sign > 0 ? 0.42f : 0.5f;
        float bulge = full * powf (fabsf (sinf (G_PI * q)), 0.7f) - 0.15f * (1.f - q) * (1.f - q);
        float t = smooth (0.8f, 1.0f, q);
        surface_through (m, x, y, p);
        for (int k = 0; k < 3; k++) {
          p[k] += (bulge + s.protrude * (1.f - 0.3f * q)) * m->w[k];
          if (sign < 0)
            p[k] -= s.tuck * (1.f - q) * m->w[k];
          rgb[k] = lerpf (lip_rgb[k], skin_rgb[k], t) * (q < 0.1f ? 0.5f : 1.f);
        }
        part = TH_PART_LIPS;
      } else {
        /* skin from the outer lip contour out to the head's rows */
        float q = (float) (r - ROW_OUTER) / (ROW_RING - ROW_OUTER);
        float e = smooth (0.f, 1.f, q);
        float x = lerpf (out[0], ring_xy[0], e), y = lerpf (out[1], ring_xy[1], e), p2[3];
        surface_through (m, x, y, p2);
        for (int k = 0; k < 3; k++) {
          p[k] = lerpf (p2[k] + s.protrude * 0.7f * (1 - q) * (1 - q) * m->w[k], ring[k],
                        smooth (0.6f, 1.f, q));
          rgb[k] = skin_rgb[k];
        }
        weight = lerpf (lower, spatial_jaw_weight (m, p), q);
        part = TH_PART_SKIN;
      }
      jaw_apply (m, p, weight, v->p);
      memcpy (v->c, rgb, sizeof rgb);
      v->part = part;
    }
  }
  for (int r = 0; r <= ROWS_HEAD; r++)
    for (int c = 0; c < COLS; c++) {
      ThVertex *v = &vx[(ROW_RING + r) * COLS + c];
      float h = m->head_hair[r][c];
      jaw_apply (m, m->head_rest[r][c], m->head_jaw[r][c], v->p);
      for (int k = 0; k < 3; k++)
        v->c[k] = lerpf (skin_rgb[k], hair_rgb[k], h);
      v->part = h > 0.5f ? TH_PART_HAIR : TH_PART_SKIN;
    }
  mesh_grid (f, 0, ROWS, COLS, TRUE);
  mesh_normals (f, 0, FALSE);

  /* ground truth, measured on the vertices */
  {
    const ThVertex *up = &vx[ROW_INNER * COLS + COLS / 4];
    const ThVertex *lo = &vx[ROW_INNER * COLS + 3 * COLS / 4];
    const ThVertex *right = &vx[ROW_OUTER * COLS + 0];
    const ThVertex *left = &vx[ROW_OUTER * COLS + COLS / 2];
    float dy[3], dx[3];
    for (int k = 0; k < 3; k++) {
      dy[k] = up->p[k] - lo->p[k];
      dx[k] = right->p[k] - left->p[k];
    }
    meas->jaw_deg = jaw * 180.f / G_PI;
    meas->lip_gap = MAX (0.f, dot3 (dy, m->v));
    meas->mouth_width = sqrtf (dot3 (dx, dx));
    meas->protrusion = s.protrude;
    memcpy (meas->mouth_centre, m->M, sizeof m->M);
    memcpy (meas->mouth_u, m->u, sizeof m->u);
    memcpy (meas->mouth_v, m->v, sizeof m->v);
    meas->n_outline = G_N_ELEMENTS (meas->lip_outline);
    for (guint i = 0; i < meas->n_outline; i++)
      memcpy (meas->lip_outline[i], vx[ROW_OUTER * COLS + i * COLS / meas->n_outline].p,
              sizeof meas->lip_outline[i]);
  }
}

/* The tongue, in the jaw's frame: a flattened ellipsoid whose front rises
 * towards the teeth for l t d n th. */
static void
build_tongue (ThHeadModel *m, float tip)
{
  const float rgb[3] = { 0.72f, 0.33f, 0.36f };
  const int rows = 14, cols = 24;
  guint32 first;

  th_mesh_clear (m->tongue);
  first = 0;
  for (int i = 0; i < rows; i++) {
    float a = G_PI * i / (rows - 1);
    for (int j = 0; j < cols; j++) {
      float b = 2 * G_PI * j / cols;
      float ux = sinf (a) * cosf (b), uy = sinf (a) * sinf (b), uz = cosf (a);
      float x = 1.55f * ux, y = -1.05f + 0.5f * uy, z = -2.9f + 1.75f * uz, p[3];
      float front = smooth (0.2f, 1.f, uz);
      y += tip * 1.05f * front * front;
      z += tip * 0.55f * front * front;
      mouth_to_head (m, x, y, z, p);
      mesh_add (m->tongue, p, rgb, TH_PART_TONGUE);
    }
  }
  mesh_grid (m->tongue, first, rows, cols, TRUE);
  mesh_normals (m->tongue, first, TRUE);
}

/* Eyelids: spherical shells over the eyeballs; the upper one comes down to blink. */
static void
build_lids (ThHeadModel *m, float blink)
{
  const float lid_rgb[3] = { 0.82f, 0.60f, 0.50f };
  const float lash_rgb[3] = { 0.12f, 0.08f, 0.06f };
  const int rows = 9, cols = 18;

  th_mesh_clear (m->lids);
  for (int s = 0; s < 2; s++)
    for (int lid = 0; lid < 2; lid++) {
      /* angles from the lid's pole (up for the upper lid, down for the lower) */
      float edge = lid == 0 ? lerpf (1.22f, 1.98f, clampf (blink, 0, 1)) : 1.25f;
      float sgn = lid == 0 ? 1.f : -1.f;
      guint32 first = m->lids->vertices->len;
      for (int i = 0; i < rows; i++) {
        float a = edge * i / (rows - 1);
        for (int j = 0; j < cols; j++) {
          float b = lerpf (-1.9f, 1.9f, (float) j / (cols - 1));
          float r = 1.27f + 0.03f * (i == rows - 1);
          float p[3] = {
            m->eye_centre[s][0] + r * sinf (a) * sinf (b),
            m->eye_centre[s][1] + sgn * r * cosf (a),
            m->eye_centre[s][2] + r * sinf (a) * cosf (b),
          };
          mesh_add (m->lids, p, i >= rows - 2 && lid == 0 ? lash_rgb : lid_rgb, TH_PART_SKIN);
        }
      }
      mesh_grid (m->lids, first, rows, cols, FALSE);
      mesh_normals (m->lids, first, lid == 0);
    }
}

ThHeadModel *
th_head_model_new (void)
{
  ThHeadModel *m = g_new0 (ThHeadModel, 1);
  float a0[3] = { 0, -4.7f, 9.0f }, up[3];

  m->face = th_mesh_new ();
  m->tongue = th_mesh_new ();
  m->lids = th_mesh_new ();
  m->upper_teeth = th_mesh_new ();
  m->lower_teeth = th_mesh_new ();
  m->eyes = th_mesh_new ();
  m->rigid = th_mesh_new ();
  m->torso = th_mesh_new ();

  normalize3 (a0);
  head_surface (a0, m->M, NULL);
  memcpy (m->w, a0, sizeof a0);
  m->u[0] = 1; m->u[1] = 0; m->u[2] = 0;
  cross3 (m->w, m->u, up);
  normalize3 (up);
  memcpy (m->v, up, sizeof up);
  /* the jaw turns about the temporomandibular joints, in front of the ears */
  m->jaw_pivot[0] = 0; m->jaw_pivot[1] = 0.3f; m->jaw_pivot[2] = -1.0f;
  set_jaw (m, 0);

  init_head_rows (m);
  build_teeth (m);
  build_rigid (m);
  {
    ThFaceState rest = { { { 0 } }, 0, 0 };
    ThFaceMeasure meas;
    rest.art = *th_coart_target (TH_PH_SIL);
    th_head_model_update (m, &rest, &meas);
  }
  return m;
}

void
th_head_model_free (ThHeadModel *m)
{
  if (m == NULL)
    return;
  th_mesh_free (m->face);
  th_mesh_free (m->tongue);
  th_mesh_free (m->lids);
  th_mesh_free (m->upper_teeth);
  th_mesh_free (m->lower_teeth);
  th_mesh_free (m->eyes);
  th_mesh_free (m->rigid);
  th_mesh_free (m->torso);
  g_free (m);
}

void
th_head_model_update (ThHeadModel *m, const ThFaceState *state, ThFaceMeasure *measure)
{
  g_return_if_fail (m != NULL && state != NULL && measure != NULL);

  build_face (m, state, measure);
  build_tongue (m, clampf (state->art.v[TH_ART_TONGUE], 0, 1));
  build_lids (m, state->blink);
}

guint
th_head_model_pieces (const ThHeadModel *m, ThHeadPiece *pieces, guint n)
{
  static const float identity[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
  float jaw[16];
  const ThMesh *head[] = { m->face, m->upper_teeth, m->eyes, m->lids, m->rigid };
  guint i = 0;

  g_return_val_if_fail (n >= 8, 0);
  jaw_piece_matrix (m, jaw);
  for (guint k = 0; k < G_N_ELEMENTS (head); k++, i++) {
    pieces[i].mesh = head[k];
    memcpy (pieces[i].matrix, identity, sizeof identity);
    pieces[i].in_head = TRUE;
  }
  pieces[i].mesh = m->lower_teeth;
  memcpy (pieces[i].matrix, jaw, sizeof jaw);
  pieces[i++].in_head = TRUE;
  pieces[i].mesh = m->tongue;
  memcpy (pieces[i].matrix, jaw, sizeof jaw);
  pieces[i++].in_head = TRUE;
  pieces[i].mesh = m->torso;
  memcpy (pieces[i].matrix, identity, sizeof identity);
  pieces[i++].in_head = FALSE;
  return i;
}

void
th_head_model_neck_pivot (float pivot[3])
{
  pivot[0] = 0;
  pivot[1] = -8.5f;
  pivot[2] = -1.5f;
}
