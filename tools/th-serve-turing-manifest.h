/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing-manifest.h: the clip set of the Turing test, DIR/manifest.json
 * (docs/turing.md), read and checked once at start: every clip has a unique id, a
 * truth and a file that is a regular file directly inside DIR. Clips are served by
 * id only, so nothing but the listed files is ever read from DIR. */
#pragma once

#include "th-turing-store.h"

G_BEGIN_DECLS

typedef struct {
  char *id;
  char *file;     /* the name in DIR */
  char *path;     /* DIR/file, checked */
  ThTuringClass truth;
  char *sentence; /* may be NULL */
  char *text;     /* may be NULL */
} ThTuringClip;

typedef struct {
  char *dir;
  GPtrArray *clips; /* ThTuringClip, in the manifest's order */
  GHashTable *by_id;
} ThTuringManifest;

/* Errors: G_FILE_ERROR (unreadable), G_IO_ERROR_INVALID_DATA (what is wrong, where). */
ThTuringManifest *th_turing_manifest_load (const char *dir, GError **error);
void th_turing_manifest_free (ThTuringManifest *m);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThTuringManifest, th_turing_manifest_free)

const ThTuringClip *th_turing_manifest_find (const ThTuringManifest *m, const char *id);

G_END_DECLS
