/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-head-render.c: OSMesa context, fixed-function lighting, truth pass. */
#include "th-head-render.h"

#include <GL/osmesa.h>
#include <math.h>
#include <string.h>

G_DEFINE_QUARK (th-render-error-quark, th_render_error)

#define FOVY_DEG 34.0
#define CAMERA_DIST 60.0f
#define CAMERA_Y -3.0f

struct _ThHeadRenderer {
  OSMesaContext ctx;
  guint width, height;
  guint8 *buffer;          /* OSMesa's BGRA, rows bottom-up */
  ThHeadModel *model;
  GArray *id_colours;      /* guint8 RGB per vertex for the truth pass */
  float proj[16], view[16];
};

/* ---- 4x4 column-major matrices ------------------------------------------ */

static void
mat_identity (float m[16])
{
  memset (m, 0, 16 * sizeof (float));
  m[0] = m[5] = m[10] = m[15] = 1;
}

static void
mat_mul (const float a[16], const float b[16], float out[16])
{
  float r[16];
  for (int c = 0; c < 4; c++)
    for (int rr = 0; rr < 4; rr++) {
      float s = 0;
      for (int k = 0; k < 4; k++)
        s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  memcpy (out, r, sizeof r);
}

static void
mat_translate (float m[16], float x, float y, float z)
{
  mat_identity (m);
  m[12] = x; m[13] = y; m[14] = z;
}

static void
mat_rotate (float m[16], float deg, float x, float y, float z)
{
  float a = deg * G_PI / 180.f, c = cosf (a), s = sinf (a), t = 1 - c;
  mat_identity (m);
  m[0] = t * x * x + c;     m[4] = t * x * y - s * z; m[8] = t * x * z + s * y;
  m[1] = t * x * y + s * z; m[5] = t * y * y + c;     m[9] = t * y * z - s * x;
  m[2] = t * x * z - s * y; m[6] = t * y * z + s * x; m[10] = t * z * z + c;
}

static void
mat_apply (const float m[16], const float p[3], float out[4])
{
  for (int r = 0; r < 4; r++)
    out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
}

/* Head pose as a matrix: rotations about the neck pivot, then the shift. */
static void
pose_matrix (const ThHeadPose *pose, float out[16])
{
  float pivot[3], t[16], r[16];
  th_head_model_neck_pivot (pivot);
  mat_translate (out, pivot[0] + pose->tx, pivot[1] + pose->ty, pivot[2] + pose->tz);
  mat_rotate (r, pose->yaw, 0, 1, 0);
  mat_mul (out, r, out);
  mat_rotate (r, pose->pitch, 1, 0, 0);
  mat_mul (out, r, out);
  mat_rotate (r, pose->roll, 0, 0, 1);
  mat_mul (out, r, out);
  mat_translate (t, -pivot[0], -pivot[1], -pivot[2]);
  mat_mul (out, t, out);
}

/* ---- the renderer --------------------------------------------------------- */

ThHeadRenderer *
th_head_renderer_new (guint width, guint height, GError **error)
{
  ThHeadRenderer *r;
  double f, aspect, n = 20, fa = 140;

  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    g_set_error (error, TH_RENDER_ERROR, TH_RENDER_ERROR_SIZE,
                 "frame size %ux%u is outside 16x16..4096x4096", width, height);
    return NULL;
  }
  r = g_new0 (ThHeadRenderer, 1);
  r->width = width;
  r->height = height;
  /* a legacy (compatibility) context: the fixed-function pipeline is enough */
  r->ctx = OSMesaCreateContextExt (OSMESA_BGRA, 24, 0, 0, NULL);
  if (r->ctx == NULL) {
    g_set_error (error, TH_RENDER_ERROR, TH_RENDER_ERROR_CONTEXT,
                 "OSMesa could not create a rendering context");
    g_free (r);
    return NULL;
  }
  r->buffer = g_malloc0 ((gsize) width * height * 4);
  r->model = th_head_model_new ();
  r->id_colours = g_array_new (FALSE, FALSE, 3);

  aspect = (double) width / height;
  f = 1.0 / tan (FOVY_DEG * G_PI / 360.0);
  memset (r->proj, 0, sizeof r->proj);
  r->proj[0] = f / aspect;
  r->proj[5] = f;
  r->proj[10] = (fa + n) / (n - fa);
  r->proj[11] = -1;
  r->proj[14] = 2 * fa * n / (n - fa);
  mat_translate (r->view, 0, -CAMERA_Y, -CAMERA_DIST);
  return r;
}

void
th_head_renderer_free (ThHeadRenderer *r)
{
  if (r == NULL)
    return;
  OSMesaDestroyContext (r->ctx);
  th_head_model_free (r->model);
  g_array_unref (r->id_colours);
  g_free (r->buffer);
  g_free (r);
}

guint
th_head_renderer_width (const ThHeadRenderer *r)
{
  return r->width;
}

guint
th_head_renderer_height (const ThHeadRenderer *r)
{
  return r->height;
}

static void
setup_lights (void)
{
  const GLfloat key_pos[4] = { -0.45f, 0.55f, 0.75f, 0 };
  const GLfloat key_col[4] = { 0.80f, 0.78f, 0.74f, 1 };
  const GLfloat fill_pos[4] = { 0.7f, -0.1f, 0.5f, 0 };
  const GLfloat fill_col[4] = { 0.30f, 0.32f, 0.36f, 1 };
  const GLfloat spec[4] = { 0.22f, 0.22f, 0.22f, 1 };
  const GLfloat ambient[4] = { 0.28f, 0.27f, 0.27f, 1 };
  const GLfloat mat_spec[4] = { 0.25f, 0.25f, 0.25f, 1 };

  glMatrixMode (GL_MODELVIEW);
  glLoadIdentity ();
  glLightfv (GL_LIGHT0, GL_POSITION, key_pos);
  glLightfv (GL_LIGHT0, GL_DIFFUSE, key_col);
  glLightfv (GL_LIGHT0, GL_SPECULAR, spec);
  glLightfv (GL_LIGHT1, GL_POSITION, fill_pos);
  glLightfv (GL_LIGHT1, GL_DIFFUSE, fill_col);
  glLightModelfv (GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightModeli (GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  glEnable (GL_LIGHT0);
  glEnable (GL_LIGHT1);
  glColorMaterial (GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glEnable (GL_COLOR_MATERIAL);
  glMaterialfv (GL_FRONT_AND_BACK, GL_SPECULAR, mat_spec);
  glMaterialf (GL_FRONT_AND_BACK, GL_SHININESS, 24.f);
  glEnable (GL_NORMALIZE);
}

static void
draw_background (void)
{
  /* a soft vertical gradient, fixed: the static background of the recording */
  glDisable (GL_LIGHTING);
  glDisable (GL_DEPTH_TEST);
  glMatrixMode (GL_PROJECTION);
  glLoadIdentity ();
  glMatrixMode (GL_MODELVIEW);
  glLoadIdentity ();
  glBegin (GL_QUADS);
  glColor3f (0.42f, 0.45f, 0.50f);
  glVertex2f (-1, -1);
  glVertex2f (1, -1);
  glColor3f (0.62f, 0.66f, 0.70f);
  glVertex2f (1, 1);
  glVertex2f (-1, 1);
  glEnd ();
}

static void
draw_mesh (const ThMesh *mesh, const guint8 *id_colours)
{
  const ThVertex *v = (const ThVertex *) mesh->vertices->data;
  if (mesh->indices->len == 0)
    return;
  glVertexPointer (3, GL_FLOAT, sizeof (ThVertex), v->p);
  glNormalPointer (GL_FLOAT, sizeof (ThVertex), v->n);
  if (id_colours)
    glColorPointer (3, GL_UNSIGNED_BYTE, 3, id_colours);
  else
    glColorPointer (3, GL_FLOAT, sizeof (ThVertex), v->c);
  glDrawElements (GL_TRIANGLES, mesh->indices->len, GL_UNSIGNED_INT, mesh->indices->data);
}

static void
draw_pieces (ThHeadRenderer *r, const ThHeadPiece *pieces, guint n, const float pose[16],
             gboolean ids)
{
  glMatrixMode (GL_PROJECTION);
  glLoadMatrixf (r->proj);
  glMatrixMode (GL_MODELVIEW);
  glEnableClientState (GL_VERTEX_ARRAY);
  glEnableClientState (GL_NORMAL_ARRAY);
  glEnableClientState (GL_COLOR_ARRAY);
  for (guint i = 0; i < n; i++) {
    float m[16];
    const guint8 *colours = NULL;
    mat_mul (r->view, pieces[i].in_head ? pose : (float[16]) { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 }, m);
    mat_mul (m, pieces[i].matrix, m);
    glLoadMatrixf (m);
    if (ids) {
      const ThVertex *v = (const ThVertex *) pieces[i].mesh->vertices->data;
      g_array_set_size (r->id_colours, pieces[i].mesh->vertices->len);
      for (guint k = 0; k < pieces[i].mesh->vertices->len; k++) {
        guint8 *c = (guint8 *) r->id_colours->data + 3 * k;
        c[0] = v[k].part;
        c[1] = c[2] = 0;
      }
      colours = (const guint8 *) r->id_colours->data;
    }
    draw_mesh (pieces[i].mesh, colours);
  }
  glDisableClientState (GL_VERTEX_ARRAY);
  glDisableClientState (GL_NORMAL_ARRAY);
  glDisableClientState (GL_COLOR_ARRAY);
}

static void
project (const ThHeadRenderer *r, const float pose[16], const float p[3], float px[2])
{
  float a[4], b[4], c[4], q[3];
  mat_apply (pose, p, a);
  q[0] = a[0]; q[1] = a[1]; q[2] = a[2];
  mat_apply (r->view, q, b);
  q[0] = b[0]; q[1] = b[1]; q[2] = b[2];
  mat_apply (r->proj, q, c);
  px[0] = (c[0] / c[3] * 0.5f + 0.5f) * r->width;
  px[1] = (1.f - (c[1] / c[3] * 0.5f + 0.5f)) * r->height;
}

/* Projected mouth placement, and pixels per part from a flat id pass clipped
 * to the mouth box. */
static void
measure_truth (ThHeadRenderer *r, const ThHeadPiece *pieces, guint n, const float pose[16],
               ThRenderTruth *t)
{
  const ThFaceMeasure *f = &t->face;
  float c[2], ex[2], ey[2], pt[3];
  int x0, y0, x1, y1, w, h;
  guint counts[TH_N_PARTS] = { 0 };

  project (r, pose, f->mouth_centre, c);
  for (int k = 0; k < 3; k++)
    pt[k] = f->mouth_centre[k] + f->mouth_u[k];
  project (r, pose, pt, ex);
  for (int k = 0; k < 3; k++)
    pt[k] = f->mouth_centre[k] + f->mouth_v[k];
  project (r, pose, pt, ey);
  t->mouth_centre_px[0] = c[0];
  t->mouth_centre_px[1] = c[1];
  t->mouth_affine[0] = ex[0] - c[0];
  t->mouth_affine[1] = ey[0] - c[0];
  t->mouth_affine[2] = c[0];
  t->mouth_affine[3] = ex[1] - c[1];
  t->mouth_affine[4] = ey[1] - c[1];
  t->mouth_affine[5] = c[1];

  t->mouth_bbox[0] = t->mouth_bbox[1] = G_MAXFLOAT;
  t->mouth_bbox[2] = t->mouth_bbox[3] = -G_MAXFLOAT;
  for (guint i = 0; i < f->n_outline; i++) {
    float p[2];
    project (r, pose, f->lip_outline[i], p);
    t->mouth_bbox[0] = MIN (t->mouth_bbox[0], p[0]);
    t->mouth_bbox[1] = MIN (t->mouth_bbox[1], p[1]);
    t->mouth_bbox[2] = MAX (t->mouth_bbox[2], p[0]);
    t->mouth_bbox[3] = MAX (t->mouth_bbox[3], p[1]);
  }

  x0 = CLAMP ((int) floorf (t->mouth_bbox[0]) - 1, 0, (int) r->width);
  x1 = CLAMP ((int) ceilf (t->mouth_bbox[2]) + 1, 0, (int) r->width);
  y0 = CLAMP ((int) floorf (t->mouth_bbox[1]) - 1, 0, (int) r->height);
  y1 = CLAMP ((int) ceilf (t->mouth_bbox[3]) + 1, 0, (int) r->height);
  w = x1 - x0;
  h = y1 - y0;
  if (w > 0 && h > 0) {
    g_autofree guint8 *ids = g_malloc ((gsize) w * h * 4);
    glEnable (GL_SCISSOR_TEST);
    /* GL's rows count from the bottom */
    glScissor (x0, r->height - y1, w, h);
    glClearColor (1, 1, 1, 1);
    glClear (GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable (GL_LIGHTING);
    glShadeModel (GL_FLAT);
    glEnable (GL_DEPTH_TEST);
    draw_pieces (r, pieces, n, pose, TRUE);
    glFinish ();
    glReadPixels (x0, r->height - y1, w, h, GL_BGRA, GL_UNSIGNED_BYTE, ids);
    glDisable (GL_SCISSOR_TEST);
    glShadeModel (GL_SMOOTH);
    for (int i = 0; i < w * h; i++) {
      /* BGRA: the id went into red */
      guint8 id = ids[4 * i + 2];
      if (id < TH_N_PARTS)
        counts[id]++;
    }
  }
  t->lips_px = counts[TH_PART_LIPS];
  t->cavity_px = counts[TH_PART_CAVITY];
  t->teeth_px = counts[TH_PART_TEETH];
  t->tongue_px = counts[TH_PART_TONGUE];
}

void
th_head_renderer_draw (ThHeadRenderer *r, const ThFaceState *state, const ThHeadPose *pose,
                       guint8 *bgra, ThRenderTruth *truth)
{
  ThHeadPiece pieces[16];
  ThFaceMeasure measure;
  float pm[16];
  guint n;
  gsize stride;

  g_return_if_fail (r != NULL && state != NULL && pose != NULL && bgra != NULL);

  OSMesaMakeCurrent (r->ctx, r->buffer, GL_UNSIGNED_BYTE, r->width, r->height);
  th_head_model_update (r->model, state, &measure);
  n = th_head_model_pieces (r->model, pieces, G_N_ELEMENTS (pieces));
  pose_matrix (pose, pm);

  glViewport (0, 0, r->width, r->height);
  glDisable (GL_DITHER);
  glClearColor (0.5f, 0.5f, 0.5f, 1);
  glClear (GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  draw_background ();
  setup_lights ();
  glEnable (GL_LIGHTING);
  glEnable (GL_DEPTH_TEST);
  glShadeModel (GL_SMOOTH);
  draw_pieces (r, pieces, n, pm, FALSE);
  glFinish ();

  /* OSMesa's rows run bottom-up */
  stride = (gsize) r->width * 4;
  for (guint y = 0; y < r->height; y++)
    memcpy (bgra + y * stride, r->buffer + (r->height - 1 - y) * stride, stride);
  for (gsize i = 3; i < stride * r->height; i += 4)
    bgra[i] = 255;

  if (truth) {
    truth->face = measure;
    measure_truth (r, pieces, n, pm, truth);
  }
}
