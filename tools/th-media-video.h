/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-media-video.h: decoding the video of any recording GStreamer reads into
 * RGB frames (filesrc ! decodebin ! videoconvert ! video/x-raw,format=RGB ! appsink).
 *
 * The caller initialises GStreamer (gst_init) once. Decoding runs its own pipeline
 * per call, so two threads may decode two files at once.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_MEDIA_VIDEO_ERROR (th_media_video_error_quark ())
GQuark th_media_video_error_quark (void);

typedef enum {
  TH_MEDIA_VIDEO_ERROR_OPEN,      /* missing or unreadable file */
  TH_MEDIA_VIDEO_ERROR_NO_VIDEO,  /* the file has no video stream */
  TH_MEDIA_VIDEO_ERROR_DECODE,    /* GStreamer could not demux or decode it */
  TH_MEDIA_VIDEO_ERROR_FORMAT,    /* no frame rate, no frames, odd size */
  TH_MEDIA_VIDEO_ERROR_ABORTED,   /* the frame callback stopped decoding */
} ThMediaVideoError;

typedef struct {
  guint width, height;   /* pixels */
  int fps_n, fps_d;      /* frame rate from the caps; 0/1 when unknown */
  gint64 first_time;     /* stream time (ns) of the first frame; -1 when unknown */
} ThMediaVideoInfo;

/* Called for each decoded frame, in order: RGB is width * height * 3 bytes, rows
 * top-down without padding, valid during the call only. Return FALSE (setting
 * ERROR) to stop decoding. */
typedef gboolean (*ThMediaVideoFrameFunc) (const ThMediaVideoInfo *info, guint index,
                                           const guint8 *rgb, gpointer user_data,
                                           GError **error);

/* Decodes PATH frame by frame into FUNC. On success INFO (may be NULL) holds the
 * size and rate and *N_FRAMES (may be NULL) the number of frames delivered; a
 * stream without a frame rate or without frames is TH_MEDIA_VIDEO_ERROR_FORMAT. */
gboolean th_media_video_foreach (const char *path, ThMediaVideoFrameFunc func,
                                 gpointer user_data, ThMediaVideoInfo *info,
                                 guint *n_frames, GError **error);

/* A whole video in memory. */
typedef struct {
  ThMediaVideoInfo info;
  guint n_frames;
  gsize frame_size;  /* width * height * 3 */
  guint8 *rgb;       /* n_frames * frame_size bytes */
} ThMediaVideo;

/* Decodes at most MAX_FRAMES frames (0 = all) of PATH into memory. */
ThMediaVideo *th_media_video_decode (const char *path, guint max_frames, GError **error);
void th_media_video_free (ThMediaVideo *video);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThMediaVideo, th_media_video_free)

static inline const guint8 *
th_media_video_frame (const ThMediaVideo *video, guint i)
{
  return video->rgb + (gsize) i * video->frame_size;
}

G_END_DECLS
