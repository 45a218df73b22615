/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units.h: the abstract unit table that unit selection searches.
 *
 * A unit is one recorded video frame of the speaker database: which sequence
 * (sentence) and frame it is, the phoneme recorded there, its viseme, and its
 * visual feature vector. Feature dimensions are grouped (texture parameters,
 * geometry, teeth, ...): the visual cost weights each group with its k_d.
 *
 * Units are added in recording order; th_unit_table_finish() then derives each
 * unit's phonetic context (the phonemes of the neighbouring recorded frames) and
 * the per-viseme candidate lists.
 */
#pragma once

#include <glib.h>

#include "th-phoneme.h"

G_BEGIN_DECLS

/* Largest phoneme context n (frames each side) the table keeps. */
#define TH_MAX_CONTEXT 8
#define TH_CONTEXT_LEN (2 * TH_MAX_CONTEXT + 1)
#define TH_MAX_FEATURE_GROUPS 16

typedef struct {
  guint32 sequence;  /* recorded sentence */
  guint32 frame;     /* frame number within the sequence */
  guint8 phoneme;    /* ThPhoneme recorded at this frame */
  guint8 viseme;     /* ThViseme of that phoneme */
  /* phonemes of frames frame-TH_MAX_CONTEXT .. frame+TH_MAX_CONTEXT of the same
   * sequence; SIL beyond the sequence's ends */
  guint8 context[TH_CONTEXT_LEN];
} ThUnit;

typedef struct _ThUnitTable ThUnitTable;

#define TH_UNITS_ERROR (th_units_error_quark ())
GQuark th_units_error_quark (void);

typedef enum {
  TH_UNITS_ERROR_INVALID,  /* out of order, bad phoneme, bad dimensions */
  TH_UNITS_ERROR_EMPTY,    /* no units to search */
  TH_UNITS_ERROR_OPEN,     /* a database that cannot be opened */
} ThUnitsError;

/* GROUP_SIZES[g] dimensions in group g; their sum is the feature dimension D. */
ThUnitTable *th_unit_table_new (guint n_groups, const guint *group_sizes);
ThUnitTable *th_unit_table_ref (ThUnitTable *table);
void th_unit_table_unref (ThUnitTable *table);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThUnitTable, th_unit_table_unref)

/* Appends a unit; FEATURES has D floats. Units must come in (sequence, frame)
 * order, frames strictly increasing within a sequence. */
gboolean th_unit_table_add (ThUnitTable *table, guint32 sequence, guint32 frame,
                            ThPhoneme phoneme, const float *features, GError **error);
/* Derives contexts and candidate lists; no more units may be added after it. */
gboolean th_unit_table_finish (ThUnitTable *table, GError **error);

guint th_unit_table_size (const ThUnitTable *table);
guint th_unit_table_dim (const ThUnitTable *table);
guint th_unit_table_n_groups (const ThUnitTable *table);
/* First dimension and size of group G. */
guint th_unit_table_group_offset (const ThUnitTable *table, guint g);
guint th_unit_table_group_size (const ThUnitTable *table, guint g);

const ThUnit *th_unit_table_unit (const ThUnitTable *table, guint u);
const float *th_unit_table_features (const ThUnitTable *table, guint u);
/* All units of viseme VIS (valid after finish). */
const guint32 *th_unit_table_viseme_units (const ThUnitTable *table, ThViseme vis,
                                           guint *n_units);
/* The unit recorded right after U in the same sequence, or -1. */
gint64 th_unit_table_successor (const ThUnitTable *table, guint u);
/* What the visual cost of a join from U to another unit compares that unit with:
 * the features of U's successor, where the recording goes on, else U's own. A
 * join that goes on as the recorded mouth moved costs nothing; one that stops
 * or reverses the motion costs what it leaves out. */
const float *th_unit_table_join_features (const ThUnitTable *table, guint u);

/* Per-group feature weights k_d, derived from the table when not given:
 * k_g = B_g / W_g / sqrt(dim_g) normalised to sum 1, where B_g is the variance of
 * the per-viseme means of group g (between visemes) and W_g the mean variance
 * within visemes: a group that separates visemes well gets a large weight.
 * Writes n_groups values into K. */
void th_unit_table_discrimination_weights (const ThUnitTable *table, float *k);

/* The predictor of trajectory-guided selection (th-trajectory.h), learned from this
 * table: set once after finish (the table takes a reference), NULL until then. The
 * trajectory term of the target cost needs it. */
typedef struct _ThTrajectory ThTrajectory;
void th_unit_table_set_trajectory (ThUnitTable *table, ThTrajectory *trajectory);
const ThTrajectory *th_unit_table_trajectory (const ThUnitTable *table);

/* What a unit's mouth shows, for the frames that must show it (th-candidates.h):
 * where a frame's whole target window (frames i-n .. i+n) is silence, the search's
 * candidates are the units AT_REST only; where its target is /p b m/, the CLOSED
 * ones among its candidates (all of them if none is). */
#define TH_UNIT_AT_REST 1u
#define TH_UNIT_CLOSED 2u
/* FLAGS: a byte per unit (copied); set once after finish. A table without them
 * (NULL, the default, or no flag set) selects every phoneme alike. */
void th_unit_table_set_mouth_flags (ThUnitTable *table, const guint8 *flags);
/* The flags, or NULL. */
const guint8 *th_unit_table_mouth_flags (const ThUnitTable *table);

G_END_DECLS
