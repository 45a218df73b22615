/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* test-serve-http-rules.c: th-serve's security helpers (tools/th-serve-http.c)
 * on their own: the static file resolver against traversal and links that lead
 * out, the constant-time comparison, the tokens. */
#include <glib/gstdio.h>
#include <string.h>
#include <unistd.h>

#include "th-serve-http.h"

typedef struct {
  char *top, *root;
} Tree;

/* TOP/root: a.html, sub/b.js, .hidden, link-in -> a.html, link-out -> TOP/secret,
 * link-sibling -> TOP/root2/c.html (root2 shares root's name as a prefix). */
static void
tree_setup (Tree *t, gconstpointer data)
{
  g_autofree char *secret = NULL, *sibling = NULL, *sub = NULL, *root2 = NULL;
  g_autofree char *in = NULL, *out = NULL, *sib = NULL;

  t->top = g_dir_make_tmp ("th-serve-rules-XXXXXX", NULL);
  g_assert_nonnull (t->top);
  t->root = g_build_filename (t->top, "root", NULL);
  sub = g_build_filename (t->root, "sub", NULL);
  root2 = g_build_filename (t->top, "root2", NULL);
  g_assert_cmpint (g_mkdir_with_parents (sub, 0700), ==, 0);
  g_assert_cmpint (g_mkdir (root2, 0700), ==, 0);
  secret = g_build_filename (t->top, "secret", NULL);
  sibling = g_build_filename (root2, "c.html", NULL);
  {
    struct { const char *dir, *name, *text; } files[] = {
      { t->root, "a.html", "<p>a</p>" }, { sub, "b.js", "b();" }, { t->root, ".hidden", "h" },
      { t->top, "secret", "root:x:0:0" }, { root2, "c.html", "c" },
    };
    for (gsize i = 0; i < G_N_ELEMENTS (files); i++) {
      g_autofree char *p = g_build_filename (files[i].dir, files[i].name, NULL);
      g_assert_true (g_file_set_contents (p, files[i].text, -1, NULL));
    }
  }
  in = g_build_filename (t->root, "link-in", NULL);
  out = g_build_filename (t->root, "link-out", NULL);
  sib = g_build_filename (t->root, "link-sibling", NULL);
  g_assert_cmpint (symlink ("a.html", in), ==, 0);
  g_assert_cmpint (symlink (secret, out), ==, 0);
  g_assert_cmpint (symlink (sibling, sib), ==, 0);
}

static gboolean
remove_tree (const char *path)
{
  g_autoptr (GDir) dir = g_dir_open (path, 0, NULL);
  const char *name;

  while (dir && (name = g_dir_read_name (dir))) {
    g_autofree char *p = g_build_filename (path, name, NULL);
    if (g_file_test (p, G_FILE_TEST_IS_DIR) && !g_file_test (p, G_FILE_TEST_IS_SYMLINK))
      remove_tree (p);
    else
      g_unlink (p);
  }
  return g_rmdir (path) == 0;
}

static void
tree_teardown (Tree *t, gconstpointer data)
{
  remove_tree (t->top);
  g_free (t->root);
  g_free (t->top);
}

static void
expect_file (Tree *t, const char *path, const char *relative)
{
  g_autofree char *got = th_serve_http_resolve (t->root, path);
  g_autofree char *real_root = realpath (t->root, NULL);
  g_autofree char *want = g_build_filename (real_root, relative, NULL);
  g_assert_cmpstr (got, ==, want);
}

static void
expect_refused (Tree *t, const char *path)
{
  g_autofree char *got = th_serve_http_resolve (t->root, path);
  if (got)
    g_error ("%s resolved to %s: it must be refused", path, got);
}

static void
test_resolve (Tree *t, gconstpointer data)
{
  expect_file (t, "/a.html", "a.html");
  expect_file (t, "/sub/b.js", "sub/b.js");
  expect_file (t, "//sub//b.js", "sub/b.js");
  expect_file (t, "/%61.html", "a.html");          /* percent-encoded letters */
}

static void
test_refused (Tree *t, gconstpointer data)
{
  const char *bad[] = {
    "/../secret", "/sub/../../secret", "/%2e%2e/secret", "/%2E%2E/secret",
    "/sub/%2e%2e/a.html", "/./a.html", "/.hidden", "/sub/..", "/..%5csecret",
    "/a.html%00.js", "/link-out", "/link-sibling", "/sub", "/", "", "a.html",
    "/nothing.html", "/sub\\..\\..\\secret",
    "/sub%2Fb.js", "/sub%2F..%2F..%2Fsecret",      /* an encoded slash is no separator */
  };
  for (gsize i = 0; i < G_N_ELEMENTS (bad); i++)
    expect_refused (t, bad[i]);
  /* a link that stays inside is served as what it points to */
  expect_file (t, "/link-in", "a.html");
  expect_refused (t, NULL);
}

static void
test_secret_equal (void)
{
  g_assert_true (th_serve_http_secret_equal ("0123abcd", "0123abcd"));
  g_assert_false (th_serve_http_secret_equal ("0123abce", "0123abcd"));
  g_assert_false (th_serve_http_secret_equal ("0123abc", "0123abcd"));
  g_assert_false (th_serve_http_secret_equal ("0123abcde", "0123abcd"));
  g_assert_false (th_serve_http_secret_equal ("", "0123abcd"));
  g_assert_false (th_serve_http_secret_equal (NULL, "0123abcd"));
  g_assert_false (th_serve_http_secret_equal ("x", NULL));
  g_assert_false (th_serve_http_secret_equal ("Xyz", "xyz"));
}

static void
test_token (void)
{
  g_autofree char *a = th_serve_http_new_token ();
  g_autofree char *b = th_serve_http_new_token ();

  g_assert_cmpuint (strlen (a), ==, 32);
  for (const char *p = a; *p; p++)
    g_assert_true (g_ascii_isxdigit (*p));
  g_assert_cmpstr (a, !=, b);
}

static void
test_content_type (void)
{
  g_assert_cmpstr (th_serve_http_content_type ("/x/index.html"), ==, "text/html; charset=utf-8");
  g_assert_cmpstr (th_serve_http_content_type ("a.js"), ==, "text/javascript; charset=utf-8");
  g_assert_cmpstr (th_serve_http_content_type ("clip.mp4"), ==, "video/mp4");
  g_assert_cmpstr (th_serve_http_content_type ("x.exe"), ==, "application/octet-stream");
}

int
main (int argc, char **argv)
{
  g_test_init (&argc, &argv, NULL);
  g_test_add ("/serve-http/resolve", Tree, NULL, tree_setup, test_resolve, tree_teardown);
  g_test_add ("/serve-http/refused", Tree, NULL, tree_setup, test_refused, tree_teardown);
  g_test_add_func ("/serve-http/secret-equal", test_secret_equal);
  g_test_add_func ("/serve-http/token", test_token);
  g_test_add_func ("/serve-http/content-type", test_content_type);
  return g_test_run ();
}
