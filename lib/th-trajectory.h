/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-trajectory.h: a predictor of the speaker's visual parameters from the phoneme
 * context and the position within the phoneme, learned from the unit table itself
 * (beyond the paper; after Wang, Qian, Soong et al., "trajectory-guided sample
 * selection", 2011-2012, where a predicted visual trajectory guides the search).
 *
 * Parameters: a few visual parameters per unit (for a speaker database: mouth
 * opening, width and the leading texture components), each normalised to zero mean
 * and unit variance over the table, so that every parameter counts the same.
 *
 * Position within the phoneme: s = frames since the phoneme began and e = frames
 * until it ends, each capped at 2 (first / second / later frame; last / second to
 * last / earlier): 9 cells. Left and right context: the phoneme before and after the
 * current one when it lies within 2 frames (s or e is 0 or 1).
 *
 * Model (fitted by backfitting, three rounds of shrunk means):
 *
 *   y(i) = base[phoneme, cell] + left[viseme, left viseme, s] + right[viseme, right viseme, e]
 *
 * base backs off from (phoneme, cell) to the phoneme, then to its viseme, then to the
 * mean, each level a mean shrunk towards its parent with the weight of
 * TH_TRAJECTORY_SHRINK units; the context terms are mean residuals, shrunk towards
 * the same term over all current visemes and that towards 0. Means regress towards
 * the overall mean, so the prediction is then scaled by the inverse of its spread over
 * the units (variance compensation, as the "global variance" of HMM synthesis): it
 * moves as far as the speaker does. It is not smoothed over frames. Both measured on
 * GRID (docs/unit-selection.md): without the scaling, and more so with a (1 2 1) / 4
 * smoothing, the guided search chose motion a quarter smoother than the recordings'.
 *
 * A frame's prediction reads the targets of frames i-REACH .. i+REACH only (SIL
 * beyond the utterance), the same for the batch and the incremental search.
 * A unit's position and context come from its recorded context (ThUnit.context),
 * the same way.
 */
#pragma once

#include <glib.h>

#include "th-units.h"

G_BEGIN_DECLS

#define TH_TRAJECTORY_MAX_PARAMS 8
/* frames each side a prediction reads: the position and context */
#define TH_TRAJECTORY_REACH 2
#define TH_TRAJECTORY_WINDOW (2 * TH_TRAJECTORY_REACH + 1)
#define TH_TRAJECTORY_SHRINK 4.0

/* ThTrajectory is declared in th-units.h (a table carries its predictor). */

/* Learns the predictor from TABLE's units (finished) and their visual parameters
 * PARAMS (th_unit_table_size x N_PARAMS, row-major, finite). The model keeps its
 * own copy of the normalised parameters, not TABLE. */
ThTrajectory *th_trajectory_new (const ThUnitTable *table, guint n_params, const float *params,
                                 GError **error);
ThTrajectory *th_trajectory_ref (ThTrajectory *traj);
void th_trajectory_unref (ThTrajectory *traj);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThTrajectory, th_trajectory_unref)

guint th_trajectory_n_params (const ThTrajectory *traj);
guint th_trajectory_n_units (const ThTrajectory *traj);
/* Unit U's normalised parameters (n_params floats). */
const float *th_trajectory_unit (const ThTrajectory *traj, guint u);

/* The prediction (normalised, n_params floats) of the frame in the middle of WINDOW:
 * the target phonemes of frames i-REACH .. i+REACH (TH_TRAJECTORY_WINDOW values). */
void th_trajectory_predict_window (const ThTrajectory *traj, const guint8 *window, float *out);
/* Predictions of all N_FRAMES frames of TARGETS (n_frames x n_params). */
void th_trajectory_predict (const ThTrajectory *traj, const guint8 *targets, guint n_frames,
                            float *out);
/* The variance compensation of parameter K (>= 1 in practice). */
float th_trajectory_variance_gain (const ThTrajectory *traj, guint k);
/* Normalised values back to the parameters' own units, N rows in place. */
void th_trajectory_denormalize (const ThTrajectory *traj, float *values, guint n);

/* The distance of unit U to a prediction: sqrt (mean over parameters of the squared
 * difference), 0 for a perfect match, about 1 for a typical unit against the mean. */
static inline float
th_trajectory_distance_to (const float *unit, const float *predicted, guint n_params)
{
  float d2 = 0.f;
  for (guint k = 0; k < n_params; k++) {
    float e = unit[k] - predicted[k];
    d2 += e * e;
  }
  return __builtin_sqrtf (d2 / n_params);
}

float th_trajectory_distance (const ThTrajectory *traj, const float *predicted, guint u);

G_END_DECLS
