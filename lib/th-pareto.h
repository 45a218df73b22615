/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-pareto.h: Pareto optimization of the unit-selection weights (paper section 3,
 * Fig. 4): non-dominated sorting, the hypervolume indicator, the generation
 * operator, the stopping rule and the choice rule, plus a resumable state.
 *
 * Objectives (ThParetoPoint.obj, as measured): TC_avg (minimised), VC_avg
 * (minimised), SL_avg (maximised), similarity (maximised). The generic functions
 * work on "minimisation form" vectors: th_pareto_min_form gives (TC, VC, -SL, -sim).
 *
 * Weights. The path cost (6) is wtc C1 + wcc wccf C2 + wcc wccg C3: the path depends
 * only on the three products, and not at all on scaling them together (candidates
 * are chosen by TC alone, continuations by rank, and the Viterbi step's pruning is
 * exact). The fifth weight, wtraj (the trajectory term of the target cost, which
 * then ranks candidates by wtc TC + wtraj TJ), scales the same way. So the five
 * weights have three degrees of freedom. Every combination is kept in canonical
 * form: wtc = TH_COST_DEFAULT_WTC (10), wcc = 1, and
 *   wccf' = 10 wcc wccf / wtc,  wccg' = 10 wcc wccg / wtc,  wtraj' = 10 wtraj / wtc,
 * which picks the same path (the defaults are (10, 1, 1, 1, 0) themselves).
 *
 * Generation 0 (the paper's grid): ten settings for each of the four weights,
 * multiples of the defaults log-spaced over [1/grid_span, grid_span] (10^4
 * combinations), canonicalised and deduplicated (two combinations are the same when
 * their ln wccf' and ln wccg' agree within 1e-6): 442 distinct ones for ten settings,
 * plus the defaults; each with every one of `traj_settings` trajectory weights:
 * wtraj' = 0, and for traj_settings >= 2 multiples of TH_COST_TRAJECTORY_SCALE
 * log-spaced over [1/grid_span, grid_span] (the scale itself for two settings).
 *
 * Generation g >= 1 (the operator): `children` new combinations bred from the current
 * front (the non-dominated set of everything evaluated so far), in the space
 * x = (ln wccf', ln wccg', ln (1 + wtraj' / TH_COST_TRAJECTORY_SCALE)): with
 * probability `crossover` a blend of two distinct
 * random front members (per coordinate x = x1 + u (x2 - x1), u uniform in
 * [-0.25, 1.25], BLX-0.25), otherwise a copy of one random front member; then a
 * Gaussian mutation of every coordinate with sigma_g = sigma * 0.8^(g-1) (at least
 * 0.05), clamped to |x| <= ln (grid_span^3 * 4), and the third to x >= 0 (wtraj' >= 0:
 * off stays reachable; with traj_settings = 1 it stays 0, the paper's four weights
 * alone). A child within 0.01 (in every coordinate) of
 * an evaluated combination or of a sibling is redrawn (up to 50 times, then dropped).
 * The random numbers come from a GRand seeded with (seed, g): deterministic, and a
 * resumed run breeds exactly what the uninterrupted one does.
 *
 * Stability (the stopping rule): after each generation g the hypervolume HV_g of the
 * front, in objectives normalised by generation 0's range (each minimisation-form
 * objective mapped to (x - min_0) / (max_0 - min_0), reference point 1.1 in every
 * coordinate; points beyond it add nothing). HV never decreases. The front is
 * stable at generation g >= G when HV_g <= HV_{g-G} (1 + tolerance): it gained less
 * than `tolerance` (relative) over the last G generations. Training stops when the
 * front is stable or after max_generations generations (generation 0 included).
 *
 * Choice: the front member with the highest similarity; among those within
 * `choice_tolerance` of it (practically equal), the one with the lowest TC_avg
 * (better lip sync), then the lowest index.
 *
 * Motion guard (trajectory-guided selection is kept only where it makes the motion
 * more like the speaker's): a point may carry how far its motion is from the
 * recordings' (ThParetoPoint.motion: |ln (jerk / real jerk)| and |ln (jump rate / real
 * jump rate)|, th-eval.h; NaN when not measured). When point 0 (the defaults, the
 * paper's cost) has them, only points whose two distances are each at most point 0's
 * may be chosen: front members if any pass, else any point that passes (point 0 does).
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_PARETO_N_OBJ 4
#define TH_PARETO_N_WEIGHTS 5  /* wtc, wcc, wccf, wccg, wtraj */

typedef enum {
  TH_PARETO_TC = 0,
  TH_PARETO_VC,
  TH_PARETO_SL,
  TH_PARETO_SIM,
} ThParetoObjective;

#define TH_PARETO_ERROR (th_pareto_error_quark ())
GQuark th_pareto_error_quark (void);

typedef enum {
  TH_PARETO_ERROR_STATE,    /* a state file that cannot be read or parsed */
  TH_PARETO_ERROR_MISMATCH, /* a state of another database, sentence set or options */
  TH_PARETO_ERROR_INVALID,  /* bad options or results */
} ThParetoError;

/* ---- generic (minimisation of all M objectives, row-major N x M) --------- */

/* A dominates B: no worse in every objective, better in at least one. */
gboolean th_pareto_dominates (const double *a, const double *b, guint m);
/* Non-dominated sorting (Deb's fast sort): RANK[i] = 0 for the front, 1 for the
 * front of the rest, ... Returns the number of fronts. */
guint th_pareto_rank (const double *points, guint n, guint m, guint *rank);
/* The indices of the non-dominated points, ascending, into INDICES (room for N);
 * returns how many. */
guint th_pareto_nondominated (const double *points, guint n, guint m, guint *indices);
/* The volume dominated by the points and bounded by REF (M <= 8; exact, by slicing
 * down to a 2-D sweep: O(N^(M-1) log N)). Points not strictly below REF in every
 * objective add nothing. */
double th_pareto_hypervolume (const double *points, guint n, guint m, const double *ref);

/* (TC, VC, -SL, -sim). */
void th_pareto_min_form (const double obj[TH_PARETO_N_OBJ], double out[TH_PARETO_N_OBJ]);

/* ---- the optimizer ------------------------------------------------------- */

typedef struct {
  double w[TH_PARETO_N_WEIGHTS];  /* wtc, wcc, wccf, wccg, wtraj, canonical */
  double obj[TH_PARETO_N_OBJ];    /* TC_avg, VC_avg, SL_avg, similarity */
  double motion[2];               /* |ln| jerk and jump-rate ratios to the recordings'; NaN */
  guint generation;
} ThParetoPoint;

typedef struct {
  guint32 seed;               /* 1 */
  guint grid_settings;        /* settings per weight in generation 0: 10 */
  double grid_span;           /* settings from 1/span to span times the default: 4 */
  guint traj_settings;        /* trajectory weights in generation 0 (0 included): 2; 1 = off */
  guint children;             /* new combinations per generation: 32 */
  double sigma;               /* mutation in ln units: 0.5 */
  double crossover;           /* probability of a blend: 0.5 */
  guint stable_generations;   /* G: 3 */
  double tolerance;           /* relative HV gain over G generations: 0.002 */
  guint max_generations;      /* 25 */
  double choice_tolerance;    /* 0.002 */
} ThParetoOptions;

void th_pareto_options_init (ThParetoOptions *options);

typedef struct _ThPareto ThPareto;

ThPareto *th_pareto_new (const ThParetoOptions *options, GError **error);
void th_pareto_free (ThPareto *pareto);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThPareto, th_pareto_free)

const ThParetoOptions *th_pareto_options (const ThPareto *pareto);
/* Raises (or lowers) max_generations, e.g. to continue a resumed run further. */
void th_pareto_set_max_generations (ThPareto *pareto, guint max_generations);

/* Canonical form of a weight combination (see above), in place. */
void th_pareto_canonical (double w[TH_PARETO_N_WEIGHTS]);

/* Generations completed (0 before the first). */
guint th_pareto_generation (const ThPareto *pareto);
/* TRUE once stable or at max_generations. */
gboolean th_pareto_done (const ThPareto *pareto);
gboolean th_pareto_stable (const ThPareto *pareto);
/* HV after generation G (< th_pareto_generation). */
double th_pareto_hypervolume_at (const ThPareto *pareto, guint g);

/* The combinations of the next generation (N x TH_PARETO_N_WEIGHTS canonical weights;
 * g_free), 0 when done or nothing new could be bred. */
double *th_pareto_propose (ThPareto *pareto, guint *n);
/* Completes the generation: W (N x TH_PARETO_N_WEIGHTS, as proposed) with their
 * objectives OBJ (N x 4, all finite). */
gboolean th_pareto_complete (ThPareto *pareto, const double *w, const double *obj, guint n,
                             GError **error);

/* The motion distances of point I (see the guard above); kept in the state. */
void th_pareto_set_motion (ThPareto *pareto, guint i, const double motion[2]);

guint th_pareto_n_points (const ThPareto *pareto);
const ThParetoPoint *th_pareto_point (const ThPareto *pareto, guint i);
/* The current front: indices of points, ascending (g_free); N gets the count. */
guint *th_pareto_front (const ThPareto *pareto, guint *n);
/* The chosen front member (index of a point), -1 with no points. */
gint th_pareto_choose (const ThPareto *pareto);

/* State: options, CONTEXT (what the points were measured on: database, sentences,
 * base parameters; the caller's string), every point, and the HV history, as JSON,
 * written atomically (temporary file + rename). Loading checks that CONTEXT and the
 * options (except max_generations, taken from OPTIONS) are the ones given. */
gboolean th_pareto_save (const ThPareto *pareto, const char *context, const char *path,
                         GError **error);
ThPareto *th_pareto_load (const char *path, const ThParetoOptions *options, const char *context,
                          GError **error);

G_END_DECLS
