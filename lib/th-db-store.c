/* th-db-store.c: replacing the unit-selection weights of a database file. */
#include "th-db-private.h"

gboolean
th_db_store_weights (const char *path, const ThCostParams *params, GError **error)
{
  g_autoptr (ThDb) db = NULL;
  g_autoptr (GError) local = NULL;
  guint8 header[TH_DB_HEADER_SIZE], cost[TH_DB_COST_SIZE];
  g_autofree guint8 *table = NULL;
  const guint8 *data;
  guint64 cost_offset, cost_size, table_size;
  guint n_sections;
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

  /* the same file with the section's bytes, its CRC and the two header CRCs new */
  data = th_db_data (db, &size);
  th_db_section_range (db, TH_DB_SEC_COST_PARAMS, &cost_offset, &cost_size);
  g_assert (cost_size == TH_DB_COST_SIZE);
  memcpy (header, data, TH_DB_HEADER_SIZE);
  n_sections = th_db_get_u32 (header + TH_DB_H_N_SECTIONS);
  table_size = (guint64) n_sections * TH_DB_SECTION_ENTRY_SIZE;
  table = g_memdup2 (data + TH_DB_HEADER_SIZE, table_size);
  for (guint i = 0; i < n_sections; i++) {
    guint8 *e = table + i * TH_DB_SECTION_ENTRY_SIZE;
    if (th_db_get_u32 (e + TH_DB_S_TYPE) == TH_DB_SEC_COST_PARAMS)
      th_db_put_u32 (e + TH_DB_S_CRC, th_db_crc32 (0, cost, sizeof cost));
  }
  th_db_put_u32 (header + TH_DB_H_TABLE_CRC, th_db_crc32 (0, table, table_size));
  th_db_put_u32 (header + TH_DB_H_HEADER_CRC, th_db_crc32 (0, header, TH_DB_H_HEADER_CRC));

  out = th_db_out_open (path, error);
  if (out == NULL)
    return FALSE;
  th_db_out_write (out, header, sizeof header);
  th_db_out_write (out, table, table_size);
  th_db_out_write (out, data + TH_DB_HEADER_SIZE + table_size,
                   cost_offset - TH_DB_HEADER_SIZE - table_size);
  th_db_out_write (out, cost, sizeof cost);
  th_db_out_write (out, data + cost_offset + cost_size, size - cost_offset - cost_size);
  return th_db_out_commit (out, error);
}
