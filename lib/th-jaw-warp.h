/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-jaw-warp.h: the background's jaw moved to the pasted mouth's.
 *
 * The background track is one take; the mouth pasted into it comes from
 * another. Where the pasted mouth is open and the background's was closed, the
 * lips part above a chin that does not move: a face landmark detector (and a
 * viewer) reads a jaw that does not follow the mouth, and the cheeks beside the
 * mouth hold still while it speaks. Each unit and each background frame know
 * where their chin was (ThOutline's chin, dlib's point 8, in mouth image
 * coordinates), so the background is warped, before the mouth is pasted, by a
 * smooth displacement field that carries its chin onto the unit's: full at the
 * chin and across the lower jaw, fading to nothing towards the nose, past the
 * jaw's sides and down the neck (th_jaw_warp_weight). The skin between moves
 * as it does when the jaw opens; the upper face and the scene stay.
 *
 * The field lives in the mouth image's coordinates (u, v), scaled by the
 * background's mouth-centre-to-chin distance D, so it fits any resolution and
 * window. Samples are moved backwards (out(x) = in(x - d(x))) with Catmull-Rom
 * interpolation; the field's slope stays below 1 (the chin moves at most
 * TH_JAW_WARP_MAX_MOVE D), so it never folds.
 *
 *   ThJawWarp w;
 *   if (th_jaw_warp_init (&w, placement, mw, mh, &bg_outline, &unit_outline, fw, fh))
 *     th_jaw_warp_apply (&w, planes, 3, scratch);
 */
#pragma once

#include <glib.h>

#include "th-outline.h"
#include "th-patch.h"

G_BEGIN_DECLS

/* A move of the chin under this many frame pixels is not made: it would not
 * show, and the warp costs about 1 ms per frame at 640x480. */
#define TH_JAW_WARP_MIN_MOVE 0.25f

/* The chin moves at most this fraction of D (a failed landmark must not tear
 * the face). */
#define TH_JAW_WARP_MAX_MOVE 0.3f

typedef struct {
  float affine[6];      /* mouth image -> frame (the placement) */
  float inverse[6];     /* frame -> mouth image */
  float cv;             /* the mouth image's centre row */
  float d;              /* the background's mouth-centre-to-chin distance D, mouth image px */
  float chin_u, chin_v; /* the background's chin */
  float du, dv;         /* how far its chin moves, mouth image px */
  gint x0, y0, x1, y1;  /* the frame pixels the field reaches: [x0, x1) x [y0, y1) */
  /* the field's bounds and reciprocal lengths, mouth image px (th_jaw_warp_init) */
  float top, full, hold, bottom, half_in, r_up, r_neck, r_side;
} ThJawWarp;

/* The field that moves BACKGROUND's chin onto TARGET's, for a background frame
 * whose MW x MH mouth image PLACEMENT maps into a FRAME_W x FRAME_H frame.
 * FALSE when there is nothing to move: a chin unknown in either, a chin not
 * below the mouth centre, a singular placement, or a move under
 * TH_JAW_WARP_MIN_MOVE. */
gboolean th_jaw_warp_init (ThJawWarp *warp, const float placement[6], guint mw, guint mh,
                           const ThOutline *background, const ThOutline *target,
                           gint frame_w, gint frame_h);

/* The field's weight at mouth image point (U, V), 0 .. 1: 1 at the chin. */
float th_jaw_warp_weight (const ThJawWarp *warp, float u, float v);

/* The displacement at frame point (X, Y), frame pixels (where the content at
 * (X, Y) comes to lie is X + DX; th_jaw_warp_apply samples at X - DX). */
void th_jaw_warp_displacement (const ThJawWarp *warp, float x, float y, float *dx, float *dy);

/* Warps the N_PLANES planes in place (each with its own subsampling and pixel
 * stride; the packed components of one buffer are separate planes). SCRATCH
 * holds a copy of what is read. */
void th_jaw_warp_apply (const ThJawWarp *warp, const ThPlane *planes, guint n_planes,
                        GByteArray *scratch);

G_END_DECLS
