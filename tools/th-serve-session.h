/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-session.h: the live talking head of th-serve, one pipeline per
 * WebSocket peer (a browser tab): talkinghead ! encoders ! payloaders ! webrtcbin,
 * signalled with JSON over the WebSocket (docs/th-serve.md). All sessions share
 * one mapped speaker database (the GstContext of the first one). */
#pragma once

#include <libsoup/soup.h>

G_BEGIN_DECLS

typedef struct {
  const char *database;      /* the speaker database file (or random:N) */
  const char *stun_server;   /* stun://host:port, NULL: none (loopback, LAN) */
  const char *video_codec;   /* "h264" or "vp8" */
  guint max_sessions;        /* pipelines at once; the next peer is told "busy" */
  gsize max_text;            /* the longest text of one "say", bytes */
} ThServeSessionConfig;

typedef struct _ThServeSessions ThServeSessions;

/* The sessions of CONFIG (copied), none yet. */
ThServeSessions *th_serve_sessions_new (const ThServeSessionConfig *config);

/* Ends every session (their pipelines to NULL) and frees SESSIONS. */
void th_serve_sessions_free (ThServeSessions *sessions);

/* Adds the WebSocket handler at PATH to SERVER: each connection is a session. */
void th_serve_sessions_attach (ThServeSessions *sessions, SoupServer *server,
                               const char *path);

/* Sessions running now; whether no other one may start. */
guint th_serve_sessions_count (ThServeSessions *sessions);
gboolean th_serve_sessions_full (ThServeSessions *sessions);

/* Sessions started since th_serve_sessions_new. */
guint th_serve_sessions_started (ThServeSessions *sessions);

/* Sessions whose memory is not freed yet (ended ones whose pipeline is still
 * being finalized count too): what shows a leak. */
guint th_serve_sessions_allocated (void);

/* /status: sessions now, started, allocated, full, and per session (by its
 * number) the video frames sent so far. */
char *th_serve_sessions_status_json (ThServeSessions *sessions);

G_END_DECLS
