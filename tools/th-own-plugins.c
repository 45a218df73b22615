/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-own-plugins.c: see th-own-plugins.h. */
#include <gst/gst.h>

#include "th-own-plugins.h"

void
th_use_own_plugins (void)
{
  g_autofree char *self = g_file_read_link ("/proc/self/exe", NULL);
  g_autofree char *dir = self ? g_path_get_dirname (self) : NULL;
  g_autofree char *plugins = dir ? g_build_filename (dir, "..", "plugins", NULL) : NULL;

  if (plugins && g_file_test (plugins, G_FILE_TEST_IS_DIR))
    gst_registry_scan_path (gst_registry_get (), plugins);
}
