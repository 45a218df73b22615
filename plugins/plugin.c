/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* plugin.c: registers the talkinghead elements; nothing else lives here. */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include <gst/gst.h>

#include "gstavsync.h"
#include "gstmouthcompositor.h"
#include "gstmp4opusfix.h"
#include "gstphonemesrc.h"
#include "gstspeakersrc.h"
#include "gsttalkinghead.h"
#include "gstunitselect.h"

static gboolean
plugin_init (GstPlugin *plugin)
{
  gboolean ret = FALSE;

  ret |= GST_ELEMENT_REGISTER (phonemesrc, plugin);
  ret |= GST_ELEMENT_REGISTER (unitselect, plugin);
  ret |= GST_ELEMENT_REGISTER (avsync, plugin);
  ret |= GST_ELEMENT_REGISTER (talkinghead, plugin);
  ret |= GST_ELEMENT_REGISTER (speakersrc, plugin);
  ret |= GST_ELEMENT_REGISTER (mouthcompositor, plugin);
  ret |= GST_ELEMENT_REGISTER (mp4opusfix, plugin);
  return ret;
}

GST_PLUGIN_DEFINE (GST_VERSION_MAJOR, GST_VERSION_MINOR, talkinghead,
    "Image-based talking head: text or phoneme timings in, lip-synced video of a "
    "recorded speaker out (phonemesrc, unitselect, speakersrc, mouthcompositor, avsync, "
    "talkinghead; mp4opusfix for MP4 files that every player decodes)",
    plugin_init, VERSION, GST_LICENSE, GST_PACKAGE_NAME, GST_PACKAGE_ORIGIN)
