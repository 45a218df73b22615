/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing.h: the web Turing test of th-serve (/turing), the interface
 * between th-serve's core (tools/th-serve.c) and the Turing test
 * (tools/th-serve-turing*.c).
 *
 * th-serve calls th_serve_turing_attach once, before it listens, when it is given
 * --turing-dir; everything under /turing is then the Turing test's. The request
 * size limit (413) is applied by th-serve before any handler runs
 * (th-serve-http.h); handlers use th-serve-http.h for their static files, error
 * pages and the token check. */
#pragma once

#include <libsoup/soup.h>

G_BEGIN_DECLS

typedef struct {
  const char *turing_dir;     /* --turing-dir: the clips and their manifest */
  const char *state_dir;      /* --state-dir: where the SQLite database (WAL) lives */
  const char *results_token;  /* /turing/results?token=...: random, printed at start */
  const char *static_dir;     /* the build's (or installation's) tools/serve folder */
  gsize max_body;             /* --max-body: the largest request body, bytes */
} ThServeTuringOptions;

/* Adds the handlers of /turing to SERVER. FALSE with an error (a bad manifest, a
 * database that cannot be opened) that th-serve prints before it exits 1. */
gboolean th_serve_turing_attach (SoupServer *server, const ThServeTuringOptions *opts,
                                 GError **error);

/* Closes what attach opened (the SQLite database) at a clean exit (SIGINT,
 * SIGTERM). Safe to call when attach was never called. */
void th_serve_turing_detach (void);

/* `th-serve --make-turing-set ...`: th-serve hands its whole command line over
 * when --make-turing-set is on it; returns the exit status (0 done, 1 failed,
 * 2 the command line is wrong). */
int th_serve_turing_make_set_main (int argc, char **argv);

G_END_DECLS
