/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-classifier.h: a simple classifier for the machine Turing test: L2-regularised
 * logistic regression on standardised features, cross-validated by group.
 *
 * The question it answers: can the within-clip cues of th-realism.h tell a
 * synthesized clip from a real one? Each clip is a row of D features and a label
 * (1 = synthesized). Clips of the same sentence share a group and are always held
 * out together, so the classifier never learns the sentence. The share of
 * synthesized clips it calls synthesized, out of fold, is the correct
 * identification rate CIR of the paper's Turing test (its viewers: 58%); 50% is
 * chance.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct {
  guint n_synth, synth_called_synth; /* CIR = synth_called_synth / n_synth */
  guint n_real, real_called_real;
  double cir;                        /* share of the synthesized clips found out */
  double cir_lo, cir_hi;             /* its 95% Wilson interval */
  double accuracy;                   /* over all clips */
} ThClassifierResult;

/* Fits on the N rows of X (N x D, row-major) with LABELS (0/1), WEIGHTS (one per
 * dimension, D + 1 values with the bias last) out. LAMBDA: the L2 penalty on the
 * standardised features (not on the bias). Rows with a non-finite feature are
 * skipped. MEAN/SD (D values each) receive the standardisation. */
void th_logreg_fit (const double *x, const guint8 *labels, guint n, guint d, double lambda,
                    double *weights, double *mean, double *sd);
/* P(label 1) of one row. */
double th_logreg_predict (const double *row, guint d, const double *weights, const double *mean,
                          const double *sd);

/* Leave-K-groups-out cross-validation: the groups are split into FOLDS folds (by
 * group index modulo FOLDS); each fold is predicted by a model fitted on the
 * others. PREDICTIONS (may be NULL): N out-of-fold probabilities. */
void th_logreg_cross_validate (const double *x, const guint8 *labels, const guint *groups, guint n,
                               guint d, double lambda, guint folds, double *predictions,
                               ThClassifierResult *result);

/* The 95% Wilson score interval of K successes in N. */
void th_wilson_interval (guint k, guint n, double *lo, double *hi);

G_END_DECLS
