/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of the speaker database shared in a pipeline (plugins/gstthdatabase.h):
 * unitselect, speakersrc and mouthcompositor on one database use one ThDb, opened
 * once; elements on different databases do not share; a random database lives in
 * memory, not in a (deleted) temporary file. */
#include <gst/check/gstcheck.h>
#include <glib/gstdio.h>
#include <string.h>
#include <unistd.h>

#include "th-db.h"

#define CONTEXT_TYPE "talkinghead.database"

/* The ThDb ELEMENT uses: the entry of its database property in its context. The
 * pointer is only compared, never dereferenced. */
static gpointer
db_of (GstElement *element)
{
  g_autofree char *name = NULL;
  GstContext *context = gst_element_get_context (element, CONTEXT_TYPE);
  const GstStructure *s;
  gpointer db = NULL;
  guint n = 0;

  g_object_get (element, "database", &name, NULL);
  fail_unless (context != NULL, "%s has no database context", GST_ELEMENT_NAME (element));
  s = gst_context_get_structure (context);
  fail_unless (gst_structure_get_uint (s, "n-databases", &n));
  for (guint i = 0; i < n; i++) {
    g_autofree char *name_field = g_strdup_printf ("name-%u", i);
    g_autofree char *db_field = g_strdup_printf ("database-%u", i);
    if (g_strcmp0 (gst_structure_get_string (s, name_field), name) == 0)
      db = g_value_get_boxed (gst_structure_get_value (s, db_field));
  }
  gst_context_unref (context);
  fail_unless (db != NULL, "%s: no database \"%s\" in its context", GST_ELEMENT_NAME (element),
               name);
  return db;
}

/* Counts the have-context messages of our type: one per database opened. */
static guint
count_have_context (GstBus *bus)
{
  GstMessage *msg;
  guint n = 0;

  while ((msg = gst_bus_pop_filtered (bus, GST_MESSAGE_HAVE_CONTEXT))) {
    GstContext *context;
    gst_message_parse_have_context (msg, &context);
    if (strcmp (gst_context_get_context_type (context), CONTEXT_TYPE) == 0)
      n++;
    gst_context_unref (context);
    gst_message_unref (msg);
  }
  return n;
}

static GstElement *
start (const char *description, GstBus **bus)
{
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description, &error);

  fail_unless (pipeline != NULL, "%s", error ? error->message : "");
  *bus = gst_element_get_bus (pipeline);
  /* every element opens its database on the way to PAUSED */
  fail_if (gst_element_set_state (pipeline, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE);
  return pipeline;
}

static void
stop (GstElement *pipeline, GstBus *bus)
{
  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_NULL),
      GST_STATE_CHANGE_SUCCESS);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
}

static GstElement *
by_name (GstElement *pipeline, const char *name)
{
  GstElement *e = gst_bin_get_by_name (GST_BIN (pipeline), name);
  fail_unless (e != NULL);
  gst_object_unref (e);   /* the pipeline keeps it */
  return e;
}

GST_START_TEST (test_one_database_shared)
{
  g_autofree char *path = NULL;
  g_autofree char *description = NULL;
  GError *error = NULL;
  GstElement *pipeline;
  GstBus *bus;
  int fd = g_file_open_tmp ("th-context-XXXXXX.thdb", &path, &error);

  fail_unless (fd >= 0);
  close (fd);
  fail_unless (th_db_write_random (path, 300, 5, &error), "%s", error ? error->message : "");
  description = g_strdup_printf (
      "unitselect name=u database=\"%s\" ! fakesink async=false "
      "speakersrc name=s database=\"%s\" ! fakesink async=false "
      "mouthcompositor name=m database=\"%s\" ! fakesink async=false", path, path, path);
  pipeline = start (description, &bus);
  fail_unless (db_of (by_name (pipeline, "u")) == db_of (by_name (pipeline, "s")));
  fail_unless (db_of (by_name (pipeline, "s")) == db_of (by_name (pipeline, "m")));
  /* opened once: one element offered it, the others took it */
  fail_unless_equals_int (count_have_context (bus), 1);
  stop (pipeline, bus);
  g_unlink (path);
}
GST_END_TEST;

GST_START_TEST (test_different_databases_apart)
{
  GstElement *pipeline;
  GstBus *bus;
  gpointer a, b;

  /* u2 is upstream of m2: it goes to PAUSED after m2 has built the database */
  pipeline = start ("speakersrc name=s1 database=random:200:1 ! fakesink async=false "
      "mouthcompositor name=m1 database=random:200:1 ! fakesink async=false "
      "speakersrc name=s2 database=random:200:2 ! fakesink async=false "
      "unitselect name=u2 database=random:200:2 ! m2.units "
      "mouthcompositor name=m2 database=random:200:2 ! fakesink async=false", &bus);
  a = db_of (by_name (pipeline, "s1"));
  b = db_of (by_name (pipeline, "s2"));
  fail_unless (a != b, "two databases, one ThDb");
  fail_unless (db_of (by_name (pipeline, "m1")) == a);
  fail_unless (db_of (by_name (pipeline, "m2")) == b);
  /* unitselect takes a random database that another element built */
  fail_unless (db_of (by_name (pipeline, "u2")) == b);
  fail_unless_equals_int (count_have_context (bus), 2);
  stop (pipeline, bus);
}
GST_END_TEST;

/* A random database is built in memory: no temporary file, not even a deleted
 * one still mapped (it would show in /proc/self/maps). */
GST_START_TEST (test_random_in_memory)
{
  g_autofree char *maps = NULL;
  GstElement *pipeline;
  GstBus *bus;

  pipeline = start ("speakersrc name=s database=random:300:9 ! fakesink async=false", &bus);
  fail_unless (db_of (by_name (pipeline, "s")) != NULL);
  if (g_file_get_contents ("/proc/self/maps", &maps, NULL, NULL))
    fail_if (strstr (maps, ".thdb") != NULL, "a database file is mapped:\n%s", maps);
  stop (pipeline, bus);
}
GST_END_TEST;

/* A bad name is an error message on the bus that says what to do. */
GST_START_TEST (test_bad_name)
{
  GstElement *pipeline = gst_parse_launch ("speakersrc database=random:5 ! fakesink", NULL);
  GstBus *bus = gst_element_get_bus (pipeline);
  GstMessage *msg;
  GError *error = NULL;
  gchar *debug = NULL;

  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_PAUSED),
      GST_STATE_CHANGE_FAILURE);
  msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  fail_unless (msg != NULL);
  gst_message_parse_error (msg, &error, &debug);
  /* the reason is in the message itself, which is what a user sees */
  fail_unless (strstr (error->message, "random:UNITS[:SEED]") != NULL, "%s", error->message);
  g_error_free (error);
  g_free (debug);
  gst_message_unref (msg);
  stop (pipeline, bus);
}
GST_END_TEST;

static Suite *
database_context_suite (void)
{
  Suite *s = suite_create ("database-context");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_one_database_shared);
  tcase_add_test (tc, test_different_databases_apart);
  tcase_add_test (tc, test_random_in_memory);
  tcase_add_test (tc, test_bad_name);
  return s;
}

GST_CHECK_MAIN (database_context);
