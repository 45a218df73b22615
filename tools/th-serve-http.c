/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-http.c: see th-serve-http.h. */
#include "th-serve-http.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>

char *
th_serve_http_new_token (void)
{
  guint8 bytes[16];
  GString *hex = g_string_sized_new (2 * sizeof bytes + 1);
  gsize got = 0;

  while (got < sizeof bytes) {
    ssize_t n = getrandom (bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR)
      continue;
    /* getrandom cannot fail on Linux >= 3.17 once the pool is ready; it blocks
     * until then. Anything else is a broken system, not a weak token. */
    if (n < 0)
      g_error ("th-serve: no random numbers from the kernel: %s", g_strerror (errno));
    got += n;
  }
  for (gsize i = 0; i < sizeof bytes; i++)
    g_string_append_printf (hex, "%02x", bytes[i]);
  return g_string_free (hex, FALSE);
}

gboolean
th_serve_http_secret_equal (const char *given, const char *secret)
{
  gsize n, m;
  guint8 diff;

  if (!given || !secret)
    return FALSE;
  n = strlen (secret);
  m = strlen (given);
  /* every byte of the secret is compared, whatever the given string holds: the
   * time tells an attacker the secret's length at most */
  diff = m != n;
  for (gsize i = 0; i < n; i++)
    diff |= (guint8) (secret[i] ^ (i < m ? given[i] : 0));
  return diff == 0;
}

static gboolean
segment_ok (const char *s)
{
  if (s[0] == '.')   /* "..", "." and hidden files */
    return FALSE;
  return strchr (s, '\\') == NULL;
}

char *
th_serve_http_resolve (const char *root, const char *path)
{
  g_autofree char *decoded = NULL, *joined = NULL, *real = NULL, *real_root = NULL;
  g_auto (GStrv) segments = NULL;
  GString *rel = g_string_new (NULL);

  /* "/" is kept encoded: %2F inside a segment is no separator, and no file has it */
  decoded = path ? g_uri_unescape_string (path, "/") : NULL;
  if (!decoded || decoded[0] != '/')
    goto refuse;
  segments = g_strsplit (decoded + 1, "/", -1);
  for (int i = 0; segments[i]; i++) {
    if (!*segments[i])
      continue;
    if (!segment_ok (segments[i]))
      goto refuse;
    g_string_append_c (rel, '/');
    g_string_append (rel, segments[i]);
  }
  joined = g_strconcat (root, rel->str, NULL);
  /* links may point anywhere: what counts is where the file really is */
  real = realpath (joined, NULL);
  real_root = realpath (root, NULL);
  if (!real || !real_root || !g_str_has_prefix (real, real_root)
      || real[strlen (real_root)] != '/'
      || !g_file_test (real, G_FILE_TEST_IS_REGULAR))
    goto refuse;
  g_string_free (rel, TRUE);
  return g_steal_pointer (&real);
refuse:
  g_string_free (rel, TRUE);
  return NULL;
}

const char *
th_serve_http_content_type (const char *name)
{
  static const struct { const char *ext, *type; } types[] = {
    { ".html", "text/html; charset=utf-8" },
    { ".js", "text/javascript; charset=utf-8" },
    { ".css", "text/css; charset=utf-8" },
    { ".json", "application/json" },
    { ".svg", "image/svg+xml" },
    { ".png", "image/png" },
    { ".ico", "image/x-icon" },
    { ".mp4", "video/mp4" },
    { ".webm", "video/webm" },
    { ".mkv", "video/x-matroska" },
  };
  for (gsize i = 0; i < G_N_ELEMENTS (types); i++)
    if (g_str_has_suffix (name, types[i].ext))
      return types[i].type;
  return "application/octet-stream";
}

void
th_serve_http_error_page (SoupServerMessage *msg, guint status, const char *title,
                          const char *text)
{
  g_autofree char *t = g_markup_escape_text (title, -1);
  g_autofree char *x = g_markup_escape_text (text, -1);
  g_autofree char *page = g_strdup_printf (
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<title>%s</title></head>\n<body><h1>%s</h1>\n<p>%s</p></body></html>\n", t, t, x);

  soup_server_message_set_status (msg, status, NULL);
  soup_server_message_set_response (msg, "text/html; charset=utf-8", SOUP_MEMORY_COPY,
                                    page, strlen (page));
}

void
th_serve_http_serve_file (SoupServerMessage *msg, const char *root, const char *path)
{
  const char *method = soup_server_message_get_method (msg);
  g_autofree char *file = NULL;
  g_autoptr (GMappedFile) mapped = NULL;
  GBytes *bytes;
  SoupMessageHeaders *headers = soup_server_message_get_response_headers (msg);

  if (method != SOUP_METHOD_GET && method != SOUP_METHOD_HEAD) {
    soup_message_headers_replace (headers, "Allow", "GET, HEAD");
    th_serve_http_error_page (msg, SOUP_STATUS_METHOD_NOT_ALLOWED, "Method not allowed",
                              "Files here are read with GET.");
    return;
  }
  file = th_serve_http_resolve (root, path);
  mapped = file ? g_mapped_file_new (file, FALSE, NULL) : NULL;
  if (!mapped) {
    th_serve_http_error_page (msg, SOUP_STATUS_NOT_FOUND, "Not found",
                              "There is no such page here.");
    return;
  }
  bytes = g_mapped_file_get_bytes (mapped);
  soup_message_headers_replace (headers, "Cache-Control", "no-cache");
  soup_message_headers_replace (headers, "X-Content-Type-Options", "nosniff");
  soup_message_headers_set_content_type (headers, th_serve_http_content_type (file), NULL);
  soup_message_body_append_bytes (soup_server_message_get_response_body (msg), bytes);
  g_bytes_unref (bytes);
  soup_server_message_set_status (msg, SOUP_STATUS_OK, NULL);
}

/* Answers MSG with STATUS and a page and closes its connection at once, before
 * the body: libsoup would read the whole body first (unless the client asked
 * "Expect: 100-continue"), which is what the limit is there to prevent. */
static void
refuse_now (SoupServerMessage *msg, guint status, const char *title, const char *text)
{
  g_autofree char *t = g_markup_escape_text (title, -1);
  g_autofree char *x = g_markup_escape_text (text, -1);
  g_autofree char *page = g_strdup_printf (
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<title>%s</title></head>\n<body><h1>%s</h1>\n<p>%s</p></body></html>\n", t, t, x);
  g_autofree char *response = g_strdup_printf (
      "HTTP/1.1 %u %s\r\nContent-Type: text/html; charset=utf-8\r\n"
      "Content-Length: %" G_GSIZE_FORMAT "\r\nConnection: close\r\n\r\n%s",
      status, soup_status_get_phrase (status), strlen (page), page);
  GIOStream *stream = soup_server_message_steal_connection (msg);

  if (!stream)
    return;
  g_output_stream_write_all (g_io_stream_get_output_stream (stream), response,
                             strlen (response), NULL, NULL, NULL);
  g_io_stream_close (stream, NULL, NULL);
  g_object_unref (stream);
}

static void
limit_body (SoupServer *server, SoupServerMessage *msg, const char *path, GHashTable *query,
            gpointer data)
{
  gsize max_body = GPOINTER_TO_SIZE (data);
  SoupMessageHeaders *h = soup_server_message_get_request_headers (msg);
  SoupEncoding enc = soup_message_headers_get_encoding (h);
  g_autofree char *text = NULL;

  if (enc == SOUP_ENCODING_CHUNKED || enc == SOUP_ENCODING_EOF) {
    refuse_now (msg, SOUP_STATUS_LENGTH_REQUIRED, "Length required",
                "Send a request body with a Content-Length.");
  } else if (enc == SOUP_ENCODING_CONTENT_LENGTH
             && (guint64) soup_message_headers_get_content_length (h) > max_body) {
    text = g_strdup_printf ("The request body is %" G_GINT64_FORMAT " bytes; this server "
                            "takes at most %" G_GSIZE_FORMAT " bytes (th-serve --max-body).",
                            soup_message_headers_get_content_length (h), max_body);
    refuse_now (msg, SOUP_STATUS_REQUEST_ENTITY_TOO_LARGE, "Request too large", text);
  }
}

void
th_serve_http_limit_bodies (SoupServer *server, gsize max_body)
{
  soup_server_add_early_handler (server, NULL, limit_body, GSIZE_TO_POINTER (max_body), NULL);
}

void
th_serve_http_limit_bodies_under (SoupServer *server, const char *path, gsize max_body)
{
  soup_server_add_early_handler (server, path, limit_body, GSIZE_TO_POINTER (max_body), NULL);
}

gboolean
th_serve_http_origin_ok (SoupServerMessage *msg)
{
  SoupMessageHeaders *h = soup_server_message_get_request_headers (msg);
  const char *origin = soup_message_headers_get_one (h, "Origin");
  const char *host = soup_message_headers_get_one (h, "Host");
  g_autoptr (GUri) uri = NULL;
  g_autofree char *origin_host = NULL, *bare = NULL;
  const char *ohost;

  if (!origin)
    return TRUE;
  uri = g_uri_parse (origin, G_URI_FLAGS_NONE, NULL);
  if (!uri || !host || !g_uri_get_host (uri)
      || (g_strcmp0 (g_uri_get_scheme (uri), "http") != 0
          && g_strcmp0 (g_uri_get_scheme (uri), "https") != 0))
    return FALSE;
  /* GUri gives an IPv6 host without its brackets; Host has them */
  ohost = g_uri_get_host (uri);
  bare = strchr (ohost, ':') ? g_strdup_printf ("[%s]", ohost) : g_strdup (ohost);
  origin_host = g_uri_get_port (uri) > 0 ? g_strdup_printf ("%s:%d", bare, g_uri_get_port (uri))
                                         : g_strdup (bare);
  return g_ascii_strcasecmp (origin_host, host) == 0;
}
