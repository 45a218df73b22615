/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstphonemesrc.h: text (espeak-ng) or a phoneme timing file in, timed phonemes
 * and speech audio out, on two source pads, offline or live. */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_TH_PHONEME_SRC (gst_th_phoneme_src_get_type ())
G_DECLARE_FINAL_TYPE (GstThPhonemeSrc, gst_th_phoneme_src, GST, TH_PHONEME_SRC, GstElement)

GST_ELEMENT_REGISTER_DECLARE (phonemesrc);

G_END_DECLS
