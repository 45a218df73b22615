/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-store.c: replacing the unit-selection weights of a database file. */
#include "th-db-private.h"

/* A section's new bytes in the copy. */
typedef struct {
  guint64 offset, size;
  const guint8 *bytes;
} Replacement;

gboolean
th_db_store_weights (const char *path, const ThCostParams *params, GError **error)
{
  g_autoptr (ThDb) db = NULL;
  g_autoptr (GError) local = NULL;
  guint8 header[TH_DB_HEADER_SIZE], cost[TH_DB_COST_SIZE], traj[TH_DB_TRAJ_SIZE];
  g_autofree guint8 *table = NULL;
  const guint8 *data;
  guint64 table_size, extra, at, new_traj_offset = 0, file_size;
  Replacement rep[2];
  guint n_sections, n_rep = 0;
  gboolean have_traj;
  gsize size;
  ThDbOut *out;

  g_return_val_if_fail (path != NULL && params != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  db = th_db_open (path, error);
  if (db == NULL)
    return FALSE;
  if (!th_db_check_cost_params (params, th_db_n_groups (db), &local)) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID, "%s", local->message);
    return FALSE;
  }
  th_db_encode_cost_params (cost, params);
  th_db_encode_trajectory (traj, params);

  /* The same file with the two sections' bytes, their CRCs and the two header CRCs
   * new. A file written before the trajectory section gains it: one more table
   * entry (every section moves 32 bytes on, still 8-aligned) and the section last. */
  data = th_db_data (db, &size);
  have_traj = db->sec[TH_DB_SEC_TRAJECTORY].present;
  extra = have_traj ? 0 : TH_DB_SECTION_ENTRY_SIZE;
  memcpy (header, data, TH_DB_HEADER_SIZE);
  n_sections = th_db_get_u32 (header + TH_DB_H_N_SECTIONS);
  table_size = (guint64) n_sections * TH_DB_SECTION_ENTRY_SIZE;
  table = g_malloc0 (table_size + extra);
  memcpy (table, data + TH_DB_HEADER_SIZE, table_size);
  for (guint i = 0; i < n_sections; i++) {
    guint8 *e = table + i * TH_DB_SECTION_ENTRY_SIZE;
    guint32 type = th_db_get_u32 (e + TH_DB_S_TYPE);
    if (type == TH_DB_SEC_COST_PARAMS || type == TH_DB_SEC_TRAJECTORY) {
      gboolean is_cost = type == TH_DB_SEC_COST_PARAMS;
      rep[n_rep++] = (Replacement) { th_db_get_u64 (e + TH_DB_S_OFFSET),
                                     is_cost ? TH_DB_COST_SIZE : TH_DB_TRAJ_SIZE,
                                     is_cost ? cost : traj };
      th_db_put_u32 (e + TH_DB_S_CRC, is_cost ? th_db_crc32 (0, cost, sizeof cost)
                                              : th_db_crc32 (0, traj, sizeof traj));
    }
    th_db_put_u64 (e + TH_DB_S_OFFSET, th_db_get_u64 (e + TH_DB_S_OFFSET) + extra);
  }
  file_size = size + extra;
  if (!have_traj) {
    guint8 *e = table + table_size;
    new_traj_offset = (file_size + TH_DB_ALIGN - 1) / TH_DB_ALIGN * TH_DB_ALIGN;
    th_db_put_u32 (e + TH_DB_S_TYPE, TH_DB_SEC_TRAJECTORY);
    th_db_put_u64 (e + TH_DB_S_OFFSET, new_traj_offset);
    th_db_put_u64 (e + TH_DB_S_SIZE, TH_DB_TRAJ_SIZE);
    th_db_put_u32 (e + TH_DB_S_CRC, th_db_crc32 (0, traj, sizeof traj));
    file_size = new_traj_offset + TH_DB_TRAJ_SIZE;
    n_sections++;
  }
  if (n_rep == 2 && rep[1].offset < rep[0].offset) {
    Replacement t = rep[0];
    rep[0] = rep[1];
    rep[1] = t;
  }
  th_db_put_u32 (header + TH_DB_H_N_SECTIONS, n_sections);
  th_db_put_u64 (header + TH_DB_H_FILE_SIZE, file_size);
  th_db_put_u32 (header + TH_DB_H_TABLE_CRC, th_db_crc32 (0, table, table_size + extra));
  th_db_put_u32 (header + TH_DB_H_HEADER_CRC, th_db_crc32 (0, header, TH_DB_H_HEADER_CRC));

  out = th_db_out_open (path, error);
  if (out == NULL)
    return FALSE;
  th_db_out_write (out, header, sizeof header);
  th_db_out_write (out, table, table_size + extra);
  at = TH_DB_HEADER_SIZE + table_size;
  for (guint r = 0; r < n_rep; r++) {
    th_db_out_write (out, data + at, rep[r].offset - at);
    th_db_out_write (out, rep[r].bytes, rep[r].size);
    at = rep[r].offset + rep[r].size;
  }
  th_db_out_write (out, data + at, size - at);
  if (!have_traj) {
    th_db_out_zeros (out, new_traj_offset - (size + extra));
    th_db_out_write (out, traj, sizeof traj);
  }
  return th_db_out_commit (out, error);
}
