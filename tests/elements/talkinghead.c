/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The talkinghead bin with the audio of another TTS (audio-location): its
 * decodebin streams as soon as it is PAUSED, possibly before the elements after
 * it are; they must be ready for its first buffer, however slowly the bin's state
 * change goes on (a loaded machine), or wavparse stops on FLUSHING without an
 * error and the pipeline never prerolls. */
#include <glib/gstdio.h>
#include <gst/check/gstcheck.h>

#define RATE 22050

/* A WAV file of SECONDS of a quiet tone, 16-bit mono. */
static char *
write_wav (double seconds)
{
  guint32 n = (guint32) (seconds * RATE), data_bytes = n * 2;
  GByteArray *b = g_byte_array_new ();
  GError *error = NULL;
  char *path = NULL;
  int fd = g_file_open_tmp ("talkinghead-XXXXXX.wav", &path, &error);
  guint32 u32;
  guint16 u16;

  fail_unless (fd >= 0, "%s", error ? error->message : "");
  g_close (fd, NULL);
#define PUT32(v) (u32 = GUINT32_TO_LE (v), g_byte_array_append (b, (guint8 *) &u32, 4))
#define PUT16(v) (u16 = GUINT16_TO_LE (v), g_byte_array_append (b, (guint8 *) &u16, 2))
  g_byte_array_append (b, (const guint8 *) "RIFF", 4);
  PUT32 (36 + data_bytes);
  g_byte_array_append (b, (const guint8 *) "WAVEfmt ", 8);
  PUT32 (16);
  PUT16 (1);
  PUT16 (1);
  PUT32 (RATE);
  PUT32 (RATE * 2);
  PUT16 (2);
  PUT16 (16);
  g_byte_array_append (b, (const guint8 *) "data", 4);
  PUT32 (data_bytes);
  for (guint32 i = 0; i < n; i++)
    PUT16 ((guint16) (gint16) ((i / 25) % 2 ? 800 : -800));
#undef PUT32
#undef PUT16
  fail_unless (g_file_set_contents (path, (const char *) b->data, b->len, &error), "%s",
               error ? error->message : "");
  g_byte_array_unref (b);
  return path;
}

/* Slows the bin's state change down: every child of the talkinghead that
 * reaches PAUSED holds the thread that changes the states for 30 ms, as a
 * loaded machine may. */
static GstBusSyncReply
slow_state_changes (GstBus *bus, GstMessage *msg, gpointer head)
{
  GstState old, new;

  if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_STATE_CHANGED
      && GST_OBJECT_PARENT (GST_MESSAGE_SRC (msg)) == head) {
    gst_message_parse_state_changed (msg, &old, &new, NULL);
    if (old == GST_STATE_READY && new == GST_STATE_PAUSED)
      g_usleep (30 * 1000);
  }
  return GST_BUS_PASS;
}

GST_START_TEST (test_audio_file_while_the_bin_starts)
{
  g_autofree char *wav = write_wav (1.5);
  g_autofree char *timing = g_build_filename (g_getenv ("TH_FIXTURES"), "timing",
                                              "hello-short.TextGrid", NULL);
  g_autofree char *desc = g_strdup_printf (
      "talkinghead name=th database=random:100:1 audio-location=\"%s\" location=\"%s\" "
      "th.video ! fakesink sync=false th.audio ! fakesink sync=false", wav, timing);

  for (guint run = 0; run < 3; run++) {
    GError *error = NULL;
    GstElement *pipeline = gst_parse_launch (desc, &error), *head;
    GstBus *bus;
    GstMessage *msg;

    fail_unless (pipeline != NULL, "%s", error ? error->message : "");
    head = gst_bin_get_by_name (GST_BIN (pipeline), "th");
    bus = gst_element_get_bus (pipeline);
    gst_bus_set_sync_handler (bus, slow_state_changes, head, NULL);
    fail_if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE);
    msg = gst_bus_timed_pop_filtered (bus, 20 * GST_SECOND, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
    fail_unless (msg != NULL, "run %u: no EOS within 20 s (the pipeline never prerolled?)", run);
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
      gst_message_parse_error (msg, &error, NULL);
      fail ("run %u: %s", run, error->message);
    }
    gst_message_unref (msg);
    fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_NULL),
                            GST_STATE_CHANGE_SUCCESS);
    gst_bus_set_sync_handler (bus, NULL, NULL, NULL);
    gst_object_unref (bus);
    gst_object_unref (head);
    gst_object_unref (pipeline);
  }
  g_unlink (wav);
}
GST_END_TEST;

static Suite *
talkinghead_suite (void)
{
  Suite *s = suite_create ("talkinghead");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_audio_file_while_the_bin_starts);
  return s;
}

GST_CHECK_MAIN (talkinghead);
