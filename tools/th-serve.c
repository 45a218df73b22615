/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve: the talking head live in a web browser over WebRTC.
 *
 *   th-serve [--listen 127.0.0.1:8080] [--database speaker.thdb] [--max-sessions N]
 *            [--stun stun://HOST:PORT] [--turing-dir DIR [--state-dir DIR]]
 *
 * An HTTP + WebSocket server (libsoup 3): "/" is the live page (its scripts and
 * styles come from this build, nothing from elsewhere), "/ws" the signalling of
 * one talking-head pipeline per browser tab (docs/th-serve.md), "/turing" the
 * Turing test when --turing-dir is given. */
#include <glib-unix.h>
#include <gst/gst.h>
#include <malloc.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "th-own-plugins.h"
#include "th-say-input.h"
#include "th-say-speaker.h"
#include "th-serve-http.h"
#include "th-serve-session.h"
#ifdef TH_SERVE_HAVE_TURING
#include "th-serve-turing.h"
#endif

#define DEFAULT_LISTEN "127.0.0.1:8080"
#define DEFAULT_MAX_BODY (64 * 1024)
#define DEFAULT_MAX_TEXT 2000     /* bytes of one "say": th-say --live's longest line */

typedef struct {
  char *listen, *database, *stun, *turing_dir, *state_dir, *video_codec;
  int max_sessions;
  gint64 max_body, max_text;
} Options;

typedef struct {
  char *static_dir;
  ThServeSessions *sessions;
  GMainLoop *loop;
} Server;

static void
options_clear (Options *o)
{
  g_free (o->listen);
  g_free (o->database);
  g_free (o->stun);
  g_free (o->turing_dir);
  g_free (o->state_dir);
  g_free (o->video_codec);
}

static int
usage_error (const char *message)
{
  fprintf (stderr, "th-serve: %s (th-serve --help)\n", message);
  return 2;
}

/* The pages: tools/serve beside this program in the build, else the installed ones. */
static char *
find_static_dir (void)
{
  g_autofree char *self = g_file_read_link ("/proc/self/exe", NULL);
  g_autofree char *dir = self ? g_path_get_dirname (self) : NULL;
  char *beside = dir ? g_build_filename (dir, "serve", NULL) : NULL;

  if (beside && g_file_test (beside, G_FILE_TEST_IS_DIR))
    return beside;
  g_free (beside);
  return g_strdup (TH_SERVE_DATA_DIR);
}

/* "ADDR:PORT" ("[::1]:8080" for IPv6) as a socket address, or NULL. */
static GSocketAddress *
parse_listen (const char *text)
{
  const char *colon = strrchr (text, ':');
  g_autofree char *host = NULL;
  char *end;
  guint64 port;
  GInetAddress *addr;
  GSocketAddress *sa;

  if (!colon || colon == text)
    return NULL;
  port = g_ascii_strtoull (colon + 1, &end, 10);
  if (*end || end == colon + 1 || port > 65535)
    return NULL;
  host = g_strndup (text, colon - text);
  if (host[0] == '[' && g_str_has_suffix (host, "]")) {
    memmove (host, host + 1, strlen (host));
    host[strlen (host) - 1] = '\0';
  }
  addr = g_inet_address_new_from_string (host);
  if (!addr)
    return NULL;
  sa = g_inet_socket_address_new (addr, (guint16) port);
  g_object_unref (addr);
  return sa;
}

static void
on_page (SoupServer *soup, SoupServerMessage *msg, const char *path, GHashTable *query,
         gpointer data)
{
  Server *s = data;

  if (g_str_equal (path, "/") || g_str_equal (path, "/index.html")) {
    /* a tab that would get no session learns it before it asks for one */
    if (th_serve_sessions_full (s->sessions)) {
      th_serve_http_error_page (msg, SOUP_STATUS_SERVICE_UNAVAILABLE, "Busy",
                                "Every talking head of this server is in use. "
                                "Please try again in a minute.");
      soup_message_headers_replace (soup_server_message_get_response_headers (msg),
                                    "Retry-After", "60");
      return;
    }
    path = "/index.html";
  }
  th_serve_http_serve_file (msg, s->static_dir, path);
}

/* /status: what a monitor (and the tests) see: sessions now, started, the
 * limit, frames sent per session. */
static void
on_status (SoupServer *soup, SoupServerMessage *msg, const char *path, GHashTable *query,
           gpointer data)
{
  Server *s = data;
  g_autofree char *json = th_serve_sessions_status_json (s->sessions);

  soup_server_message_set_status (msg, SOUP_STATUS_OK, NULL);
  soup_server_message_set_response (msg, "application/json", SOUP_MEMORY_COPY, json,
                                    strlen (json));
}

/* A WebSocket upgrade from another site's page is refused before it is accepted. */
static void
check_origin (SoupServer *soup, SoupServerMessage *msg, const char *path, GHashTable *query,
              gpointer data)
{
  if (!th_serve_http_origin_ok (msg))
    th_serve_http_error_page (msg, SOUP_STATUS_FORBIDDEN, "Forbidden",
                              "WebSocket connections are accepted from this server's own "
                              "pages only (Origin).");
}

static gboolean
on_quit_signal (gpointer data)
{
  g_main_loop_quit (((Server *) data)->loop);
  return G_SOURCE_CONTINUE;
}

static gboolean
check_options (Options *o, GSocketAddress **address)
{
  g_autoptr (GError) error = NULL;

  *address = parse_listen (o->listen);
  if (!*address) {
    fprintf (stderr, "th-serve: --listen “%s” is not ADDRESS:PORT (127.0.0.1:8080, "
             "[::1]:8080, 0.0.0.0:0 for any free port)\n", o->listen);
    return FALSE;
  }
  if (o->max_sessions < 1 || o->max_sessions > 256) {
    fprintf (stderr, "th-serve: --max-sessions must be 1..256\n");
    return FALSE;
  }
  if (o->max_body < 1024 || o->max_body > 64 * 1024 * 1024) {
    fprintf (stderr, "th-serve: --max-body must be 1024..67108864 bytes\n");
    return FALSE;
  }
  if (o->max_text < 1 || o->max_text > 1000000) {
    fprintf (stderr, "th-serve: --max-text must be 1..1000000 bytes\n");
    return FALSE;
  }
  if (!g_str_equal (o->video_codec, "h264") && !g_str_equal (o->video_codec, "vp8")) {
    fprintf (stderr, "th-serve: --video-codec “%s”: use h264 or vp8\n", o->video_codec);
    return FALSE;
  }
  if (o->stun && !g_str_has_prefix (o->stun, "stun://")) {
    fprintf (stderr, "th-serve: --stun “%s” is no stun://HOST:PORT URI\n", o->stun);
    return FALSE;
  }
#ifndef TH_SERVE_HAVE_TURING
  if (o->turing_dir) {
    fprintf (stderr, "th-serve: this build has no Turing test (SQLite was missing)\n");
    return FALSE;
  }
#endif
  return TRUE;
}

static int
serve (Options *o, GSocketAddress *address)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (SoupServer) soup = soup_server_new ("server-header", "th-serve", NULL);
  Server s = { .static_dir = find_static_dir (), .loop = g_main_loop_new (NULL, FALSE) };
  ThServeSessionConfig config = {
    .stun_server = o->stun, .video_codec = o->video_codec,
    .max_sessions = (guint) o->max_sessions, .max_text = (gsize) o->max_text,
  };
  g_autofree char *database = NULL;
  GSList *uris;
  guint sig[2];
  int status = 0;

  if (o->database) {
    if (!th_say_check_database (o->database, &error)) {
      fprintf (stderr, "th-serve: %s\n", error->message);
      return 1;
    }
    database = g_strdup (o->database);
  } else if (!(database = th_say_default_speaker (&error))) {
    fprintf (stderr, "th-serve: no default speaker: %s\n", error->message);
    return 1;
  }
  config.database = database;
  s.sessions = th_serve_sessions_new (&config);

  th_serve_http_limit_bodies (soup, (gsize) o->max_body);
  soup_server_add_early_handler (soup, "/ws", check_origin, NULL, NULL);
  th_serve_sessions_attach (s.sessions, soup, "/ws");
  soup_server_add_handler (soup, "/status", on_status, &s, NULL);
  soup_server_add_handler (soup, "/", on_page, &s, NULL);
#ifdef TH_SERVE_HAVE_TURING
  g_autofree char *token = NULL;
  if (o->turing_dir) {
    ThServeTuringOptions topts = {
      .turing_dir = o->turing_dir, .state_dir = o->state_dir ? o->state_dir : o->turing_dir,
      .static_dir = s.static_dir, .max_body = (gsize) o->max_body,
    };
    token = th_serve_http_new_token ();
    topts.results_token = token;
    if (!th_serve_turing_attach (soup, &topts, &error)) {
      fprintf (stderr, "th-serve: the Turing test: %s\n", error->message);
      status = 1;
      goto out;
    }
  }
#endif
  if (!soup_server_listen (soup, address, 0, &error)) {
    fprintf (stderr, "th-serve: cannot listen on %s: %s\n", o->listen, error->message);
    status = 1;
    goto out;
  }
  uris = soup_server_get_uris (soup);
  for (GSList *u = uris; u; u = u->next) {
    g_autofree char *text = g_uri_to_string (u->data);
    printf ("th-serve: open %s\n", text);
#ifdef TH_SERVE_HAVE_TURING
    if (token)
      printf ("th-serve: Turing test %sturing/, results %sturing/results?token=%s\n", text,
              text, token);
#endif
  }
  g_slist_free_full (uris, (GDestroyNotify) g_uri_unref);
  fflush (stdout);

  sig[0] = g_unix_signal_add (SIGINT, on_quit_signal, &s);
  sig[1] = g_unix_signal_add (SIGTERM, on_quit_signal, &s);
  g_main_loop_run (s.loop);
  g_source_remove (sig[0]);
  g_source_remove (sig[1]);
  soup_server_disconnect (soup);
out:
  th_serve_sessions_free (s.sessions);
#ifdef TH_SERVE_HAVE_TURING
  th_serve_turing_detach ();
#endif
  g_main_loop_unref (s.loop);
  g_free (s.static_dir);
  return status;
}

int
main (int argc, char **argv)
{
  Options o = { .max_sessions = 0, .max_body = DEFAULT_MAX_BODY, .max_text = DEFAULT_MAX_TEXT };
  GOptionEntry entries[] = {
    { "listen", 0, 0, G_OPTION_ARG_STRING, &o.listen,
      "Address and port to serve on (default " DEFAULT_LISTEN "; port 0: any free one)",
      "ADDR:PORT" },
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &o.database,
      "Speaker database (default: the default speaker)", "FILE" },
    { "max-sessions", 0, 0, G_OPTION_ARG_INT, &o.max_sessions,
      "Talking heads at once (default: two per CPU core)", "N" },
    { "stun", 0, 0, G_OPTION_ARG_STRING, &o.stun,
      "STUN server for peers beyond the LAN (default: none)", "stun://HOST:PORT" },
    { "video-codec", 0, 0, G_OPTION_ARG_STRING, &o.video_codec,
      "h264 (default; constrained baseline) or vp8", "CODEC" },
    { "max-body", 0, 0, G_OPTION_ARG_INT64, &o.max_body,
      "Largest request body in bytes (default 65536; larger: 413)", "BYTES" },
    { "max-text", 0, 0, G_OPTION_ARG_INT64, &o.max_text,
      "Longest text of one utterance in bytes (default 2000)", "BYTES" },
    { "turing-dir", 0, 0, G_OPTION_ARG_FILENAME, &o.turing_dir,
      "Clips and manifest of the Turing test at /turing", "DIR" },
    { "state-dir", 0, 0, G_OPTION_ARG_FILENAME, &o.state_dir,
      "Where the Turing test keeps its answers (default: --turing-dir)", "DIR" },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("- the talking head in a web browser");
  g_autoptr (GError) error = NULL;
  GSocketAddress *address = NULL;
  int status;

#ifdef TH_SERVE_HAVE_TURING
  for (int i = 1; i < argc; i++)
    if (g_str_equal (argv[i], "--make-turing-set"))
      return th_serve_turing_make_set_main (argc, argv);
#endif
  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  g_option_context_set_description (ctx,
      "Open the printed address in a browser: the live page, the Turing test at /turing.\n"
      "Exit status: 0 stopped (SIGINT, SIGTERM), 1 failed, 2 the command line is wrong.");
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    status = usage_error (error->message);
    options_clear (&o);
    return status;
  }
  if (argc > 1) {
    options_clear (&o);
    return usage_error ("unexpected arguments");
  }
  if (!o.listen)
    o.listen = g_strdup (DEFAULT_LISTEN);
  if (!o.video_codec)
    o.video_codec = g_strdup ("h264");
  /* a speaking session at 640x480 takes about 30 % of a core (tools/bench-serve.py):
   * two per core keep 25 fps with room for the rest of the machine */
  if (o.max_sessions == 0)
    o.max_sessions = (int) MIN (256, 2 * MAX (1, g_get_num_processors ()));
  if (!check_options (&o, &address)) {
    g_clear_object (&address);
    options_clear (&o);
    return 2;
  }
  /* every session starts and ends a dozen threads; glibc's arena per thread would
   * keep the memory of ended ones (RSS grew 120 KiB per connect/leave, 30 KiB
   * with two arenas) */
  mallopt (M_ARENA_MAX, 2);
  th_use_own_plugins ();
  status = serve (&o, address);
  g_object_unref (address);
  options_clear (&o);
  return status;
}
