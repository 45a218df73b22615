/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-head-motion.c: sums of slow sinusoids with random phases; blinks at
 * random intervals with a fast close and a slower opening. */
#include "th-head-motion.h"

#include <math.h>

#define N_DOF 7          /* yaw pitch roll tx ty tz brow */
#define N_WAVES 3
#define MAX_BLINKS 256

struct _ThHeadMotion {
  float freq[N_DOF][N_WAVES], phase[N_DOF][N_WAVES], amp[N_DOF][N_WAVES];
  double blink_at[MAX_BLINKS];  /* s */
  guint n_blinks;
};

/* Peak amplitudes: degrees for rotations, cm for shifts, 0..1 for the brows. */
static const float dof_amp[N_DOF] = { 2.6f, 1.8f, 1.2f, 0.35f, 0.25f, 0.3f, 0.35f };

ThHeadMotion *
th_head_motion_new (guint64 seed, gint64 duration)
{
  ThHeadMotion *m = g_new0 (ThHeadMotion, 1);
  g_autoptr (GRand) rand = g_rand_new_with_seed_array ((const guint32[]) { (guint32) seed, (guint32) (seed >> 32), 0x7e4d }, 3);
  double t, end = (double) duration / TH_SECOND + 1.0;

  for (int d = 0; d < N_DOF; d++)
    for (int k = 0; k < N_WAVES; k++) {
      /* 0.08 to 0.6 Hz: slow drift to a gentle sway, never a tremor */
      m->freq[d][k] = (float) g_rand_double_range (rand, 0.08, 0.6);
      m->phase[d][k] = (float) g_rand_double_range (rand, 0, 2 * G_PI);
      m->amp[d][k] = dof_amp[d] / N_WAVES * (float) g_rand_double_range (rand, 0.5, 1.0);
    }
  /* blinks every 1.5 to 5 s */
  for (t = g_rand_double_range (rand, 0.3, 2.0); t < end && m->n_blinks < MAX_BLINKS;
       t += g_rand_double_range (rand, 1.5, 5.0))
    m->blink_at[m->n_blinks++] = t;
  return m;
}

void
th_head_motion_free (ThHeadMotion *motion)
{
  g_free (motion);
}

/* Lid closure of one blink DT s after it started: 70 ms down, 40 ms shut, 130 ms up. */
static float
blink_shape (double dt)
{
  if (dt < 0 || dt > 0.24)
    return 0;
  if (dt < 0.07)
    return (float) (dt / 0.07);
  if (dt < 0.11)
    return 1;
  return (float) (1.0 - (dt - 0.11) / 0.13);
}

void
th_head_motion_at (const ThHeadMotion *m, gint64 t, ThHeadPose *pose, float *blink,
                   float *brow)
{
  double ts = (double) t / TH_SECOND;
  float v[N_DOF];
  float b = 0;

  g_return_if_fail (m != NULL && pose != NULL);

  for (int d = 0; d < N_DOF; d++) {
    v[d] = 0;
    for (int k = 0; k < N_WAVES; k++)
      v[d] += m->amp[d][k] * sinf ((float) (2 * G_PI * m->freq[d][k] * ts) + m->phase[d][k]);
  }
  pose->yaw = v[0];
  pose->pitch = v[1];
  pose->roll = v[2];
  pose->tx = v[3];
  pose->ty = v[4];
  pose->tz = v[5];
  for (guint i = 0; i < m->n_blinks; i++)
    b = MAX (b, blink_shape (ts - m->blink_at[i]));
  if (blink)
    *blink = b;
  if (brow)
    *brow = CLAMP (v[6] / dof_amp[6] * 0.5f + 0.5f, 0.f, 1.f);
}
