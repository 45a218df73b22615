/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-default-speaker.c: the default speaker's place in the cache. */
#include "th-default-speaker.h"

#include "th-synth-version.h"

char *
th_default_speaker_cache_dir (void)
{
  const char *dir = g_getenv ("TH_CACHE_DIR");

  if (dir && *dir)
    return g_strdup (dir);
  return g_build_filename (g_get_user_cache_dir (), "talkinghead", NULL);
}

char *
th_default_speaker_path (void)
{
  g_autofree char *dir = th_default_speaker_cache_dir ();
  /* named by the model version: a newer renderer makes its own speaker */
  g_autofree char *name = g_strdup_printf ("default-speaker-%d.thdb", TH_SYNTH_MODEL_VERSION);

  return g_build_filename (dir, name, NULL);
}
