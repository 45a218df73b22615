/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-test-launch: runs a gst-launch-1.0 pipeline description until EOS or the first
 * error, for the shell tests that expect an error.
 *
 * gst-launch-1.0 1.22 handles an ERROR message in its bus sync handler, in the
 * thread that posts it, with g_main_loop_quit (); an error posted before its
 * g_main_loop_run () has started (a negotiation error while the pipeline still
 * prerolls, which a loaded machine makes likely) quits nothing, and it waits
 * forever. Here the bus is popped: a message that comes early waits on the bus.
 *
 *   th-test-launch PIPELINE-DESCRIPTION...
 *
 * Prints errors and warnings as gst-launch-1.0 does ("ERROR: from element PATH:
 * MESSAGE", "Additional debug info:"). Exit status: 0 at EOS, 1 on an error or a
 * failed state change, 2 when the description cannot be built. */
#include <gst/gst.h>

static void
print_message (GstMessage *msg)
{
  g_autofree char *path = gst_object_get_path_string (GST_MESSAGE_SRC (msg));
  g_autofree char *debug = NULL;
  GError *error = NULL;
  gboolean is_error = GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR;

  if (is_error)
    gst_message_parse_error (msg, &error, &debug);
  else
    gst_message_parse_warning (msg, &error, &debug);
  g_printerr ("%s: from element %s: %s\n", is_error ? "ERROR" : "WARNING", path,
              error->message);
  if (debug)
    g_printerr ("Additional debug info:\n%s\n", debug);
  g_error_free (error);
}

/* Pops messages until EOS or an error; 0 at EOS, 1 on an error. */
static int
run (GstElement *pipeline, GstBus *bus)
{
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop (bus, GST_CLOCK_TIME_NONE);
    int status = -1;

    switch (GST_MESSAGE_TYPE (msg)) {
      case GST_MESSAGE_EOS:
        status = 0;
        break;
      case GST_MESSAGE_ERROR:
        print_message (msg);
        status = 1;
        break;
      case GST_MESSAGE_WARNING:
        print_message (msg);
        break;
      case GST_MESSAGE_LATENCY:
        gst_bin_recalculate_latency (GST_BIN (pipeline));
        break;
      default:
        break;
    }
    gst_message_unref (msg);
    if (status >= 0)
      return status;
  }
}

int
main (int argc, char **argv)
{
  GError *error = NULL;
  GstElement *pipeline;
  GstBus *bus;
  int status;

  gst_init (&argc, &argv);
  if (argc < 2) {
    g_printerr ("usage: th-test-launch PIPELINE-DESCRIPTION...\n");
    return 2;
  }
  pipeline = gst_parse_launchv ((const gchar **) argv + 1, &error);
  if (pipeline == NULL || error != NULL) {
    g_printerr ("ERROR: the pipeline could not be built: %s\n",
                error ? error->message : "unknown error");
    g_clear_error (&error);
    gst_clear_object (&pipeline);
    return 2;
  }
  if (!GST_IS_PIPELINE (pipeline)) {
    GstElement *bin = gst_pipeline_new (NULL);
    gst_bin_add (GST_BIN (bin), pipeline);
    pipeline = bin;
  }

  bus = gst_element_get_bus (pipeline);
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    /* the element that failed posted why */
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      print_message (msg);
      gst_message_unref (msg);
    } else {
      g_printerr ("ERROR: the pipeline does not want to play\n");
    }
    status = 1;
  } else {
    status = run (pipeline, bus);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
  return status;
}
