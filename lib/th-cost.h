/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-cost.h: the cost functions of unit selection, paper section 2.2.1.
 *
 *   TC(i,u)   eq. (1)  target cost: context-weighted phoneme distance
 *   f(U1,U2)  eq. (3)  visual cost: sum over feature groups of k_d * ||U1^d - U2^d||,
 *                      in CC against the frame recorded after U2 (th_concat_cost)
 *   g(u1,u2)  eq. (4)  skip cost: 0 for the next recorded frame, w_i otherwise
 *   CC        eq. (2)  wccf * f + wccg * g
 *   PC        eq. (5)/(6) = wtc * C1 + wtraj * C4 + wcc * wccf * C2 + wcc * wccg * C3
 *
 * Beyond the paper, the target cost of unit u at frame i gains a trajectory term:
 * wtc * TC(i,u) + wtraj * TJ(i,u), TJ the distance of the unit's visual parameters
 * to those the table's predictor expects at frame i (th-trajectory.h), C4 its sum
 * over the path. wtraj = 0 (the default) is the paper's cost exactly.
 */
#pragma once

#include <glib.h>

#include "th-units.h"

G_BEGIN_DECLS

/* Largest p: jumps of more frames cost the same anyway. */
#define TH_MAX_SKIP 64

typedef struct {
  guint n;        /* phoneme context length: frames each side, <= TH_MAX_CONTEXT */
  float beta1;    /* < 0: context weight v_t = exp (beta1 * |t|) */
  float beta2;    /* > 0: skip weight w_i = exp (beta2 * i) */
  guint p;        /* frame jumps >= p (or another sequence) cost w_p */
  float wtc;      /* weight of the target cost */
  float wcc;      /* weight of the concatenation cost */
  float wccf;     /* weight of the visual cost in CC */
  float wccg;     /* weight of the skip cost in CC */
  float wtraj;    /* weight of the trajectory term TJ; 0 = off */
  guint n_groups; /* feature groups; 0 = derive k from the table */
  float k[TH_MAX_FEATURE_GROUPS]; /* k_d per feature group */
} ThCostParams;

/* Defaults: n = 2 (80 ms each side at 25 fps, about a phoneme), beta1 = -0.5
 * (the neighbours at +-2 frames weigh 0.37), beta2 = 0.2 and p = 6 (repeating a
 * frame costs exp (0.2) = 1.2, a jump of 6 or more frames or to another sentence
 * exp (1.2) = 3.3), all four weights 1 (training finds better ones), and k taken
 * from the table's discrimination weights. */
#define TH_COST_DEFAULT_N 2
#define TH_COST_DEFAULT_BETA1 (-0.5f)
#define TH_COST_DEFAULT_BETA2 0.2f
#define TH_COST_DEFAULT_P 6
#define TH_COST_DEFAULT_WEIGHT 1.0f
#define TH_COST_DEFAULT_WTC 10.0f
/* wtraj is 0 unless set or trained; TH_COST_TRAJECTORY_SCALE is the scale training
 * starts from (a trajectory term about as strong as the target cost's 10). */
#define TH_COST_DEFAULT_WTRAJ 0.0f
#define TH_COST_TRAJECTORY_SCALE 10.0f

void th_cost_params_init (ThCostParams *params);
/* Fills k from TABLE when params->n_groups is 0. */
void th_cost_params_resolve (ThCostParams *params, const ThUnitTable *table);
gboolean th_cost_params_validate (const ThCostParams *params, const ThUnitTable *table,
                                  GError **error);

/* Eq. (1). TARGETS holds the target phonemes of frames i-n .. i+n (2n+1 values,
 * SIL beyond the utterance); the candidate context comes from the unit. */
float th_target_cost (const ThCostParams *params, const guint8 *targets, const ThUnit *unit);

/* The normalised context weights v_t / sum v of eq. (1), 2n+1 values, and eq. (1)
 * with them precomputed (the hot loop of candidate selection). */
void th_target_weights (const ThCostParams *params, float *v);
static inline float
th_target_cost_weighted (const ThCostParams *params, const float *v, const guint8 *targets,
                         const ThUnit *unit)
{
  const float *m = th_phoneme_distance_matrix ();
  const guint8 *ctx = unit->context + TH_MAX_CONTEXT;
  int n = params->n;
  float sum = 0.f;

  for (int t = -n; t <= n; t++)
    sum += v[t + n] * m[targets[t + n] * TH_N_PHONEMES + ctx[t]];
  return sum;
}

/* Whether the trajectory term is on: wtraj > 0 and TABLE has a predictor (NULL
 * when it is off). */
static inline const ThTrajectory *
th_cost_trajectory (const ThCostParams *params, const ThUnitTable *table)
{
  return params->wtraj > 0.f ? th_unit_table_trajectory (table) : NULL;
}

/* Eq. (3), between two feature vectors of TABLE. */
float th_visual_cost (const ThCostParams *params, const ThUnitTable *table,
                      const float *u1, const float *u2);

/* Eq. (4): U1 is the candidate of frame i, U2 the one of frame i-1.
 * Deviation from the letter of eq. (4), which uses |f(u1) - f(u2)|: a step one
 * frame backwards is charged like a jump of two frames, not 0, because playing
 * recorded motion backwards is no longer "consecutively recorded" (and eq. (9)
 * counts segments of forward runs). */
float th_skip_cost (const ThCostParams *params, const ThUnit *u1, const ThUnit *u2);

/* Eq. (2), U1 after U2. Deviation from the letter of eq. (2): the visual cost
 * compares U1 with what U2's recording shows next (th_unit_table_join_features),
 * not with U2 itself. The paper's f (U1, U2) charges every change of the mouth,
 * the recorded motion too, so that a path prefers joins that hold the mouth
 * still and then jump; measured against the recorded continuation, a join is
 * charged for how far it leaves the recorded motion (on GRID s1 the output's
 * lip-opening jerk fell from +2.4 to +2.0 SD off the real recordings' and the
 * opening correlation rose from 0.61 to 0.66). Consecutive frames cost 0. */
float th_concat_cost (const ThCostParams *params, const ThUnitTable *table,
                      guint u1, guint u2);

G_END_DECLS
