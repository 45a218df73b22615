/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-head-model.h: the synthetic speaker's head as triangle meshes, built from an
 * articulation state. Plain C: the OSMesa renderer (th-head-render) draws them.
 *
 * Units are cm in the head frame: x to the viewer's right, y up, z towards the
 * camera, origin in the middle of the skull. The face is one continuous surface
 * whose parameter grid has its pole at the mouth: rings around the mouth run from
 * the back of the mouth cavity over the inner lip contour, the lips and the outer
 * lip contour into the skin of the head, so the lips, their two contours and the
 * dark cavity need no seams.
 */
#pragma once

#include <glib.h>

#include "th-coarticulation.h"

G_BEGIN_DECLS

/* What a vertex belongs to: the ground-truth pass counts pixels by it. */
typedef enum {
  TH_PART_SKIN = 0, TH_PART_LIPS, TH_PART_CAVITY, TH_PART_TEETH, TH_PART_TONGUE,
  TH_PART_EYE, TH_PART_HAIR, TH_PART_OTHER, TH_N_PARTS
} ThHeadPart;

typedef struct {
  float p[3], n[3], c[3];
  guint8 part;
} ThVertex;

typedef struct {
  GArray *vertices;  /* ThVertex */
  GArray *indices;   /* guint32 triangles */
} ThMesh;

ThMesh *th_mesh_new (void);
void th_mesh_free (ThMesh *mesh);
void th_mesh_clear (ThMesh *mesh);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThMesh, th_mesh_free)

/* The state of a face in one frame. */
typedef struct {
  ThArticulators art;  /* from th-coarticulation */
  float blink;         /* 0 open .. 1 closed */
  float brow;          /* brow raise 0..1 */
} ThFaceState;

/* Measured on the built geometry: exact ground truth of the frame. */
typedef struct {
  float jaw_deg;        /* jaw rotation */
  float lip_gap;        /* cm between the inner lip contours at the midline */
  float mouth_width;    /* cm between the lip corners */
  float protrusion;     /* cm the lips move forward from rest */
  float mouth_centre[3];/* head frame: the rest position of the mouth centre */
  float mouth_u[3], mouth_v[3]; /* unit axes of the mouth plane (right, up) */
  float lip_outline[64][3]; /* outer lip contour, head frame */
  guint n_outline;
} ThFaceMeasure;

/* The parts of a head: the deforming face and tongue and eyelids, rebuilt per
 * frame, and rigid ones (teeth, eyes, brows, ears, neck, torso) built once. */
typedef struct _ThHeadModel ThHeadModel;

ThHeadModel *th_head_model_new (void);
void th_head_model_free (ThHeadModel *model);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThHeadModel, th_head_model_free)

/* Rebuilds the deforming meshes for STATE and measures them. */
void th_head_model_update (ThHeadModel *model, const ThFaceState *state,
                           ThFaceMeasure *measure);

/* Meshes to draw, each with the 4x4 column-major transform (head frame) it
 * needs; the jaw ones move with the jaw. Valid until the next update. */
typedef struct {
  const ThMesh *mesh;
  float matrix[16];
  gboolean in_head;    /* FALSE: fixed to the body (torso), not moved by head pose */
} ThHeadPiece;

/* Fills PIECES (at most N) and returns how many. */
guint th_head_model_pieces (const ThHeadModel *model, ThHeadPiece *pieces, guint n);

/* The pivot of head rotations (the top of the neck), head frame. */
void th_head_model_neck_pivot (float pivot[3]);

G_END_DECLS
