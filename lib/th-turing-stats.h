/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-turing-stats.h: the table of the web Turing test (the seed paper's Table 1) from
 * the stored answers.
 *
 * Per class (synthetic, real): clips shown, judged real, correctly identified, the
 * correct identifying rate CIR = correct / shown (eq. 10) with its 95% Wilson
 * interval, and over viewers the mean and standard deviation of the number each
 * viewer identified correctly (the paper's x and s). CIR 50% for the synthetic
 * class means viewers cannot tell the animation from the recording. Per viewer: the
 * same counts of that viewer's answers.
 */
#pragma once

#include "th-turing-store.h"

G_BEGIN_DECLS

typedef struct {
  guint shown;
  guint judged_real;
  guint correct;
  double cir;            /* correct / shown; NAN when none was shown */
  double cir_lo, cir_hi; /* its 95% Wilson interval (0..1 when none was shown) */
  double mean_correct;   /* over viewers who saw this class; NAN without viewers */
  double sd_correct;     /* sample standard deviation; NAN for fewer than 2 viewers */
  guint viewers;         /* viewers who saw at least one clip of this class */
} ThTuringClassStats;

typedef struct {
  char *session;
  guint shown[2];       /* indexed by ThTuringClass */
  guint judged_real[2];
  guint correct[2];
  gint64 first_us, last_us; /* times of the viewer's first and last answer */
} ThTuringViewer;

typedef struct {
  ThTuringClassStats cls[2]; /* indexed by ThTuringClass */
  guint n_answers;
  GPtrArray *viewers;        /* ThTuringViewer, in the order of their first answer */
} ThTuringStats;

/* The statistics of the N ANSWERS (e.g. th_turing_store_list's array). */
ThTuringStats *th_turing_stats_compute (ThTuringAnswer *const *answers, guint n);
void th_turing_stats_free (ThTuringStats *stats);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThTuringStats, th_turing_stats_free)

G_END_DECLS
