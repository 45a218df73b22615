/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* fuzz-db.c: the database opener (th_db_open_bytes) and its accessors on arbitrary
 * bytes. Each input is opened as it is, and again with its checksums made right, so
 * that mutations get past the CRCs into the checks of the structure behind them. */
#include <stdlib.h>
#include <string.h>

#include "th-db-private.h"
#include "th-fuzz.h"

/* Recomputes the CRCs of the sections that lie inside the data, then of the table and
 * the header (what a writer with a bug, rather than a disk error, would produce). */
static void
fix_crcs (guint8 *d, gsize size)
{
  guint64 n_sections, table_size;

  if (size < TH_DB_HEADER_SIZE)
    return;
  n_sections = th_db_get_u32 (d + TH_DB_H_N_SECTIONS);
  table_size = n_sections * TH_DB_SECTION_ENTRY_SIZE;
  if (n_sections <= 64 && TH_DB_HEADER_SIZE + table_size <= size) {
    for (guint64 i = 0; i < n_sections; i++) {
      guint8 *e = d + TH_DB_HEADER_SIZE + i * TH_DB_SECTION_ENTRY_SIZE;
      guint64 off = th_db_get_u64 (e + TH_DB_S_OFFSET), len = th_db_get_u64 (e + TH_DB_S_SIZE);
      if (off <= size && len <= size - off)
        th_db_put_u32 (e + TH_DB_S_CRC, th_db_crc32 (0, d + off, len));
    }
    th_db_put_u32 (d + TH_DB_H_TABLE_CRC, th_db_crc32 (0, d + TH_DB_HEADER_SIZE, table_size));
  }
  th_db_put_u32 (d + TH_DB_H_HEADER_CRC, th_db_crc32 (0, d, TH_DB_H_HEADER_CRC));
}

/* What the elements and tools read of an open database. */
static void
exercise (ThDb *db)
{
  g_autoptr (GError) error = NULL;
  guint n = th_db_n_units (db), w, h, dim = th_db_dim (db);
  g_autofree float *features = g_new (float, MAX (dim, 1));
  g_autofree guint8 *rgb = NULL;
  ThCostParams params;
  float geometry[TH_DB_N_GEOMETRY];

  th_db_mouth_size (db, &w, &h);
  rgb = g_malloc ((gsize) MAX (w, 1) * MAX (h, 1) * 3);
  for (guint u = 0; u < n && u < 8; u++) {
    ThDbUnit unit;
    th_db_get_unit (db, u, &unit);
    th_db_unit_features (db, u, features);
    th_db_unit_geometry (db, u, geometry);
    if (!th_db_mouth_image (db, u, rgb, &error) && (error == NULL || !error->message[0]))
      abort ();
    g_clear_error (&error);
  }
  for (guint s = 0; s < th_db_n_sequences (db) && s < 8; s++) {
    guint first, count;
    if (th_db_sequence_name (db, s) == NULL)
      abort ();
    th_db_sequence_units (db, s, &first, &count);
  }
  th_db_background_size (db, &w, &h);
  if (th_db_n_background_frames (db) > 0) {
    g_autofree guint8 *bg = g_malloc ((gsize) MAX (w, 1) * MAX (h, 1) * 3);
    float placement[6];
    if (!th_db_background_frame (db, 0, bg, placement, &error))
      g_clear_error (&error);
  }
  th_db_get_weights (db, &params);
  if (!th_db_verify (db, &error))
    g_clear_error (&error);
}

static void
open_one (const guint8 *data, size_t size)
{
  g_autoptr (GBytes) bytes = g_bytes_new (data, size);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = th_db_open_bytes (bytes, &error);

  if (db == NULL) {
    if (error == NULL || error->message[0] == '\0')
      abort (); /* a refusal says why */
    return;
  }
  exercise (db);
}

int
LLVMFuzzerTestOneInput (const guint8 *data, size_t size)
{
  g_autofree guint8 *fixed = g_memdup2 (data, size);

  th_fuzz_init ();
  open_one (data, size);
  fix_crcs (fixed, size);
  if (size < TH_DB_HEADER_SIZE || memcmp (fixed, data, size) != 0)
    open_one (fixed, size);
  return 0;
}
