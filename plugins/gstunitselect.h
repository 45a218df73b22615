/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstunitselect.h: phonemes in, one mouth unit of the speaker database per video
 * frame out, chosen by the incremental Viterbi search of lib/th-search.h. */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_TH_UNIT_SELECT (gst_th_unit_select_get_type ())
G_DECLARE_FINAL_TYPE (GstThUnitSelect, gst_th_unit_select, GST, TH_UNIT_SELECT, GstElement)

GST_ELEMENT_REGISTER_DECLARE (unitselect);

G_END_DECLS
