/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-head-render.h: offscreen OpenGL (OSMesa, llvmpipe) rendering of the
 * synthetic speaker, with the frame's exact ground truth.
 *
 * One renderer owns one OSMesa context: use it from one thread at a time (two
 * renderers can run in two threads).
 */
#pragma once

#include <glib.h>

#include "th-head-model.h"

G_BEGIN_DECLS

#define TH_RENDER_ERROR (th_render_error_quark ())
GQuark th_render_error_quark (void);

typedef enum {
  TH_RENDER_ERROR_SIZE,     /* width or height out of range */
  TH_RENDER_ERROR_CONTEXT,  /* OSMesa could not make a context */
} ThRenderError;

/* Head pose: rotations (degrees) about the top of the neck, translation (cm). */
typedef struct {
  float yaw, pitch, roll;
  float tx, ty, tz;
} ThHeadPose;

/* What the frame shows, exactly. Pixels count from the top left. */
typedef struct {
  ThFaceMeasure face;
  float mouth_centre_px[2];  /* projected rest mouth centre */
  /* mouth-plane cm (x right, y up, origin = rest mouth centre) -> pixels:
   * px = a[0] x + a[1] y + a[2], py = a[3] x + a[4] y + a[5] (pose included) */
  float mouth_affine[6];
  float mouth_bbox[4];       /* x0, y0, x1, y1 of the outer lip contour */
  /* visible pixels of each part inside the mouth box */
  guint lips_px, cavity_px, teeth_px, tongue_px;
} ThRenderTruth;

typedef struct _ThHeadRenderer ThHeadRenderer;

/* WIDTH x HEIGHT in 16..4096. */
ThHeadRenderer *th_head_renderer_new (guint width, guint height, GError **error);
void th_head_renderer_free (ThHeadRenderer *renderer);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThHeadRenderer, th_head_renderer_free)

guint th_head_renderer_width (const ThHeadRenderer *renderer);
guint th_head_renderer_height (const ThHeadRenderer *renderer);

/* Renders one frame into BGRA (width * height * 4 bytes, rows top-down, alpha
 * 255) and fills TRUTH (may be NULL). */
void th_head_renderer_draw (ThHeadRenderer *renderer, const ThFaceState *state,
                            const ThHeadPose *pose, guint8 *bgra, ThRenderTruth *truth);

G_END_DECLS
