/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-build-private.h: what the files of the analysis run share
 * (th-analysis-build.c, -reference.c, -clips.c, -features.c, -write.c). */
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
};

G_END_DECLS
