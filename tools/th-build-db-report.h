/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-build-db-report.h: th-build-db's summary on stdout, read by people and by
 * tests/tools/test-build-db.c (keep its lines stable). */
#pragma once

#include "th-analysis-build.h"

G_BEGIN_DECLS

typedef struct {
  const char *output;     /* the database written, NULL: not written */
  double size_bytes;      /* its size */
  double load_ms;         /* how long it took to open */
  guint jobs;
  double analysis_s, pca_s, write_s, wall_s;
} ThBuildDbFigures;

/* Clips, units, background, lips and closures, the mouth scale, PCA and k_d, the
 * database, the times and, for the synthetic speaker, the truth measures. */
void th_build_db_report (const ThAnalysisBuild *b, const ThBuildDbFigures *f);

G_END_DECLS
