/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing-results.h: /turing/results, the Turing test's table as HTML and
 * JSON (docs/turing.md has the JSON's members). */
#pragma once

#include "th-serve-turing-manifest.h"
#include "th-turing-stats.h"

G_BEGIN_DECLS

/* The table, the per-viewer counts and every answer (ANSWERS: ThTuringAnswer). */
char *th_serve_turing_results_json (const ThTuringStats *stats, GPtrArray *answers,
                                    const ThTuringManifest *manifest);
/* The same table as a page; TOKEN makes the link to the JSON. */
char *th_serve_turing_results_html (const ThTuringStats *stats, const ThTuringManifest *manifest,
                                    const char *token);

G_END_DECLS
