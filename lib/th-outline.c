/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-outline.c: the face's outline across a mouth window. */
#include "th-outline.h"

#include <math.h>

void
th_outline_unknown (ThOutline *outline)
{
  g_return_if_fail (outline != NULL);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++)
    outline->left[k] = outline->right[k] = NAN;
  outline->chin_u = outline->chin_v = NAN;
}

gboolean
th_outline_known (const ThOutline *outline)
{
  g_return_val_if_fail (outline != NULL, FALSE);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++)
    if (isfinite (outline->left[k]) && isfinite (outline->right[k]))
      return TRUE;
  return FALSE;
}

gboolean
th_outline_has_chin (const ThOutline *outline)
{
  g_return_val_if_fail (outline != NULL, FALSE);
  return isfinite (outline->chin_u) && isfinite (outline->chin_v);
}

/* The u of the polyline U, V (N points, V growing from the top end to the chin
 * at N - 1) at height AT: the top end's u above it, NaN below the chin. */
static float
edge_at (const float *u, const float *v, guint n, float at)
{
  if (at <= v[0])
    return u[0];
  for (guint i = 1; i < n; i++)
    if (at <= v[i]) {
      float t = v[i] > v[i - 1] ? (at - v[i - 1]) / (v[i] - v[i - 1]) : 1.f;
      return u[i - 1] + t * (u[i] - u[i - 1]);
    }
  return NAN;
}

void
th_outline_from_landmarks (const float *x, const float *y, const float placement[6],
                           guint mh, ThOutline *outline)
{
  double det;
  float i0, i1, i3, i4, lu[9], lv[9], ru[9], rv[9];

  g_return_if_fail (x != NULL && y != NULL && placement != NULL && outline != NULL);
  th_outline_unknown (outline);
  det = (double) placement[0] * placement[4] - (double) placement[1] * placement[3];
  if (!(fabs (det) > 1e-9) || mh == 0)
    return;
  i0 = (float) (placement[4] / det);
  i1 = (float) (-placement[1] / det);
  i3 = (float) (-placement[3] / det);
  i4 = (float) (placement[0] / det);
  /* the two halves of the jaw, each from its ear down to the chin (point 8) */
  for (guint i = 0; i < 9; i++) {
    guint a = i, b = 16 - i;
    float ax = x[a] - placement[2], ay = y[a] - placement[5];
    float bx = x[b] - placement[2], by = y[b] - placement[5];
    if (!isfinite (ax) || !isfinite (ay) || !isfinite (bx) || !isfinite (by))
      return;
    lu[i] = i0 * ax + i1 * ay;
    lv[i] = i3 * ax + i4 * ay;
    ru[i] = i0 * bx + i1 * by;
    rv[i] = i3 * bx + i4 * by;
  }
  /* a detection folded onto itself (an ear below the chin) is no outline */
  if (!(lv[8] > lv[0]) || !(rv[8] > rv[0]))
    return;
  outline->chin_u = lu[8];
  outline->chin_v = lv[8];
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    float v = (k + 0.5f) * mh / TH_OUTLINE_ROWS;
    float l = edge_at (lu, lv, 9, v), r = edge_at (ru, rv, 9, v);
    if (isnan (l) || isnan (r)) {
      /* below the chin on either side: no face on this row */
      outline->left[k] = outline->right[k] = 0.5f * (lu[8] + ru[8]);
    } else {
      outline->left[k] = l;
      outline->right[k] = r;
    }
  }
}

gboolean
th_outline_at (const ThOutline *outline, guint mh, float v, float *left, float *right)
{
  float pos, t;
  guint k0, k1;

  g_return_val_if_fail (outline != NULL && left != NULL && right != NULL, FALSE);
  if (mh == 0)
    return FALSE;
  pos = v * TH_OUTLINE_ROWS / mh - 0.5f;
  if (!(pos > 0.f)) {
    k0 = k1 = 0;
    t = 0.f;
  } else if (pos >= TH_OUTLINE_ROWS - 1) {
    k0 = k1 = TH_OUTLINE_ROWS - 1;
    t = 0.f;
  } else {
    k0 = (guint) pos;
    k1 = k0 + 1;
    t = pos - k0;
  }
  *left = outline->left[k0] + t * (outline->left[k1] - outline->left[k0]);
  *right = outline->right[k0] + t * (outline->right[k1] - outline->right[k0]);
  return isfinite (*left) && isfinite (*right);
}

void
th_outline_intersect (const ThOutline *a, const ThOutline *b, ThOutline *out)
{
  g_return_if_fail (a != NULL && b != NULL && out != NULL);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    gboolean ka = isfinite (a->left[k]) && isfinite (a->right[k]);
    gboolean kb = isfinite (b->left[k]) && isfinite (b->right[k]);
    float l = ka && kb ? MAX (a->left[k], b->left[k]) : ka ? a->left[k] : b->left[k];
    float r = ka && kb ? MIN (a->right[k], b->right[k]) : ka ? a->right[k] : b->right[k];
    out->left[k] = l;
    out->right[k] = r;
  }
  if (!th_outline_has_chin (a)) {
    out->chin_u = b->chin_u;
    out->chin_v = b->chin_v;
  } else {
    out->chin_u = a->chin_u;
    out->chin_v = a->chin_v;
  }
}

void
th_outline_to_values (const ThOutline *outline, float values[TH_OUTLINE_N_VALUES])
{
  g_return_if_fail (outline != NULL && values != NULL);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    values[k] = outline->left[k];
    values[TH_OUTLINE_ROWS + k] = outline->right[k];
  }
  values[2 * TH_OUTLINE_ROWS] = outline->chin_u;
  values[2 * TH_OUTLINE_ROWS + 1] = outline->chin_v;
}

void
th_outline_from_values (const float *values, guint n_values, ThOutline *outline)
{
  g_return_if_fail (outline != NULL && values != NULL);
  g_return_if_fail (n_values == TH_OUTLINE_N_VALUES || n_values == TH_OUTLINE_N_ROW_VALUES);
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    outline->left[k] = values[k];
    outline->right[k] = values[TH_OUTLINE_ROWS + k];
  }
  outline->chin_u = n_values == TH_OUTLINE_N_VALUES ? values[2 * TH_OUTLINE_ROWS] : NAN;
  outline->chin_v = n_values == TH_OUTLINE_N_VALUES ? values[2 * TH_OUTLINE_ROWS + 1] : NAN;
}
