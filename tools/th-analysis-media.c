/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-analysis-media.c: GStreamer's decoders for the analysis run
 * (th-analysis-media.h). */
#include "th-analysis-media.h"

#include "th-media-audio.h"
#include "th-media-video.h"

static gboolean
decode_audio (gpointer media, const char *path, guint rate, float **samples, gsize *n_samples,
              GError **error)
{
  return th_media_audio_decode_float (path, rate, samples, n_samples, error);
}

static void
frame_info (const ThMediaVideoInfo *in, ThAnalysisFrameInfo *out)
{
  out->width = in->width;
  out->height = in->height;
  out->fps_n = in->fps_n;
  out->fps_d = in->fps_d;
}

typedef struct {
  ThAnalysisFrameFunc func;
  gpointer user_data;
} FrameCall;

static gboolean
on_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb, gpointer user_data,
          GError **error)
{
  FrameCall *call = user_data;
  ThAnalysisFrameInfo fi;

  frame_info (info, &fi);
  return call->func (&fi, index, rgb, call->user_data, error);
}

static gboolean
foreach_frame (gpointer media, const char *path, ThAnalysisFrameFunc func, gpointer user_data,
               ThAnalysisFrameInfo *info, guint *n_frames, GError **error)
{
  FrameCall call = { func, user_data };
  ThMediaVideoInfo vi;

  if (!th_media_video_foreach (path, on_frame, &call, &vi, n_frames, error))
    return FALSE;
  if (info != NULL)
    frame_info (&vi, info);
  return TRUE;
}

const ThAnalysisMedia *
th_analysis_media_gstreamer (void)
{
  static const ThAnalysisMedia media = { decode_audio, foreach_frame };
  return &media;
}
