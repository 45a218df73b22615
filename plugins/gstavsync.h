/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstavsync.h: delivers the talking head's audio and video in sync and ending
 * together (in the manner of avwait: audio and video sink and source pads). */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_TH_AV_SYNC (gst_th_av_sync_get_type ())
G_DECLARE_FINAL_TYPE (GstThAvSync, gst_th_av_sync, GST, TH_AV_SYNC, GstElement)

GST_ELEMENT_REGISTER_DECLARE (avsync);

G_END_DECLS
