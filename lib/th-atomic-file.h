/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-atomic-file.h: writing a file so that it is either complete or absent.
 *
 * The data go to a temporary file next to the target (NAME.tmp-XXXXXX, same folder so
 * the rename stays on one file system), which is flushed to disk and renamed over NAME
 * only when complete. A failed or interrupted write leaves NAME as it was.
 *
 * Temporaries survive only a kill -9 or a power cut. A writer holds a lock on its
 * temporary while it lives, so th_atomic_file_clean_stale (called by th_atomic_file_new
 * for its target) removes exactly the temporaries whose writer is gone.
 * th_atomic_file_cleanup_on_signals makes SIGINT, SIGTERM and SIGHUP remove the live
 * temporaries before the process dies (for tools without a main loop of their own).
 *
 * A target that exists and is not a regular file (/dev/null, a FIFO) is written in
 * place: there is nothing to rename over.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct _ThAtomicFile ThAtomicFile;

/* Creates the temporary for PATH (removing stale ones first). Errors: G_FILE_ERROR. */
ThAtomicFile *th_atomic_file_new (const char *path, GError **error);

/* The final name, and the temporary to write (give it to a muxer's filesink, say). */
const char *th_atomic_file_get_path (const ThAtomicFile *file);
const char *th_atomic_file_get_tmp_path (const ThAtomicFile *file);
/* The temporary's file descriptor (open for writing; owned by FILE). */
int th_atomic_file_get_fd (const ThAtomicFile *file);

/* Appends LEN bytes at the descriptor's position. */
gboolean th_atomic_file_write (ThAtomicFile *file, const void *data, gsize len, GError **error);

/* Flushes the temporary to disk and renames it over the target; frees FILE either way.
 * On failure the temporary is removed and the target is untouched. */
gboolean th_atomic_file_commit (ThAtomicFile *file, GError **error);
/* Removes the temporary, leaves the target as it was, frees FILE. NULL is ignored. */
void th_atomic_file_abort (ThAtomicFile *file);

/* g_file_set_contents with the guarantees above (LEN -1: DATA is a string). */
gboolean th_atomic_file_set_contents (const char *path, const void *data, gssize len,
                                      GError **error);

/* Removes PATH's temporaries (NAME.tmp-XXXXXX) whose writer is gone; returns how many. */
guint th_atomic_file_clean_stale (const char *path);

/* From now on SIGINT, SIGTERM and SIGHUP (where their handler is still the default)
 * remove every live temporary, then end the process by the same signal. */
void th_atomic_file_cleanup_on_signals (void);

G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThAtomicFile, th_atomic_file_abort)

G_END_DECLS
