/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-media.h: GStreamer's decoders (th-media-audio, th-media-video) as
 * the callbacks the analysis run of lib/ decodes recordings through
 * (th-analysis-build.h): lib/ never links GStreamer. */
#pragma once

#include "th-analysis-build.h"

G_BEGIN_DECLS

/* Decoders for th_analysis_build_new (media data NULL); thread-safe. The caller
 * initialises GStreamer (th_media_audio_init). */
const ThAnalysisMedia *th_analysis_media_gstreamer (void);

G_END_DECLS
