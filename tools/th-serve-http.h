/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-http.h: the HTTP pieces that every part of th-serve shares, each with
 * the security rule it keeps: static files only from inside their folder, bodies
 * above the limit refused (413) before they are read, secrets compared in
 * constant time, WebSocket peers only from our own pages (Origin). */
#pragma once

#include <libsoup/soup.h>

G_BEGIN_DECLS

/* A new random token, 32 hex digits (128 bits from getrandom). */
char *th_serve_http_new_token (void);

/* Whether A equals B, in time that depends on B's length only (B: the secret);
 * NULL is never equal. */
gboolean th_serve_http_secret_equal (const char *given, const char *secret);

/* The file for the request PATH (as the server got it, percent-encoded) under
 * ROOT: NULL when a segment is "..", ".", hidden (".x"), holds a backslash or NUL,
 * or when the file resolved through links lies outside ROOT or is no regular file. */
char *th_serve_http_resolve (const char *root, const char *path);

/* Answers MSG with the file for PATH under ROOT (GET and HEAD), its type by
 * extension and "Cache-Control: no-cache"; 404 (nothing there or outside ROOT),
 * 405 (another method). */
void th_serve_http_serve_file (SoupServerMessage *msg, const char *root, const char *path);

/* Answers MSG with STATUS and a small HTML page: TITLE and the sentence TEXT
 * (escaped here). */
void th_serve_http_error_page (SoupServerMessage *msg, guint status, const char *title,
                               const char *text);

/* An early handler of SERVER (after the headers, before the body) that answers 413
 * for a body longer than MAX_BODY bytes and 411 for one of unknown length
 * (chunked), so that no large body is ever read into memory. */
void th_serve_http_limit_bodies (SoupServer *server, gsize max_body);
/* The same for the paths under PATH: libsoup runs the early handler of the longest
 * matching path only, so a path with handlers of its own needs its own limit. */
void th_serve_http_limit_bodies_under (SoupServer *server, const char *path, gsize max_body);

/* Whether the WebSocket request MSG comes from a page of this server: no Origin
 * (not a browser), or an Origin whose host:port is the request's Host. */
gboolean th_serve_http_origin_ok (SoupServerMessage *msg);

/* The content type of a file name by its extension (text/html; charset=utf-8 ...). */
const char *th_serve_http_content_type (const char *name);

G_END_DECLS
