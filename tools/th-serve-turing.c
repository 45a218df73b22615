/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing.c: the web Turing test of th-serve (see th-serve-turing.h and
 * docs/turing.md).
 *
 *   GET  /turing                  the page (tools/serve/turing.html); sets the viewer's session cookie
 *   GET  /turing/next             the viewer's next clip: {"clip", "url", "answered", "total"} or {"done": true}
 *   GET  /turing/clip/ID          a clip of the manifest, by id only (no path reaches the file system)
 *   POST /turing/answer           {"clip": ID, "answer": "real"|"synthetic"}: 200 only once committed
 *   GET  /turing/results[.json]?token=T   the table (HTML or JSON); 403 without the right token
 *
 * The order of a viewer's clips is random per viewer and needs no memory: the clips
 * sorted by an HMAC of their id keyed with the session, the next one being the first
 * the store has no answer for. So a restarted server (after a kill -9) continues
 * every viewer where the store says they were.
 */
#include <errno.h>
#include <json-glib/json-glib.h>
#include <stdlib.h>
#include <string.h>

#include "th-serve-http.h"
#include "th-serve-turing-manifest.h"
#include "th-serve-turing-results.h"
#include "th-serve-turing.h"
#include "th-turing-stats.h"
#include "th-turing-store.h"

#define COOKIE "th_turing"
#define STORE_NAME "turing-answers.sqlite"

typedef struct {
  ThTuringManifest *manifest;
  ThTuringStore *store;
  char *token;
  char *static_dir;
} Turing;

static Turing *turing;

static void
send_json (SoupServerMessage *msg, guint status, JsonBuilder *b)
{
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = json_builder_get_root (b);
  gsize len;
  char *text;
  json_generator_set_root (gen, root);
  text = json_generator_to_data (gen, &len);
  soup_message_headers_replace (soup_server_message_get_response_headers (msg), "Cache-Control",
                                "no-store");
  soup_server_message_set_status (msg, status, NULL);
  soup_server_message_set_response (msg, "application/json", SOUP_MEMORY_TAKE, text, len);
}

static void
send_error (SoupServerMessage *msg, guint status, const char *text)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "error");
  json_builder_add_string_value (b, text);
  json_builder_end_object (b);
  send_json (msg, status, b);
}

/* The session of the request's cookie, or NULL. */
static char *
request_session (SoupServerMessage *msg)
{
  const char *header = soup_message_headers_get_list (
      soup_server_message_get_request_headers (msg), "Cookie");
  GHashTable *params;
  char *session = NULL;
  if (!header)
    return NULL;
  params = soup_header_parse_semi_param_list (header);
  if (params) {
    const char *v = g_hash_table_lookup (params, COOKIE);
    if (v && th_turing_id_valid (v))
      session = g_strdup (v);
    soup_header_free_param_list (params);
  }
  return session;
}

/* The request's session, or a new one set as the cookie of the response. */
static char *
ensure_session (SoupServerMessage *msg)
{
  char *session = request_session (msg);
  g_autofree char *cookie = NULL;
  if (session)
    return session;
  session = th_serve_http_new_token ();
  cookie = g_strdup_printf (COOKIE "=%s; Path=/turing; HttpOnly; SameSite=Strict; Max-Age=31536000",
                            session);
  soup_message_headers_append (soup_server_message_get_response_headers (msg), "Set-Cookie",
                               cookie);
  return session;
}

typedef struct {
  const ThTuringClip *clip;
  char *key;
} Ordered;

static int
compare_ordered (gconstpointer a, gconstpointer b)
{
  return strcmp (((const Ordered *) a)->key, ((const Ordered *) b)->key);
}

/* The viewer's next clip (NULL: all answered); *ANSWERED: how many are. */
static const ThTuringClip *
next_clip (const char *session, guint *answered, GError **error)
{
  g_autoptr (GPtrArray) mine = th_turing_store_list (turing->store, session, error);
  g_autoptr (GHashTable) done = g_hash_table_new (g_str_hash, g_str_equal);
  GPtrArray *clips = turing->manifest->clips;
  g_autofree Ordered *order = g_new0 (Ordered, MAX (clips->len, 1));
  const ThTuringClip *next = NULL;
  if (!mine)
    return NULL;
  for (guint i = 0; i < mine->len; i++) {
    const ThTuringAnswer *a = g_ptr_array_index (mine, i);
    /* answers to clips no longer in the manifest do not count */
    if (th_turing_manifest_find (turing->manifest, a->clip))
      g_hash_table_add (done, a->clip);
  }
  *answered = g_hash_table_size (done);
  for (guint i = 0; i < clips->len; i++) {
    order[i].clip = g_ptr_array_index (clips, i);
    order[i].key = g_compute_hmac_for_string (G_CHECKSUM_SHA256, (const guchar *) session,
                                              strlen (session), order[i].clip->id, -1);
  }
  qsort (order, clips->len, sizeof *order, compare_ordered);
  for (guint i = 0; i < clips->len; i++) {
    if (!next && !g_hash_table_contains (done, order[i].clip->id))
      next = order[i].clip;
    g_free (order[i].key);
  }
  return next;
}

static void
on_next (SoupServerMessage *msg)
{
  g_autofree char *session = ensure_session (msg);
  g_autoptr (GError) error = NULL;
  g_autoptr (JsonBuilder) b = json_builder_new ();
  guint answered = 0;
  const ThTuringClip *clip = next_clip (session, &answered, &error);
  if (error) {
    send_error (msg, SOUP_STATUS_SERVICE_UNAVAILABLE, error->message);
    return;
  }
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "done");
  json_builder_add_boolean_value (b, clip == NULL);
  json_builder_set_member_name (b, "answered");
  json_builder_add_int_value (b, answered);
  json_builder_set_member_name (b, "total");
  json_builder_add_int_value (b, turing->manifest->clips->len);
  if (clip) {
    g_autofree char *url = g_strconcat ("/turing/clip/", clip->id, NULL);
    json_builder_set_member_name (b, "clip");
    json_builder_add_string_value (b, clip->id);
    json_builder_set_member_name (b, "url");
    json_builder_add_string_value (b, url);
  }
  json_builder_end_object (b);
  send_json (msg, SOUP_STATUS_OK, b);
}

static void
on_answer (SoupServerMessage *msg)
{
  g_autofree char *session = request_session (msg);
  g_autoptr (GBytes) bytes = NULL;
  g_autoptr (JsonParser) parser = json_parser_new ();
  g_autoptr (GError) error = NULL;
  g_autoptr (JsonBuilder) b = json_builder_new ();
  JsonObject *o = NULL;
  const char *clip_id = NULL, *answer_name = NULL;
  const ThTuringClip *clip;
  ThTuringAnswer a = { 0 };
  ThTuringClass stored;
  gboolean was_new;
  guint answered = 0;

  if (soup_server_message_get_method (msg) != SOUP_METHOD_POST) {
    soup_message_headers_replace (soup_server_message_get_response_headers (msg), "Allow", "POST");
    send_error (msg, SOUP_STATUS_METHOD_NOT_ALLOWED, "answers are sent with POST");
    return;
  }
  /* a page of another site cannot answer for the viewer (the cookie is SameSite too) */
  if (!th_serve_http_origin_ok (msg)) {
    send_error (msg, SOUP_STATUS_FORBIDDEN, "answers only from this server's own page");
    return;
  }
  if (!session) {
    send_error (msg, SOUP_STATUS_BAD_REQUEST, "no session: open /turing first");
    return;
  }
  bytes = soup_message_body_flatten (soup_server_message_get_request_body (msg));
  if (json_parser_load_from_data (parser, g_bytes_get_data (bytes, NULL), g_bytes_get_size (bytes),
                                  NULL)
      && JSON_NODE_HOLDS_OBJECT (json_parser_get_root (parser)))
    o = json_node_get_object (json_parser_get_root (parser));
  if (o && json_object_has_member (o, "clip")
      && JSON_NODE_HOLDS_VALUE (json_object_get_member (o, "clip"))
      && json_node_get_value_type (json_object_get_member (o, "clip")) == G_TYPE_STRING)
    clip_id = json_object_get_string_member (o, "clip");
  if (o && json_object_has_member (o, "answer")
      && JSON_NODE_HOLDS_VALUE (json_object_get_member (o, "answer"))
      && json_node_get_value_type (json_object_get_member (o, "answer")) == G_TYPE_STRING)
    answer_name = json_object_get_string_member (o, "answer");
  if (!clip_id || !answer_name) {
    send_error (msg, SOUP_STATUS_BAD_REQUEST,
                "expected JSON {\"clip\": ID, \"answer\": \"real\" or \"synthetic\"}");
    return;
  }
  clip = th_turing_manifest_find (turing->manifest, clip_id);
  if (!clip) {
    send_error (msg, SOUP_STATUS_BAD_REQUEST, "no such clip in this test");
    return;
  }
  if (!th_turing_class_from_name (answer_name, &a.answer)) {
    send_error (msg, SOUP_STATUS_BAD_REQUEST, "\"answer\" must be \"real\" or \"synthetic\"");
    return;
  }
  a.session = session;
  a.clip = clip->id;
  a.truth = clip->truth;
  a.time_us = g_get_real_time ();
  /* the acknowledgement below is sent only after the COMMIT returned */
  if (!th_turing_store_add (turing->store, &a, &was_new, &stored, &error)) {
    g_printerr ("th-serve: the Turing test: %s\n", error->message);
    send_error (msg, SOUP_STATUS_SERVICE_UNAVAILABLE, "the answer could not be stored: try again");
    return;
  }
  next_clip (session, &answered, NULL);
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "stored");
  json_builder_add_boolean_value (b, TRUE);
  json_builder_set_member_name (b, "clip");
  json_builder_add_string_value (b, clip->id);
  json_builder_set_member_name (b, "answer");
  json_builder_add_string_value (b, th_turing_class_name (stored));
  json_builder_set_member_name (b, "first");
  json_builder_add_boolean_value (b, was_new);
  json_builder_set_member_name (b, "answered");
  json_builder_add_int_value (b, answered);
  json_builder_set_member_name (b, "total");
  json_builder_add_int_value (b, turing->manifest->clips->len);
  json_builder_end_object (b);
  send_json (msg, SOUP_STATUS_OK, b);
}

static void
on_clip (SoupServerMessage *msg, const char *id)
{
  const ThTuringClip *clip = th_turing_manifest_find (turing->manifest, id);
  g_autofree char *request = NULL;
  if (!clip) {
    th_serve_http_error_page (msg, SOUP_STATUS_NOT_FOUND, "Not found", "There is no such clip.");
    return;
  }
  request = g_strconcat ("/", clip->file, NULL);
  th_serve_http_serve_file (msg, turing->manifest->dir, request);
}

static void
on_results (SoupServerMessage *msg, GHashTable *query, gboolean json)
{
  const char *given = query ? g_hash_table_lookup (query, "token") : NULL;
  SoupMessageHeaders *h = soup_server_message_get_response_headers (msg);
  g_autoptr (GError) error = NULL;
  g_autoptr (GPtrArray) answers = NULL;
  g_autoptr (ThTuringStats) stats = NULL;
  char *text;
  /* the token is in the URL: keep it out of caches and of other sites' logs */
  soup_message_headers_replace (h, "Cache-Control", "no-store");
  soup_message_headers_replace (h, "Referrer-Policy", "no-referrer");
  if (!th_serve_http_secret_equal (given, turing->token)) {
    if (json)
      send_error (msg, SOUP_STATUS_FORBIDDEN, "wrong or missing token (th-serve prints it at start)");
    else
      th_serve_http_error_page (msg, SOUP_STATUS_FORBIDDEN, "Forbidden",
                                "The results need the token that th-serve printed at start.");
    return;
  }
  answers = th_turing_store_list (turing->store, NULL, &error);
  if (!answers) {
    send_error (msg, SOUP_STATUS_SERVICE_UNAVAILABLE, error->message);
    return;
  }
  stats = th_turing_stats_compute ((ThTuringAnswer *const *) answers->pdata, answers->len);
  if (json) {
    text = th_serve_turing_results_json (stats, answers, turing->manifest);
    soup_server_message_set_response (msg, "application/json", SOUP_MEMORY_TAKE, text,
                                      strlen (text));
  } else {
    text = th_serve_turing_results_html (stats, turing->manifest, turing->token);
    soup_server_message_set_response (msg, "text/html; charset=utf-8", SOUP_MEMORY_TAKE, text,
                                      strlen (text));
  }
  soup_server_message_set_status (msg, SOUP_STATUS_OK, NULL);
}

static void
on_turing (SoupServer *server, SoupServerMessage *msg, const char *path, GHashTable *query,
           gpointer data)
{
  const char *method = soup_server_message_get_method (msg);
  gboolean read = method == SOUP_METHOD_GET || method == SOUP_METHOD_HEAD;
  if (g_str_equal (path, "/turing/answer")) {
    on_answer (msg);
    return;
  }
  if (!read) {
    soup_message_headers_replace (soup_server_message_get_response_headers (msg), "Allow",
                                  "GET, HEAD");
    th_serve_http_error_page (msg, SOUP_STATUS_METHOD_NOT_ALLOWED, "Method not allowed",
                              "Pages here are read with GET.");
  } else if (!g_str_equal (path, "/turing") && !g_str_has_prefix (path, "/turing/")) {
    /* libsoup hands every path that starts with "/turing" here: /turing.js and
     * /turing.css are static files like the others */
    th_serve_http_serve_file (msg, turing->static_dir, path);
  } else if (g_str_equal (path, "/turing") || g_str_equal (path, "/turing/")) {
    g_autofree char *session = ensure_session (msg);
    th_serve_http_serve_file (msg, turing->static_dir, "/turing.html");
  } else if (g_str_equal (path, "/turing/next")) {
    on_next (msg);
  } else if (g_str_has_prefix (path, "/turing/clip/")) {
    on_clip (msg, path + strlen ("/turing/clip/"));
  } else if (g_str_equal (path, "/turing/results")) {
    on_results (msg, query, FALSE);
  } else if (g_str_equal (path, "/turing/results.json")) {
    on_results (msg, query, TRUE);
  } else {
    th_serve_http_error_page (msg, SOUP_STATUS_NOT_FOUND, "Not found", "There is no such page here.");
  }
}

gboolean
th_serve_turing_attach (SoupServer *server, const ThServeTuringOptions *opts, GError **error)
{
  g_autoptr (ThTuringManifest) manifest = NULL;
  g_autoptr (ThTuringStore) store = NULL;
  g_autofree char *store_path = NULL;
  g_return_val_if_fail (turing == NULL, FALSE);
  manifest = th_turing_manifest_load (opts->turing_dir, error);
  if (!manifest)
    return FALSE;
  if (g_mkdir_with_parents (opts->state_dir, 0700) != 0) {
    g_set_error (error, G_FILE_ERROR, g_file_error_from_errno (errno), "cannot create %s: %s",
                 opts->state_dir, g_strerror (errno));
    return FALSE;
  }
  store_path = g_build_filename (opts->state_dir, STORE_NAME, NULL);
  store = th_turing_store_open (store_path, error);
  if (!store)
    return FALSE;
  turing = g_new0 (Turing, 1);
  turing->manifest = g_steal_pointer (&manifest);
  turing->store = g_steal_pointer (&store);
  turing->token = g_strdup (opts->results_token);
  turing->static_dir = g_strdup (opts->static_dir);
  th_serve_http_limit_bodies_under (server, "/turing", opts->max_body);
  soup_server_add_handler (server, "/turing", on_turing, NULL, NULL);
  return TRUE;
}

void
th_serve_turing_detach (void)
{
  if (!turing)
    return;
  th_turing_manifest_free (turing->manifest);
  th_turing_store_free (turing->store);
  g_free (turing->token);
  g_free (turing->static_dir);
  g_clear_pointer (&turing, g_free);
}
