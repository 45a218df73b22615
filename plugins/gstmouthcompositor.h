/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstmouthcompositor.h: the selected mouth images of a speaker database
 * warped into a background video and blended in without a seam. */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstaggregator.h>

G_BEGIN_DECLS

/* The interpolation kernel of the warp (the values of lib/th-warp.h's ThWarpKernel). */
typedef enum {
  GST_TH_MOUTH_COMPOSITOR_KERNEL_BILINEAR,
  GST_TH_MOUTH_COMPOSITOR_KERNEL_BICUBIC,
  GST_TH_MOUTH_COMPOSITOR_KERNEL_LANCZOS3,
} GstThMouthCompositorKernel;

#define GST_TYPE_TH_MOUTH_COMPOSITOR_KERNEL (gst_th_mouth_compositor_kernel_get_type ())
GType gst_th_mouth_compositor_kernel_get_type (void);

#define GST_TYPE_TH_MOUTH_COMPOSITOR (gst_th_mouth_compositor_get_type ())
G_DECLARE_FINAL_TYPE (GstThMouthCompositor, gst_th_mouth_compositor, GST, TH_MOUTH_COMPOSITOR,
                      GstAggregator)

GST_ELEMENT_REGISTER_DECLARE (mouthcompositor);

G_END_DECLS
