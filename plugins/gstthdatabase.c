/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstthdatabase.c: speaker databases shared through a GstContext. */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstthdatabase.h"

#include "th-units-open.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_database_debug);
#define GST_CAT_DEFAULT gst_th_database_debug

G_DEFINE_BOXED_TYPE (ThDb, gst_th_db, th_db_ref, th_db_unref)

static void
init_debug (void)
{
  static gsize done;

  if (g_once_init_enter (&done)) {
    GST_DEBUG_CATEGORY_INIT (gst_th_database_debug, "thdatabase", 0,
                             "talkinghead speaker databases shared in a pipeline");
    g_once_init_leave (&done, 1);
  }
}

static guint
n_databases (const GstStructure *s)
{
  guint n = 0;

  gst_structure_get_uint (s, "n-databases", &n);
  return n;
}

ThDb *
gst_th_database_from_context (GstContext *context, const char *name)
{
  const GstStructure *s;
  guint n;

  g_return_val_if_fail (name != NULL, NULL);

  if (!context || g_strcmp0 (gst_context_get_context_type (context),
                             GST_TH_DATABASE_CONTEXT_TYPE) != 0)
    return NULL;
  s = gst_context_get_structure (context);
  n = n_databases (s);
  for (guint i = 0; i < n; i++) {
    g_autofree char *name_field = g_strdup_printf ("name-%u", i);
    g_autofree char *db_field = g_strdup_printf ("database-%u", i);
    const GValue *v = gst_structure_get_value (s, db_field);

    if (g_strcmp0 (gst_structure_get_string (s, name_field), name) == 0 && v
        && G_VALUE_HOLDS (v, GST_TYPE_TH_DB) && g_value_get_boxed (v))
      return th_db_ref (g_value_get_boxed (v));
  }
  return NULL;
}

/* The element's context of our type (a new reference), or NULL. */
static GstContext *
element_context (GstElement *element)
{
  return gst_element_get_context (element, GST_TH_DATABASE_CONTEXT_TYPE);
}

/* Asks the pipeline: a bin that holds our context sets it on ELEMENT at once. */
static void
post_need_context (GstElement *element)
{
  GstMessage *msg = gst_message_new_need_context (GST_OBJECT (element),
                                                  GST_TH_DATABASE_CONTEXT_TYPE);
  gst_element_post_message (element, msg);
}

/* OLD's databases plus DB as NAME, set on ELEMENT and offered to the pipeline. */
static void
offer (GstElement *element, GstContext *old, const char *name, ThDb *db)
{
  GstContext *context;
  GstStructure *s;
  guint n;

  if (old) {
    context = gst_context_copy (old);
  } else {
    context = gst_context_new (GST_TH_DATABASE_CONTEXT_TYPE, FALSE);
  }
  s = gst_context_writable_structure (context);
  n = n_databases (s);
  {
    g_autofree char *name_field = g_strdup_printf ("name-%u", n);
    g_autofree char *db_field = g_strdup_printf ("database-%u", n);
    gst_structure_set (s, name_field, G_TYPE_STRING, name, db_field, GST_TYPE_TH_DB, db,
                       "n-databases", G_TYPE_UINT, n + 1, NULL);
  }
  gst_element_set_context (element, context);
  GST_INFO_OBJECT (element, "opened speaker database \"%s\": offered to the pipeline", name);
  gst_element_post_message (element, gst_message_new_have_context (GST_OBJECT (element),
                                                                   context));
}

ThDb *
gst_th_database_acquire (GstElement *element, const char *name, gboolean create,
                         GError **error)
{
  GstContext *context;
  ThDb *db;

  g_return_val_if_fail (GST_IS_ELEMENT (element), NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  init_debug ();
  if (!name || !*name) {
    g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_IO,
                         "No database given (set the database property: a speaker database "
                         "file, or random:UNITS[:SEED])");
    return NULL;
  }
  /* what the pipeline has set on us, else what it holds */
  context = element_context (element);
  db = gst_th_database_from_context (context, name);
  if (!db) {
    g_clear_pointer (&context, gst_context_unref);
    post_need_context (element);
    context = element_context (element);
    db = gst_th_database_from_context (context, name);
  }
  if (db) {
    GST_DEBUG_OBJECT (element, "speaker database \"%s\" shared from the pipeline", name);
  } else if (create) {
    db = th_db_open_name (name, error);
    if (db)
      offer (element, context, name, db);
  }
  g_clear_pointer (&context, gst_context_unref);
  return db;
}
