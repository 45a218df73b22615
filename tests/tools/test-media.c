/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-media-audio / th-media-video: the first timestamps of each stream, so that a
 * recording whose audio starts after its video is measured on one clock. */
#include <gio/gio.h>
#include <glib/gstdio.h>
#include <gst/gst.h>

#include "th-check.h"
#include "th-media-audio.h"
#include "th-media-video.h"

/* 2 s of test video from 0 and of test audio from AUDIO_START_NS, in Matroska. */
static char *
make_file (guint64 audio_start_ns)
{
  g_autoptr (GError) error = NULL;
  char *path = NULL;
  int fd = g_file_open_tmp ("th-media-XXXXXX.mkv", &path, &error);
  g_autofree char *desc = NULL;
  GstElement *pipeline;
  GstMessage *msg;
  ck_assert_msg (fd >= 0, "%s", error ? error->message : "");
  close (fd);
  desc = g_strdup_printf (
      "videotestsrc num-buffers=50 ! video/x-raw,width=160,height=120,framerate=25/1 ! vp8enc "
      "! matroskamux name=m ! filesink location=\"%s\" "
      "audiotestsrc timestamp-offset=%" G_GUINT64_FORMAT " num-buffers=60 samplesperbuffer=1600 "
      "! audio/x-raw,rate=48000 ! audioconvert ! opusenc ! m.", path, audio_start_ns);
  pipeline = gst_parse_launch (desc, &error);
  ck_assert_msg (pipeline != NULL, "%s", error ? error->message : "");
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  msg = gst_bus_timed_pop_filtered (GST_ELEMENT_BUS (pipeline), 60 * GST_SECOND,
                                    GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  ck_assert (msg != NULL && GST_MESSAGE_TYPE (msg) == GST_MESSAGE_EOS);
  gst_message_unref (msg);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
  return path;
}

static void
check_start (guint64 audio_start_ns)
{
  g_autofree char *path = make_file (audio_start_ns);
  g_autoptr (GError) error = NULL;
  g_autofree float *samples = NULL;
  gsize n = 0;
  gint64 first = -2;
  ThMediaVideoInfo info;
  guint frames = 0;

  ck_assert_msg (th_media_audio_decode_timed (path, 16000, TH_MEDIA_AUDIO_F32, (gpointer *) &samples,
                                              &n, &first, &error),
                 "%s", error ? error->message : "");
  /* Opus frames of 20 ms: the first starts within one of the source's start */
  ck_assert_msg (first >= (gint64) audio_start_ns && first <= (gint64) audio_start_ns + 20000000,
                 "audio from %" G_GINT64_FORMAT " ns, made from %" G_GUINT64_FORMAT, first,
                 audio_start_ns);
  ck_assert (th_media_video_foreach (path, NULL, NULL, &info, &frames, &error));
  ck_assert_uint_eq (frames, 50);
  ck_assert_int_eq (info.first_time, 0);
  g_unlink (path);
}

START_TEST (test_audio_from_zero)
{
  check_start (0);
}
END_TEST

START_TEST (test_audio_late)
{
  check_start (120 * GST_MSECOND);
}
END_TEST

static Suite *
media_suite (void)
{
  Suite *s = suite_create ("media");
  TCase *tc = tcase_create ("general");
  gst_init (NULL, NULL);
  tcase_set_timeout (tc, 120);
  tcase_add_test (tc, test_audio_from_zero);
  tcase_add_test (tc, test_audio_late);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (media_suite)
