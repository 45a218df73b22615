/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-train and th-eval end to end on a small random database: the same seed gives
 * the same front, a resumed run the front of an uninterrupted one, --store stores
 * the chosen weights, and bad input (no held-out sentences, another frame rate,
 * weights out of range, a state of other options) gives clear errors.
 * TH_TRAIN and TH_EVAL name the programs. */
#include <glib/gstdio.h>
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>

#include "th-check.h"
#include "th-db.h"

static char *dir;
static char *db_path;    /* 4000 units, 5 held-out sentences: 4 training, 1 validation */
static char *plain_path; /* none held out */

static void
setup (void)
{
  ThDbRandomOptions o;
  g_autoptr (ThDbWriter) w = NULL;
  dir = g_dir_make_tmp ("test-train-XXXXXX", NULL);
  db_path = g_build_filename (dir, "random.thdb", NULL);
  plain_path = g_build_filename (dir, "plain.thdb", NULL);
  ck_assert (th_db_write_random (db_path, 4000, 23, NULL));
  th_db_random_options_init (&o, 600, 24);
  o.held_out_every = 0;
  w = th_db_writer_new_random (&o);
  ck_assert (th_db_writer_write (w, plain_path, NULL));
}

static void
teardown (void)
{
  g_autoptr (GDir) d = g_dir_open (dir, 0, NULL);
  const char *name;
  while (d && (name = g_dir_read_name (d))) {
    g_autofree char *p = g_build_filename (dir, name, NULL);
    g_unlink (p);
  }
  g_rmdir (dir);
  g_clear_pointer (&db_path, g_free);
  g_clear_pointer (&plain_path, g_free);
  g_clear_pointer (&dir, g_free);
}

/* Runs PROGRAM (env var name) with ARGS (NULL-terminated); returns the exit status,
 * stdout + stderr in *OUT. */
static int
run (const char *program, char **out, ...)
{
  g_autoptr (GPtrArray) argv = g_ptr_array_new ();
  g_autofree char *so = NULL;
  g_autofree char *se = NULL;
  g_autoptr (GError) e = NULL;
  const char *exe = g_getenv (program);
  const char *a;
  int status;
  va_list ap;

  ck_assert_msg (exe != NULL, "%s is not set", program);
  g_ptr_array_add (argv, (char *) exe);
  va_start (ap, out);
  while ((a = va_arg (ap, const char *)))
    g_ptr_array_add (argv, (char *) a);
  va_end (ap);
  g_ptr_array_add (argv, NULL);
  ck_assert_msg (g_spawn_sync (NULL, (char **) argv->pdata, NULL, G_SPAWN_DEFAULT, NULL, NULL, &so,
                               &se, &status, &e), "%s", e ? e->message : "");
  if (out)
    *out = g_strconcat (so, se, NULL);
  return g_spawn_check_wait_status (status, NULL) ? 0 : (WIFEXITED (status) ? WEXITSTATUS (status) : -1);
}

static char *
path_in (const char *name)
{
  return g_build_filename (dir, name, NULL);
}

static char *
read_text (const char *path)
{
  char *s = NULL;
  ck_assert_msg (g_file_get_contents (path, &s, NULL, NULL), "cannot read %s", path);
  return s;
}

#define TRAIN_ARGS "--grid", "3", "--children", "4", "-q"

START_TEST (test_same_seed)
{
  g_autofree char *a = path_in ("a.csv");
  g_autofree char *b = path_in ("b.csv");
  g_autofree char *c = path_in ("c.csv");
  g_autofree char *out = NULL;
  g_autofree char *ta = NULL;
  g_autofree char *tb = NULL;
  g_autofree char *tc = NULL;

  ck_assert_msg (run ("TH_TRAIN", &out, db_path, "-o", a, "--seed", "9", "--max-generations", "4",
                      TRAIN_ARGS, NULL) == 0, "%s", out);
  ck_assert (strstr (out, "validation similarity: chosen") != NULL);
  g_clear_pointer (&out, g_free);
  /* one thread or two: the same */
  ck_assert_msg (run ("TH_TRAIN", &out, db_path, "-o", b, "--seed", "9", "--max-generations", "4",
                      "--jobs", "1", TRAIN_ARGS, NULL) == 0, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert_msg (run ("TH_TRAIN", &out, db_path, "-o", c, "--seed", "10", "--max-generations", "4",
                      TRAIN_ARGS, NULL) == 0, "%s", out);
  ta = read_text (a);
  tb = read_text (b);
  tc = read_text (c);
  ck_assert_str_eq (ta, tb);
  ck_assert (g_str_has_prefix (ta, "index,generation,wtc,wcc,wccf,wccg,wtraj,tc_avg,vc_avg,sl_avg,similarity,chosen\n"));
  ck_assert (strstr (ta, ",1\n") != NULL); /* one chosen row */
  ck_assert_msg (strcmp (ta, tc) != 0, "another seed, another front");
}
END_TEST

START_TEST (test_resume)
{
  g_autofree char *whole = path_in ("whole.csv");
  g_autofree char *resumed = path_in ("resumed.csv");
  g_autofree char *state = path_in ("state.json");
  g_autofree char *out = NULL;
  g_autofree char *tw = NULL;
  g_autofree char *tr = NULL;

  ck_assert_msg (run ("TH_TRAIN", &out, db_path, "-o", whole, "--max-generations", "5", TRAIN_ARGS,
                      NULL) == 0, "%s", out);
  g_clear_pointer (&out, g_free);
  /* interrupted after generation 1 (generations 0 and 1 done) */
  ck_assert_msg (run ("TH_TRAIN", &out, db_path, "--state", state, "--max-generations", "2",
                      TRAIN_ARGS, NULL) == 0, "%s", out);
  ck_assert (strstr (out, "2 generations") != NULL);
  g_clear_pointer (&out, g_free);
  ck_assert (g_file_test (state, G_FILE_TEST_EXISTS));
  /* other options do not resume it */
  ck_assert (run ("TH_TRAIN", &out, db_path, "--state", state, "--seed", "2", TRAIN_ARGS, NULL) != 0);
  ck_assert_msg (strstr (out, "other training options") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  /* resumed */
  ck_assert_msg (run ("TH_TRAIN", &out, db_path, "-o", resumed, "--state", state,
                      "--max-generations", "5", "--grid", "3", "--children", "4", NULL) == 0, "%s", out);
  ck_assert_msg (strstr (out, "resuming") != NULL, "%s", out);
  tw = read_text (whole);
  tr = read_text (resumed);
  ck_assert_str_eq (tw, tr);
}
END_TEST

START_TEST (test_store_and_outputs)
{
  g_autofree char *copy = path_in ("copy.thdb");
  g_autofree char *json = path_in ("front.json");
  g_autofree char *png = path_in ("front.png");
  g_autofree char *ejson = path_in ("eval.json");
  g_autofree char *epng = path_in ("eval.png");
  g_autofree char *bytes = NULL;
  g_autofree char *out = NULL;
  g_autoptr (JsonParser) parser = json_parser_new ();
  g_autoptr (ThDb) db = NULL;
  gsize len;
  ThCostParams p;
  JsonObject *root, *w;

  ck_assert (g_file_get_contents (db_path, &bytes, &len, NULL));
  ck_assert (g_file_set_contents (copy, bytes, len, NULL));
  db = th_db_open (copy, NULL);
  ck_assert (!th_db_get_weights (db, &p));
  g_clear_pointer (&db, th_db_unref);

  ck_assert_msg (run ("TH_TRAIN", &out, copy, "--json", json, "--plot", png, "--store",
                      "--max-generations", "2", TRAIN_ARGS, NULL) == 0, "%s", out);
  ck_assert (strstr (out, "stored the chosen weights") != NULL);
  ck_assert (json_parser_load_from_file (parser, json, NULL));
  root = json_node_get_object (json_parser_get_root (parser));
  ck_assert_uint_gt (json_array_get_length (json_object_get_array_member (root, "front")), 0);
  ck_assert_uint_eq (json_array_get_length (json_object_get_array_member (root, "validation_sentences")), 1);
  w = json_object_get_object_member (json_object_get_object_member (root, "chosen"), "weights");
  db = th_db_open (copy, NULL);
  ck_assert (db != NULL);
  ck_assert (th_db_get_weights (db, &p));
  ck_assert_float_eq_tol (p.wccf, json_object_get_double_member (w, "wccf"), 1e-5 * p.wccf);
  ck_assert_float_eq_tol (p.wccg, json_object_get_double_member (w, "wccg"), 1e-5 * p.wccg);
  /* the trajectory weight is trained and stored with the others */
  ck_assert_float_eq_tol (p.wtraj, json_object_get_double_member (w, "wtraj"), 1e-5 * p.wtraj);
  ck_assert (g_file_test (png, G_FILE_TEST_EXISTS));
  g_clear_pointer (&out, g_free);

  /* th-eval uses the stored weights by default, writes JSON and a plot */
  ck_assert_msg (run ("TH_EVAL", &out, copy, "--json", ejson, "--plot", epng, NULL) == 0, "%s", out);
  ck_assert (strstr (out, "mean") != NULL);
  {
    g_autoptr (JsonParser) ep = json_parser_new ();
    JsonObject *er;
    ck_assert (json_parser_load_from_file (ep, ejson, NULL));
    er = json_node_get_object (json_parser_get_root (ep));
    ck_assert_uint_eq (json_array_get_length (json_object_get_array_member (er, "per_sentence")), 5);
    ck_assert_float_eq_tol (json_object_get_double_member (json_object_get_object_member (er, "weights"), "wccf"),
                            p.wccf, 1e-5 * p.wccf);
  }
  ck_assert (g_file_test (epng, G_FILE_TEST_EXISTS));
}
END_TEST

START_TEST (test_bad_input)
{
  g_autofree char *out = NULL;

  ck_assert (run ("TH_EVAL", &out, plain_path, NULL) == 1);
  ck_assert_msg (strstr (out, "no held-out sentences") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_TRAIN", &out, plain_path, "-q", NULL) == 1);
  ck_assert_msg (strstr (out, "no held-out sentences") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);

  ck_assert (run ("TH_EVAL", &out, db_path, "--fps", "30", NULL) == 1);
  ck_assert_msg (strstr (out, "Frame rate mismatch") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_TRAIN", &out, db_path, "--fps", "30000/1001", "-q", NULL) == 1);
  ck_assert_msg (strstr (out, "Frame rate mismatch") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_EVAL", &out, db_path, "--fps", "25/1", NULL) == 0);
  g_clear_pointer (&out, g_free);

  ck_assert (run ("TH_EVAL", &out, db_path, "--wtc", "-1", NULL) == 2);
  ck_assert_msg (strstr (out, "out of range") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_EVAL", &out, db_path, "--wccf", "0", "--wccg", "0", NULL) == 2);
  ck_assert_msg (strstr (out, "both 0") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_EVAL", &out, db_path, "--sentences", "test", NULL) == 2);
  ck_assert_msg (strstr (out, "--sentences") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_TRAIN", &out, db_path, "--children", "0", NULL) == 2);
  ck_assert_msg (strstr (out, "children") != NULL, "%s", out);
  g_clear_pointer (&out, g_free);
  ck_assert (run ("TH_EVAL", &out, "/nonexistent.thdb", NULL) == 1);
  ck_assert_msg (strstr (out, "/nonexistent.thdb") != NULL, "%s", out);
}
END_TEST

static Suite *
train_suite (void)
{
  Suite *s = suite_create ("train");
  TCase *tc = tcase_create ("tools");
  tcase_add_unchecked_fixture (tc, setup, teardown);
  tcase_set_timeout (tc, 300);
  tcase_add_test (tc, test_same_seed);
  tcase_add_test (tc, test_resume);
  tcase_add_test (tc, test_store_and_outputs);
  tcase_add_test (tc, test_bad_input);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (train_suite)
