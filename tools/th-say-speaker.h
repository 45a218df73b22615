/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-speaker.h: the embedded default speaker, made on first use and cached. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* The cache folder: $TH_CACHE_DIR, else $XDG_CACHE_HOME/talkinghead. */
char *th_say_cache_dir (void);

/* The path of the default speaker's database, rendering the synthetic speaker
 * (th-record-synthetic --default-speaker) and analysing it (th-build-db) first if
 * the cache has no complete one. Both tools are looked up next to this program,
 * then in PATH. Their progress goes to stderr. */
char *th_say_default_speaker (GError **error);

G_END_DECLS
