/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units-open.h: a speaker database by name, for elements and tools: the one
 * parser of database names.
 *
 * "random:UNITS[:SEED]" is a random speech-like database (th-units-random.h,
 * th_db_writer_new_random), for fake-source pipelines and tests; any other name is
 * a speaker database file. */
#pragma once

#include "th-db.h"
#include "th-units.h"

G_BEGIN_DECLS

#define TH_DB_NAME_MIN_RANDOM_UNITS 100
#define TH_DB_NAME_MAX_RANDOM_UNITS 10000000
/* A random database with mouth images and backgrounds (th_db_open_name) is held in
 * memory: about 4.7 kB a unit, so fewer units than a bare unit table may have. */
#define TH_DB_NAME_MAX_RANDOM_DB_UNITS 100000

typedef struct {
  gboolean random;   /* "random:UNITS[:SEED]" */
  guint n_units;     /* random only */
  guint32 seed;      /* random only; 1 when not given */
} ThDbName;

/* Parses NAME: TH_UNITS_ERROR_OPEN for an empty name or a malformed random one. */
gboolean th_db_name_parse (const char *name, ThDbName *parsed, GError **error);

/* The database NAME: a file mapped, or a random database built in memory
 * (th_db_open_bytes; every unit selectable, the units those of
 * th_unit_table_new_random). Errors: TH_UNITS_ERROR_OPEN naming the database. */
ThDb *th_db_open_name (const char *name, GError **error);

/* The unit table of NAME: a file's units, or th_unit_table_new_random's (no
 * images are drawn, so up to TH_DB_NAME_MAX_RANDOM_UNITS). */
ThUnitTable *th_unit_table_open (const char *name, GError **error);

G_END_DECLS
