/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-pipeline.h: th-say's pipelines, built from elements and properties.
 *
 * Never from a gst-launch description: user text, voice names and paths go into
 * properties as they are (UTF-8 text, any bytes of a file name), so nothing needs
 * escaping and nothing can inject pipeline syntax. */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

typedef struct {
  const char *extension;      /* "mp4", lower case */
  const char *description;    /* "H.264 + Opus" */
  const char *video[3];       /* encoders to try, in order */
  const char *audio[3];
  const char *muxer;
} ThSayContainer;

/* The container of OUTPUT by its extension; NULL with a G_IO_ERROR_NOT_SUPPORTED
 * error naming the formats there are. */
const ThSayContainer *th_say_container_for (const char *output, GError **error);

typedef struct {
  const char *database;     /* a speaker database file or "random:N" */
  const char *voice;        /* the full espeak-ng voice name ("de", "en-us+f2"); NULL: en */
  int rate;                 /* words per minute, 0: the default */
  gboolean live;            /* say what comes later ("say" signal) */
  const char *text;         /* the first utterance, may be NULL (live, or with audio) */
  const char *timing;       /* a phoneme timing file of AUDIO (with audio) */
  const char *audio;        /* speech of another TTS, any file GStreamer reads */
  const char *location;     /* the file to write (NULL: play) */
  const ThSayContainer *container;  /* of the output's name (not LOCATION's) */
  const char *video_sink;   /* play: the video sink's factory */
} ThSayPipelineSpec;

/* The pipeline of SPEC; *HEAD (a new reference) is its talkinghead bin. NULL with
 * an error when an element is missing. */
GstElement *th_say_pipeline_new (const ThSayPipelineSpec *spec, GstElement **head,
                                 GError **error);

/* A video sink for a window on this machine's display, or NULL with an error
 * ("no display: use -o FILE") when there is none: autovideosink would pick
 * DirectFB without one and crash. */
const char *th_say_window_sink (GError **error);

G_END_DECLS
