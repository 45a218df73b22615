/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units-random.h: random but speech-like unit tables, for tests and benchmarks. */
#pragma once

#include "th-units.h"

G_BEGIN_DECLS

/* N_UNITS units in sequences of about 75 frames (3 s at 25 fps). Phonemes come in
 * runs of 2-6 frames; the features (groups of 16, 4 and 4 dimensions: texture,
 * geometry, teeth) are a per-viseme mean plus a smooth per-sequence drift and a
 * little noise, so consecutive frames look alike as in a recording. The same
 * SEED gives the same table. Phonemes follow a fixed toy phonotactics (each
 * phoneme has five possible successors) shared with th_random_targets. The table
 * carries a trajectory predictor (th-trajectory.h) of feature dimensions 16, 17
 * (geometry) and 0, 1, 2 (texture). */
ThUnitTable *th_unit_table_new_random (guint n_units, guint32 seed);

/* N_FRAMES target phonemes in runs of 2-6 frames with short pauses. Free with g_free. */
guint8 *th_random_targets (guint n_frames, guint32 seed);

G_END_DECLS
