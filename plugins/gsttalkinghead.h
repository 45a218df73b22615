/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gsttalkinghead.h: the whole talking head in one bin, for applications. */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_TH_TALKING_HEAD (gst_th_talking_head_get_type ())
G_DECLARE_FINAL_TYPE (GstThTalkingHead, gst_th_talking_head, GST, TH_TALKING_HEAD, GstBin)

GST_ELEMENT_REGISTER_DECLARE (talkinghead);

G_END_DECLS
