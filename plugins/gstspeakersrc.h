/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstspeakersrc.h: the background track of a speaker database as video, looping
 * without a jump, each frame with its mouth placement (GstThPlacementMeta). */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstpushsrc.h>

G_BEGIN_DECLS

typedef enum {
  GST_TH_SPEAKER_SRC_LOOP_PING_PONG,
  GST_TH_SPEAKER_SRC_LOOP_RESTART,
} GstThSpeakerSrcLoopMode;

#define GST_TYPE_TH_SPEAKER_SRC_LOOP_MODE (gst_th_speaker_src_loop_mode_get_type ())
GType gst_th_speaker_src_loop_mode_get_type (void);

#define GST_TYPE_TH_SPEAKER_SRC (gst_th_speaker_src_get_type ())
G_DECLARE_FINAL_TYPE (GstThSpeakerSrc, gst_th_speaker_src, GST, TH_SPEAKER_SRC, GstPushSrc)

GST_ELEMENT_REGISTER_DECLARE (speakersrc);

G_END_DECLS
