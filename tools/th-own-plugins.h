/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-own-plugins.h: the tools that run pipelines load this build's talkinghead plugin. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* The talkinghead plugin of this build or installation: build/plugins beside
 * build/tools, or the system's gstreamer-1.0 folder (found by GStreamer itself).
 * Call after gst_init. */
void th_use_own_plugins (void);

G_END_DECLS
