/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-private.h: what the database reader, writer and store share (lib/ only). */
#pragma once

#include <stdio.h>

#include "th-db.h"
#include "th-db-format.h"

G_BEGIN_DECLS

typedef struct {
  gboolean present;
  guint64 offset, size;
  guint32 crc;
  const guint8 *data;
} ThDbSection;

typedef struct {
  const char *name;
  guint32 flags;
  guint32 n_frames;
  guint32 first_unit;
  guint32 n_units;
} ThDbSequence;

/* An open database: th-db.c validates and fills it, th-db-access.c reads it. */
struct _ThDb {
  gint ref_count;
  GBytes *bytes;
  const guint8 *data;
  gsize size;

  guint version;
  guint n_units, n_sequences, n_background, n_phonemes, n_visemes, dim, n_groups, n_tracks;
  guint group_sizes[TH_DB_MAX_GROUPS];
  guint fps_n, fps_d, mouth_w, mouth_h, bg_w, bg_h;
  ThDbSection sec[TH_DB_N_SECTION_TYPES];

  guint n_selectable;
  ThDbSequence *sequences;
  const char **phoneme_names;             /* the file's */
  guint8 phoneme_map[TH_DB_MAX_PHONEMES]; /* file phoneme -> ThPhoneme */
  const char **track_names;
  gint geometry_track[TH_DB_N_GEOMETRY];
  float k[TH_DB_MAX_GROUPS];
  ThCostParams params;
  gboolean params_present;

  ThUnitTable *table; /* built once by th_db_unit_table */
};

extern const char *const th_db_section_names[TH_DB_N_SECTION_TYPES];

/* The mapped bytes of an open database and one section's place in them. */
const guint8 *th_db_data (const ThDb *db, gsize *size);
void th_db_section_range (const ThDb *db, ThDbSectionType type, guint64 *offset, guint64 *size);

/* The TH_DB_COST_SIZE bytes of the cost-parameter section; PARAMS NULL: absent. */
void th_db_encode_cost_params (guint8 *out, const ThCostParams *params);
/* The TH_DB_TRAJ_SIZE bytes of the trajectory-weight section; PARAMS NULL: absent. */
void th_db_encode_trajectory (guint8 *out, const ThCostParams *params);
/* Checks stored weights: th_cost_params_validate, and k for N_GROUPS groups. */
gboolean th_db_check_cost_params (const ThCostParams *params, guint n_groups, GError **error);

/* Writing a file atomically: a temporary file next to PATH, renamed over it. */
typedef struct _ThDbOut ThDbOut;
ThDbOut *th_db_out_open (const char *path, GError **error);
/* Write errors are kept and reported by th_db_out_commit. */
void th_db_out_write (ThDbOut *out, const void *data, gsize len);
void th_db_out_zeros (ThDbOut *out, gsize len);
gboolean th_db_out_commit (ThDbOut *out, GError **error);
void th_db_out_abort (ThDbOut *out);
/* The same into memory; th_db_out_steal_bytes ends it with what was written. */
ThDbOut *th_db_out_new_memory (void);
GBytes *th_db_out_steal_bytes (ThDbOut *out);

G_END_DECLS
