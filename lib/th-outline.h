/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-outline.h: the face's outline across a mouth window.
 *
 * A window wide enough to carry the cheeks' motion with the mouth (th-build-db
 * --window 2.2x1.4) reaches the jaw line on the side the head is turned to. An
 * elliptical mask alone then pastes the recorded jaw line (or the scene behind
 * it) over the background's face: a notch in the jaw and colour matching smeared
 * into the scene. The outline says, row by row of the normalized mouth image,
 * where the face ends on either side, so that the mask can stay inside it.
 *
 * Row k (0 .. TH_OUTLINE_ROWS - 1) lies at v = (k + 0.5) MH / TH_OUTLINE_ROWS of a
 * mouth image MH pixels high; left[k] and right[k] are the u coordinates (mouth
 * image pixels, the placement's coordinates) of the face's edge on that row,
 * left[k] < right[k]. A row below the chin has left[k] >= right[k] (no face).
 * NaN in a row: not known there (no clipping on that row).
 *
 * The chin (dlib's point 8, the jaw's lowest) rides along, in the same mouth
 * image coordinates: it lies below the window (v > MH) at the default window,
 * and the compositor moves the background's jaw to the pasted mouth's by it
 * (th-jaw-warp.h). NaN: not known.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_OUTLINE_ROWS 8
/* the rows' edges, then the chin's u and v */
#define TH_OUTLINE_N_VALUES (2 * TH_OUTLINE_ROWS + 2)
/* the rows' edges alone: the records of files written before the chin */
#define TH_OUTLINE_N_ROW_VALUES (2 * TH_OUTLINE_ROWS)

typedef struct {
  float left[TH_OUTLINE_ROWS];
  float right[TH_OUTLINE_ROWS];
  float chin_u, chin_v;
} ThOutline;

/* An outline that clips nothing and has no chin (every value NaN). */
void th_outline_unknown (ThOutline *outline);

/* Whether any row is known. */
gboolean th_outline_known (const ThOutline *outline);
/* Whether the chin is known. */
gboolean th_outline_has_chin (const ThOutline *outline);

/* The outline from the jaw's landmarks X, Y: points 0 .. 16 of dlib's 68 (frame
 * pixels; 0 .. 8 from the speaker's right ear, the image's left, down to the
 * chin, 8 .. 16 up to the other ear; only these 17 are read) of a frame whose mouth image (MH high) is placed
 * by PLACEMENT (mouth image -> frame). Rows above the outline's ends take the
 * end points' u; rows below the chin are empty; the chin is point 8. A singular
 * placement or non-finite landmarks give an unknown outline. */
void th_outline_from_landmarks (const float *x, const float *y, const float placement[6],
                                guint mh, ThOutline *outline);

/* The face's edges at V (mouth image pixels, 0 .. MH) of a mouth image MH high,
 * linear between rows (the first and last rows held beyond their centres).
 * Returns FALSE where the outline is not known there. */
gboolean th_outline_at (const ThOutline *outline, guint mh, float v, float *left, float *right);

/* Where both faces are: per row the larger left and the smaller right edge; a
 * row known in one only keeps that one's edges. The chin is A's (B's where A
 * has none). OUT may be A or B. */
void th_outline_intersect (const ThOutline *a, const ThOutline *b, ThOutline *out);

/* The outline as TH_OUTLINE_N_VALUES floats (left rows, right rows, chin u, v),
 * the layout of the database's outline sections, and back. N_VALUES is
 * TH_OUTLINE_N_VALUES, or TH_OUTLINE_N_ROW_VALUES for a record without the chin
 * (the chin is then unknown). */
void th_outline_to_values (const ThOutline *outline, float values[TH_OUTLINE_N_VALUES]);
void th_outline_from_values (const float *values, guint n_values, ThOutline *outline);

G_END_DECLS
