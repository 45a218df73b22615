/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-rest.c: closed mouths of a clip, the /p b m/ closure measure and the
 * silent, closed run the background track is cut from (th-analysis.h). */
#include "th-analysis.h"

#include <math.h>
#include <stdlib.h>

static int
cmp_float (const void *a, const void *b)
{
  float x = *(const float *) a, y = *(const float *) b;
  return (x > y) - (x < y);
}

float
th_analysis_closed_threshold (const float *opening, guint n, float fraction)
{
  g_autofree float *s = NULL;
  float lo, hi;

  g_return_val_if_fail (opening != NULL || n == 0, 0);
  if (n == 0)
    return 0;
  s = g_memdup2 (opening, sizeof (float) * n);
  qsort (s, n, sizeof (float), cmp_float);
  lo = s[0];
  hi = s[(guint) floor (0.98 * (n - 1) + 0.5)];
  return lo + fraction * (hi - lo);
}

/* the clip's openings, contiguous */
static float *
openings (const float *opening, guint stride, guint n)
{
  float *o = g_new (float, MAX (n, 1));
  for (guint i = 0; i < n; i++)
    o[i] = opening[(gsize) i * stride];
  return o;
}

static gboolean
is_bilabial (guint8 p)
{
  return p == TH_PH_P || p == TH_PH_B || p == TH_PH_M;
}

void
th_analysis_bilabial_closure (const guint8 *phonemes, const float *opening, guint stride,
                              guint n, float fraction, ThClosure *out)
{
  g_autofree float *o = NULL;
  float thr;

  g_return_if_fail ((phonemes != NULL && opening != NULL) || n == 0);
  g_return_if_fail (out != NULL);
  o = openings (opening, stride, n);
  thr = th_analysis_closed_threshold (o, n, fraction);
  for (guint i = 0; i < n;) {
    guint j = i;
    if (!is_bilabial (phonemes[i])) {
      i++;
      continue;
    }
    while (j < n && is_bilabial (phonemes[j]))
      j++;
    for (guint k = i; k < j; k++) {
      if (j - i >= 3 && (k == i || k == j - 1))
        continue;
      out->frames++;
      out->closed += o[k] <= thr;
    }
    i = j;
  }
}

guint
th_analysis_rest_run (const guint8 *phonemes, const float *opening, guint stride, guint n,
                      float fraction, guint *first)
{
  g_autofree float *o = NULL;
  float thr;
  guint best = 0, best_first = 0;

  g_return_val_if_fail ((phonemes != NULL && opening != NULL) || n == 0, 0);
  o = openings (opening, stride, n);
  thr = th_analysis_closed_threshold (o, n, fraction);
  for (guint i = 0; i < n;) {
    guint j = i;
    while (j < n && phonemes[j] == TH_PH_SIL && o[j] <= thr)
      j++;
    if (j - i > best) {
      best = j - i;
      best_first = i;
    }
    i = MAX (j, i + 1);
  }
  if (first != NULL)
    *first = best_first;
  return best;
}
