/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-coarticulation.h: articulator trajectories from timed phonemes by the
 * dominance model of Cohen and Massaro (1993).
 *
 * Every phoneme segment has a target value per articulator and a dominance over
 * time D(t) = alpha * exp (-theta * tau^c), tau = time outside the segment's
 * core. An articulator's value at t is the dominance-weighted mean of the targets
 * of all segments, so a phoneme's shape depends on its neighbours: a bilabial
 * (strong lip dominance) closes the lips whatever surrounds it, while /s/ (weak
 * rounding dominance) takes the rounding of the vowel that follows.
 */
#pragma once

#include <glib.h>

#include "th-timing.h"

G_BEGIN_DECLS

/* Articulators, each in [0, 1]. */
typedef enum {
  TH_ART_JAW = 0,     /* jaw opening (rotation) */
  TH_ART_LIP_OPEN,    /* vertical gap between the lips */
  TH_ART_WIDTH,       /* lip corners spread apart */
  TH_ART_ROUND,       /* rounding and protrusion */
  TH_ART_UPPER_LIP,   /* upper lip raised off the teeth */
  TH_ART_TONGUE,      /* tongue tip up at the teeth / ridge (l t d n th dh) */
  TH_ART_LABIODENTAL, /* lower lip tucked under the upper teeth (f v) */
  TH_ART_CLOSURE,     /* lips pressed together (p b m) */
  TH_N_ARTICULATORS
} ThArticulator;

typedef struct {
  float v[TH_N_ARTICULATORS];
} ThArticulators;

/* Dominance function parameters of one phoneme and articulator. */
typedef struct {
  float alpha;         /* strength */
  float theta_before;  /* 1/s, fall-off before the segment (anticipation) */
  float theta_after;   /* 1/s, fall-off after it (carry-over) */
  float c;             /* exponent of the fall-off */
} ThDominance;

const char *th_articulator_name (ThArticulator a);

/* The target of phoneme PH. */
const ThArticulators *th_coart_target (ThPhoneme ph);
/* The dominance of phoneme PH on articulator A. */
const ThDominance *th_coart_dominance (ThPhoneme ph, ThArticulator a);

/* The articulators at time T (ns) of TIMING's phonemes. Before, after and between
 * segments the mouth is at rest (silence). */
void th_coarticulate_at (const ThTiming *timing, gint64 t, ThArticulators *out);

/* The articulators of each of N_FRAMES frames of the grid FPS_N/FPS_D, taken at
 * the middle of the frame's interval, where a camera whose exposure spans the
 * frame sees them on average. (Taken at the frame start, a rendered mouth would
 * lag its sound by half a frame: a frame is shown over its whole interval.)
 * Returns N_FRAMES values (g_free). */
ThArticulators *th_coarticulate_frames (const ThTiming *timing, int fps_n, int fps_d,
                                        guint64 n_frames);

/* The time (ns) at which th_coarticulate_frames takes frame FRAME: its middle. */
gint64 th_coarticulate_frame_time (guint64 frame, int fps_n, int fps_d);

G_END_DECLS
