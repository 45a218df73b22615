/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-turing-store.c: the Turing test's answers in SQLite (see th-turing-store.h). */
#include <sqlite3.h>
#include <string.h>

#include "th-turing-store.h"

G_DEFINE_QUARK (th-turing-store-error-quark, th_turing_store_error)

/* 'THTT' in the file header: tells our database from any other SQLite file */
#define APPLICATION_ID 0x54485454
#define SCHEMA_VERSION 1

struct _ThTuringStore {
  sqlite3 *db;
  char *path;
  sqlite3_stmt *insert, *select_one, *select_session, *select_all;
};

static const char *const class_names[] = { "real", "synthetic" };

const char *
th_turing_class_name (ThTuringClass c)
{
  return c == TH_TURING_SYNTHETIC ? class_names[1] : class_names[0];
}

gboolean
th_turing_class_from_name (const char *name, ThTuringClass *out)
{
  for (guint i = 0; name && i < G_N_ELEMENTS (class_names); i++)
    if (strcmp (name, class_names[i]) == 0) {
      *out = (ThTuringClass) i;
      return TRUE;
    }
  return FALSE;
}

gboolean
th_turing_id_valid (const char *id)
{
  gsize n;
  if (!id || id[0] == '\0' || id[0] == '.')
    return FALSE;
  n = strlen (id);
  if (n > 64)
    return FALSE;
  for (gsize i = 0; i < n; i++)
    if (!g_ascii_isalnum (id[i]) && id[i] != '_' && id[i] != '-' && id[i] != '.')
      return FALSE;
  return TRUE;
}

void
th_turing_answer_free (ThTuringAnswer *a)
{
  if (!a)
    return;
  g_free (a->session);
  g_free (a->clip);
  g_free (a);
}

static gboolean
sql_fail (ThTuringStore *store, int code, const char *what, GError **error)
{
  g_set_error (error, TH_TURING_STORE_ERROR, code, "%s: %s: %s", store->path, what,
               sqlite3_errmsg (store->db));
  return FALSE;
}

static gboolean
exec (ThTuringStore *store, const char *sql, int code, GError **error)
{
  char *msg = NULL;
  if (sqlite3_exec (store->db, sql, NULL, NULL, &msg) != SQLITE_OK) {
    g_set_error (error, TH_TURING_STORE_ERROR, code, "%s: %s", store->path,
                 msg ? msg : sqlite3_errmsg (store->db));
    sqlite3_free (msg);
    return FALSE;
  }
  return TRUE;
}

/* One integer of a PRAGMA or a count query; -1 on error. */
static gint64
query_int (ThTuringStore *store, const char *sql)
{
  sqlite3_stmt *st = NULL;
  gint64 v = -1;
  if (sqlite3_prepare_v2 (store->db, sql, -1, &st, NULL) == SQLITE_OK
      && sqlite3_step (st) == SQLITE_ROW)
    v = sqlite3_column_int64 (st, 0);
  sqlite3_finalize (st);
  return v;
}

/* A fresh file gets the schema; ours is kept; anything else is refused untouched. */
static gboolean
check_schema (ThTuringStore *store, GError **error)
{
  gint64 app, tables, version;
  /* the first read of the header tells a non-SQLite file */
  tables = query_int (store, "SELECT count(*) FROM sqlite_master");
  if (tables < 0) {
    g_set_error (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN,
                 "%s: not an answer database (%s); give --turing-state a new file",
                 store->path, sqlite3_errmsg (store->db));
    return FALSE;
  }
  app = query_int (store, "PRAGMA application_id");
  version = query_int (store, "PRAGMA user_version");
  if (tables == 0 && app == 0) {
    g_autofree char *sql = g_strdup_printf (
        "PRAGMA application_id = %d; PRAGMA user_version = %d;"
        "CREATE TABLE answers ("
        "  id INTEGER PRIMARY KEY,"
        "  session TEXT NOT NULL,"
        "  clip TEXT NOT NULL,"
        "  truth TEXT NOT NULL CHECK (truth IN ('real', 'synthetic')),"
        "  answer TEXT NOT NULL CHECK (answer IN ('real', 'synthetic')),"
        "  time_us INTEGER NOT NULL,"
        "  UNIQUE (session, clip))",
        APPLICATION_ID, SCHEMA_VERSION);
    return exec (store, "BEGIN IMMEDIATE", TH_TURING_STORE_ERROR_WRITE, error)
           && exec (store, sql, TH_TURING_STORE_ERROR_WRITE, error)
           && exec (store, "COMMIT", TH_TURING_STORE_ERROR_WRITE, error);
  }
  if (app != APPLICATION_ID) {
    g_set_error (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN,
                 "%s: a SQLite file of something else (application id 0x%08" G_GINT64_MODIFIER
                 "x, %" G_GINT64_FORMAT " tables); give a new file for the answers",
                 store->path, app, tables);
    return FALSE;
  }
  if (version != SCHEMA_VERSION) {
    g_set_error (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN,
                 "%s: answer database version %" G_GINT64_FORMAT ", this program reads %d",
                 store->path, version, SCHEMA_VERSION);
    return FALSE;
  }
  return TRUE;
}

static gboolean
prepare (ThTuringStore *store, const char *sql, sqlite3_stmt **st, GError **error)
{
  if (sqlite3_prepare_v3 (store->db, sql, -1, SQLITE_PREPARE_PERSISTENT, st, NULL) != SQLITE_OK)
    return sql_fail (store, TH_TURING_STORE_ERROR_OPEN, "preparing a statement", error);
  return TRUE;
}

ThTuringStore *
th_turing_store_open (const char *path, GError **error)
{
  g_autoptr (ThTuringStore) store = g_new0 (ThTuringStore, 1);
  int rc;
  g_return_val_if_fail (path != NULL, NULL);
  store->path = g_strdup (path);
  if (g_file_test (path, G_FILE_TEST_IS_DIR)) {
    g_set_error (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN,
                 "%s: a folder, not an answer database file", path);
    return NULL;
  }
  rc = sqlite3_open_v2 (path, &store->db,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, NULL);
  if (rc != SQLITE_OK) {
    g_set_error (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_OPEN,
                 "%s: cannot open the answer database: %s", path,
                 store->db ? sqlite3_errmsg (store->db) : sqlite3_errstr (rc));
    return NULL;
  }
  /* another process holding a write lock (a second server) waits, not fails */
  sqlite3_busy_timeout (store->db, 5000);
  if (!check_schema (store, error))
    return NULL;
  /* WAL: readers never block the writer; FULL: the WAL is synced at every commit,
   * so a committed answer survives a crash of the process or the machine */
  if (!exec (store, "PRAGMA journal_mode = WAL", TH_TURING_STORE_ERROR_OPEN, error)
      || !exec (store, "PRAGMA synchronous = FULL", TH_TURING_STORE_ERROR_OPEN, error))
    return NULL;
  if (!prepare (store,
                "INSERT INTO answers (session, clip, truth, answer, time_us) VALUES (?, ?, ?, ?, ?)"
                " ON CONFLICT (session, clip) DO NOTHING",
                &store->insert, error)
      || !prepare (store, "SELECT answer FROM answers WHERE session = ? AND clip = ?",
                   &store->select_one, error)
      || !prepare (store,
                   "SELECT session, clip, truth, answer, time_us FROM answers"
                   " WHERE session = ? ORDER BY id",
                   &store->select_session, error)
      || !prepare (store,
                   "SELECT session, clip, truth, answer, time_us FROM answers ORDER BY id",
                   &store->select_all, error))
    return NULL;
  return g_steal_pointer (&store);
}

void
th_turing_store_free (ThTuringStore *store)
{
  if (!store)
    return;
  sqlite3_finalize (store->insert);
  sqlite3_finalize (store->select_one);
  sqlite3_finalize (store->select_session);
  sqlite3_finalize (store->select_all);
  /* closing the last connection checkpoints the WAL into the file */
  sqlite3_close (store->db);
  g_free (store->path);
  g_free (store);
}

gboolean
th_turing_store_add (ThTuringStore *store, const ThTuringAnswer *a, gboolean *was_new,
                     ThTuringClass *stored, GError **error)
{
  sqlite3_stmt *st = store->insert;
  int rc;
  g_return_val_if_fail (store != NULL && a != NULL, FALSE);
  if (!th_turing_id_valid (a->session) || !th_turing_id_valid (a->clip)) {
    g_set_error (error, TH_TURING_STORE_ERROR, TH_TURING_STORE_ERROR_INVALID,
                 "an answer needs a session and a clip id of 1-64 letters, digits, '_', '-', '.'");
    return FALSE;
  }
  sqlite3_reset (st);
  sqlite3_bind_text (st, 1, a->session, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text (st, 2, a->clip, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text (st, 3, th_turing_class_name (a->truth), -1, SQLITE_STATIC);
  sqlite3_bind_text (st, 4, th_turing_class_name (a->answer), -1, SQLITE_STATIC);
  sqlite3_bind_int64 (st, 5, a->time_us);
  /* autocommit: SQLITE_DONE means the transaction is committed and, with
   * synchronous=FULL, synced to disk */
  rc = sqlite3_step (st);
  sqlite3_reset (st);
  if (rc != SQLITE_DONE)
    return sql_fail (store, TH_TURING_STORE_ERROR_WRITE, "storing an answer", error);
  if (sqlite3_changes (store->db) > 0) {
    if (was_new)
      *was_new = TRUE;
    if (stored)
      *stored = a->answer;
    return TRUE;
  }
  if (was_new)
    *was_new = FALSE;
  st = store->select_one;
  sqlite3_reset (st);
  sqlite3_bind_text (st, 1, a->session, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text (st, 2, a->clip, -1, SQLITE_TRANSIENT);
  rc = sqlite3_step (st);
  if (rc == SQLITE_ROW && stored
      && !th_turing_class_from_name ((const char *) sqlite3_column_text (st, 0), stored))
    rc = SQLITE_CORRUPT;
  sqlite3_reset (st);
  if (rc != SQLITE_ROW)
    return sql_fail (store, TH_TURING_STORE_ERROR_WRITE, "reading the first answer", error);
  return TRUE;
}

GPtrArray *
th_turing_store_list (ThTuringStore *store, const char *session, GError **error)
{
  sqlite3_stmt *st = session ? store->select_session : store->select_all;
  g_autoptr (GPtrArray) out = g_ptr_array_new_with_free_func ((GDestroyNotify) th_turing_answer_free);
  int rc;
  sqlite3_reset (st);
  if (session)
    sqlite3_bind_text (st, 1, session, -1, SQLITE_TRANSIENT);
  while ((rc = sqlite3_step (st)) == SQLITE_ROW) {
    ThTuringAnswer *a = g_new0 (ThTuringAnswer, 1);
    a->session = g_strdup ((const char *) sqlite3_column_text (st, 0));
    a->clip = g_strdup ((const char *) sqlite3_column_text (st, 1));
    /* the table's CHECK constraints keep other names out */
    th_turing_class_from_name ((const char *) sqlite3_column_text (st, 2), &a->truth);
    th_turing_class_from_name ((const char *) sqlite3_column_text (st, 3), &a->answer);
    a->time_us = sqlite3_column_int64 (st, 4);
    g_ptr_array_add (out, a);
  }
  sqlite3_reset (st);
  if (rc != SQLITE_DONE) {
    sql_fail (store, TH_TURING_STORE_ERROR_OPEN, "reading the answers", error);
    return NULL;
  }
  return g_steal_pointer (&out);
}
