/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-build-private.h: what the files of the analysis run share
 * (th-analysis-build.c, -reference.c, -clips.c, -background.c, -features.c, -write.c). */
#pragma once

#include "th-analysis-build.h"

G_BEGIN_DECLS

struct _ThAnalysisBuildPrivate {
  ThAnalysisMedia media;
  gpointer media_data;
  ThAlignOptions align;
  ThRect lm_face;            /* the landmark face box in the reference frame */
  float lip_thickness;       /* its closed lips' outer height, pixels */

  /* the run over clips */
  GMutex lock;               /* protects rest (in the public part) and the counts */
  GCond done_cond;
  gint next;                 /* atomic: the next clip to analyse */
  guint n_done, frames_done;
  GArray *rest_candidates;   /* ThAnalysisRestCandidate, as the clips offer them */
};

/* A clip's silent, closed run: a candidate for the background track. */
typedef struct {
  guint clip, first, n;
  float detail;              /* th_analysis_skin_detail's median over it (when compared) */
} ThAnalysisRestCandidate;

/* From a worker thread (takes the lock). */
void th_analysis_offer_rest_run (ThAnalysisBuild *b, guint clip, guint first, guint n);

G_END_DECLS
