/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstmp4opusfix.h: after mp4mux, rewrites its Opus header as the spec has it. */
#pragma once

#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_TH_MP4_OPUS_FIX (gst_th_mp4_opus_fix_get_type ())
G_DECLARE_FINAL_TYPE (GstThMp4OpusFix, gst_th_mp4_opus_fix, GST, TH_MP4_OPUS_FIX,
                      GstBaseTransform)

GST_ELEMENT_REGISTER_DECLARE (mp4opusfix);

G_END_DECLS
