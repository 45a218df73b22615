/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-turing-store.h: the answers of the web Turing test (th-serve /turing), in SQLite.
 *
 * One row per answer: the viewer's session, the clip, its truth (real or synthetic),
 * the viewer's answer and the wall-clock time. The file is in WAL mode with
 * synchronous=FULL, and th_turing_store_add returns only after the COMMIT is on disk:
 * an answer acknowledged to the browser survives a kill -9 of the server (or a power
 * cut). A session answers a clip once; a repeated answer (a browser retrying after a
 * lost reply) leaves the first one and reports it.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef enum {
  TH_TURING_REAL = 0,
  TH_TURING_SYNTHETIC = 1,
} ThTuringClass;

/* "real" / "synthetic"; FALSE for any other name. */
const char *th_turing_class_name (ThTuringClass c);
gboolean th_turing_class_from_name (const char *name, ThTuringClass *out);

/* A session or clip id: 1-64 characters of [A-Za-z0-9_.-], not starting with '.'. */
gboolean th_turing_id_valid (const char *id);

typedef struct {
  char *session;
  char *clip;
  ThTuringClass truth;
  ThTuringClass answer;
  gint64 time_us; /* wall clock, microseconds since 1970 (g_get_real_time) */
} ThTuringAnswer;

void th_turing_answer_free (ThTuringAnswer *a);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThTuringAnswer, th_turing_answer_free)

#define TH_TURING_STORE_ERROR (th_turing_store_error_quark ())
GQuark th_turing_store_error_quark (void);

typedef enum {
  TH_TURING_STORE_ERROR_OPEN,    /* the file cannot be opened or is not our database */
  TH_TURING_STORE_ERROR_WRITE,   /* a write or commit failed (disk full, read-only ...) */
  TH_TURING_STORE_ERROR_INVALID, /* an answer with a bad id */
} ThTuringStoreError;

typedef struct _ThTuringStore ThTuringStore;

/* Opens PATH, creating it (and its table) where absent. A file that is not SQLite,
 * or a SQLite file with another schema, is an error (nothing in it is changed). */
ThTuringStore *th_turing_store_open (const char *path, GError **error);
void th_turing_store_free (ThTuringStore *store);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThTuringStore, th_turing_store_free)

/* Commits ANSWER. *WAS_NEW (may be NULL): FALSE when this session had answered the clip
 * already; then STORED (may be NULL) receives the first answer, which stands. */
gboolean th_turing_store_add (ThTuringStore *store, const ThTuringAnswer *answer,
                              gboolean *was_new, ThTuringClass *stored, GError **error);

/* The answers of SESSION (NULL: of everyone), oldest first: a GPtrArray of
 * ThTuringAnswer (freed with the array). NULL on error. */
GPtrArray *th_turing_store_list (ThTuringStore *store, const char *session, GError **error);

G_END_DECLS
