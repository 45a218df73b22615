/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-default-speaker.h: where the default speaker's database is cached.
 *
 * th-say makes the default speaker (the synthetic speaker, analysed) on first use
 * and caches it; elements that are given no database use it from there. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* The cache folder: $TH_CACHE_DIR, else $XDG_CACHE_HOME/talkinghead. */
char *th_default_speaker_cache_dir (void);
/* The database file of the current synthetic model in that folder
 * ("default-speaker-N.thdb", N = TH_SYNTH_MODEL_VERSION); it may not exist yet. */
char *th_default_speaker_path (void);

G_END_DECLS
