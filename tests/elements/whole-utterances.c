/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Whole utterances (lib/th-stream.h): phonemesrc sends an utterance's phonemes
 * ahead with caps utterances=whole and a th-utterance-complete event; unitselect
 * then gives exactly the batch search's path and reports half a frame of latency. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include "th-search.h"
#include "th-stream.h"
#include "th-units-open.h"

#define TABLE "random:2000:3"
#define K 20
#define FRAME (40 * GST_MSECOND)
#define N_FRAMES 90

static GstBuffer *
phoneme_buffer (ThPhoneme ph, GstClockTime start, GstClockTime duration)
{
  ThPhonemeRecord rec = { 0 };
  GstBuffer *buf;

  g_strlcpy (rec.symbol, th_phoneme_name (ph), sizeof (rec.symbol));
  buf = gst_buffer_new_memdup (&rec, sizeof (rec));
  GST_BUFFER_PTS (buf) = start;
  GST_BUFFER_DURATION (buf) = duration;
  return buf;
}

static GstHarness *
unitselect_harness (guint lookahead, gboolean whole)
{
  g_autofree char *desc = g_strdup_printf ("unitselect database=" TABLE " candidates=%u "
                                           "lookahead=%u", K, lookahead);
  g_autofree char *caps = g_strdup_printf ("%s, alphabet=internal%s", TH_PHONEMES_CAPS_NAME,
                                           whole ? ", utterances=whole" : "");
  GstHarness *h = gst_harness_new_parse (desc);

  gst_harness_set_src_caps_str (h, caps);
  return h;
}

/* Phonemes of 1 to 4 frames each; frame i is targeted at its middle, so a phoneme
 * from (a + 1/2) to (b + 1/2) frames covers frames a .. b-1. Fills TARGETS. */
static void
push_utterance (GstHarness *h, guint8 *targets)
{
  guint f = 0;

  for (guint i = 0; f < N_FRAMES; i++) {
    ThPhoneme ph = 1 + (i * 7) % (TH_N_PHONEMES - 1);
    guint len = MIN (1 + (i * 5) % 4, N_FRAMES - f);
    fail_unless_equals_int (gst_harness_push (h, phoneme_buffer (ph, f * FRAME + FRAME / 2,
                                                                 len * FRAME)),
                            GST_FLOW_OK);
    for (guint j = 0; j < len; j++)
      targets[f + j] = ph;
    f += len;
  }
}

static GstEvent *
complete_event (void)
{
  return gst_event_new_custom (GST_EVENT_CUSTOM_DOWNSTREAM,
                               gst_structure_new (TH_UTTERANCE_COMPLETE_EVENT, "end", G_TYPE_UINT64,
                                                  (guint64) (N_FRAMES * FRAME + FRAME / 2), NULL));
}

/* The units of the frames pulled from H (all of them speaking). */
static guint
pull_units (GstHarness *h, guint32 *units, guint max)
{
  GstBuffer *buf;
  guint n = 0;

  while ((buf = gst_harness_try_pull (h))) {
    ThMouthUnitRecord r;
    fail_unless_equals_int (gst_buffer_extract (buf, 0, &r, sizeof r), sizeof r);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), n * FRAME);
    fail_unless (n < max);
    fail_if (r.flags & TH_MOUTH_UNIT_REST);
    units[n++] = r.unit;
    gst_buffer_unref (buf);
  }
  return n;
}

static ThPath *
batch_path (const guint8 *targets)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThUnitTable) table = th_unit_table_open (TABLE, &error);
  ThCostParams params;
  ThPath *path;

  fail_unless (table != NULL, "%s", error ? error->message : "");
  th_cost_params_init (&params);
  th_cost_params_resolve (&params, table);
  path = th_viterbi_search (table, &params, targets, N_FRAMES, K, &error);
  fail_unless (path != NULL);
  return path;
}

GST_START_TEST (test_whole_utterance_is_the_batch_path)
{
  guint8 targets[N_FRAMES];
  guint32 units[N_FRAMES], streamed[N_FRAMES];
  g_autoptr (ThPath) batch = NULL;
  GstHarness *h = unitselect_harness (0, TRUE);
  guint differ = 0;

  push_utterance (h, targets);
  /* nothing is decided before the utterance is complete, whatever the lookahead */
  fail_unless (gst_harness_try_pull (h) == NULL);
  fail_unless (gst_harness_push_event (h, complete_event ()));
  fail_unless_equals_int (pull_units (h, units, N_FRAMES), N_FRAMES);
  gst_harness_teardown (h);

  batch = batch_path (targets);
  for (guint i = 0; i < N_FRAMES; i++)
    fail_unless_equals_int (units[i], batch->units[i]);

  /* the same phonemes streamed with lookahead 0 take another path: the check above
   * can tell the two apart */
  h = unitselect_harness (0, FALSE);
  push_utterance (h, targets);
  fail_unless (gst_harness_push_event (h, complete_event ()));
  fail_unless_equals_int (pull_units (h, streamed, N_FRAMES), N_FRAMES);
  gst_harness_teardown (h);
  for (guint i = 0; i < N_FRAMES; i++)
    differ += streamed[i] != batch->units[i];
  fail_unless (differ > 0, "lookahead 0 found the batch path: the test tells nothing");
}
GST_END_TEST;

GST_START_TEST (test_latency_by_mode)
{
  const GstClockTime upstream = 40 * GST_MSECOND;
  GstHarness *h = unitselect_harness (8, TRUE);

  gst_harness_set_upstream_latency (h, upstream);
  /* whole utterances: only the half frame (frames are targeted at their middle) */
  fail_unless_equals_uint64 (gst_harness_query_latency (h), upstream + FRAME / 2);
  gst_harness_teardown (h);

  h = unitselect_harness (8, FALSE);
  gst_harness_set_upstream_latency (h, upstream);
  /* streamed: (lookahead + n) frames and the half frame */
  fail_unless_equals_uint64 (gst_harness_query_latency (h), upstream + 10 * FRAME + FRAME / 2);
  gst_harness_teardown (h);
}
GST_END_TEST;

/* A live pipeline asks for the latency before any caps flow: unitselect asks
 * phonemesrc what it will send. */
static GstClockTime
pipeline_latency (gboolean whole)
{
  g_autofree char *desc = g_strdup_printf (
      "phonemesrc name=s is-live=true whole-utterances=%s s.phonemes ! queue ! "
      "unitselect name=u database=" TABLE " lookahead=8 ! fakesink s.audio ! fakesink",
      whole ? "true" : "false");
  GstElement *pipeline = gst_parse_launch (desc, NULL), *units;
  GstQuery *q = gst_query_new_latency ();
  GstClockTime min = 0, max = 0;
  gboolean live = FALSE;
  GstPad *src;

  fail_unless (pipeline != NULL);
  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_PAUSED),
                          GST_STATE_CHANGE_NO_PREROLL);
  /* what the sink asks upstream of it */
  units = gst_bin_get_by_name (GST_BIN (pipeline), "u");
  src = gst_element_get_static_pad (units, "src");
  fail_unless (gst_pad_query (src, q));
  gst_query_parse_latency (q, &live, &min, &max);
  fail_unless (live);
  gst_query_unref (q);
  gst_object_unref (src);
  gst_object_unref (units);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
  return min;
}

GST_START_TEST (test_pipeline_latency_before_caps)
{
  /* phonemesrc's 40 ms buffer, then unitselect's own */
  fail_unless_equals_uint64 (pipeline_latency (TRUE), 40 * GST_MSECOND + FRAME / 2);
  fail_unless_equals_uint64 (pipeline_latency (FALSE), 40 * GST_MSECOND + 10 * FRAME + FRAME / 2);
}
GST_END_TEST;

/* Changing the mode after the latency was answered asks the pipeline to ask again. */
GST_START_TEST (test_mode_change_posts_latency)
{
  GstHarness *h = gst_harness_new_parse ("unitselect database=" TABLE);
  GstBus *bus = gst_bus_new ();
  GstMessage *msg;

  gst_element_set_bus (h->element, bus);
  gst_harness_set_src_caps_str (h, TH_PHONEMES_CAPS_NAME ", alphabet=internal");
  gst_harness_query_latency (h);
  fail_unless (gst_bus_pop_filtered (bus, GST_MESSAGE_LATENCY) == NULL);
  gst_harness_set_src_caps_str (h, TH_PHONEMES_CAPS_NAME ", alphabet=internal, utterances=whole");
  msg = gst_bus_pop_filtered (bus, GST_MESSAGE_LATENCY);
  fail_unless (msg != NULL);
  gst_message_unref (msg);
  gst_element_set_bus (h->element, NULL);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}
GST_END_TEST;

/* phonemesrc, live: after the first tick of an utterance its phonemes are all
 * there (ahead of the clock), then the th-utterance-complete event. */
static guint
phonemes_after_one_tick (gboolean whole, GstClockTime *last_end, gboolean *complete)
{
  GstElement *src = gst_element_factory_make ("phonemesrc", NULL);
  GstHarness *ph, *au;
  GstBuffer *buf;
  GstEvent *ev;
  guint n = 0;

  fail_unless (src != NULL);
  gst_object_ref_sink (src);
  g_object_set (src, "is-live", TRUE, "whole-utterances", whole, "text",
                "Hello there, this is a whole utterance.", NULL);
  ph = gst_harness_new_with_element (src, NULL, "phonemes");
  au = gst_harness_new_with_element (src, NULL, "audio");
  gst_harness_play (ph);
  fail_unless (gst_harness_crank_single_clock_wait (ph));
  buf = gst_harness_pull (au);
  fail_unless (buf != NULL);
  gst_buffer_unref (buf);
  *complete = FALSE;
  *last_end = 0;
  /* events and buffers come through one pad task: in whole mode the event is the
   * tick's last item; streamed, the tick has no end marker, so give it time */
  if (!whole)
    g_usleep (300 * 1000);
  while ((ev = whole ? gst_harness_pull_event (ph) : gst_harness_try_pull_event (ph))) {
    gboolean stop = FALSE;
    if (GST_EVENT_TYPE (ev) == GST_EVENT_CAPS) {
      GstCaps *caps;
      gst_event_parse_caps (ev, &caps);
      fail_unless_equals_int (g_strcmp0 (gst_structure_get_string (gst_caps_get_structure (caps, 0),
                                                                   TH_PHONEMES_UTTERANCES_FIELD),
                                         TH_PHONEMES_UTTERANCES_WHOLE) == 0, whole);
    }
    if (GST_EVENT_TYPE (ev) == GST_EVENT_CUSTOM_DOWNSTREAM
        && gst_event_has_name (ev, TH_UTTERANCE_COMPLETE_EVENT))
      *complete = stop = TRUE;
    gst_event_unref (ev);
    if (stop)
      break;
  }
  while ((buf = gst_harness_try_pull (ph))) {
    *last_end = MAX (*last_end, GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf));
    n++;
    gst_buffer_unref (buf);
  }
  gst_element_set_state (src, GST_STATE_NULL);
  gst_harness_teardown (ph);
  gst_harness_teardown (au);
  gst_object_unref (src);
  return n;
}

GST_START_TEST (test_phonemesrc_sends_ahead)
{
  GstClockTime end;
  gboolean complete;
  guint n;

  n = phonemes_after_one_tick (TRUE, &end, &complete);
  fail_unless (complete);
  fail_unless (n > 20, "only %u phonemes ahead", n);
  fail_unless (end > 1500 * GST_MSECOND);
  /* streamed: only what starts in the first 40 ms, no event */
  n = phonemes_after_one_tick (FALSE, &end, &complete);
  fail_if (complete);
  fail_unless (n <= 2);
}
GST_END_TEST;

/* Without queues a non-live pipeline still prerolls and ends: the phonemes sent
 * ahead do not hold back the audio that the other sink waits for. */
GST_START_TEST (test_no_queue_pipeline_ends)
{
  GstElement *pipeline = gst_parse_launch (
      "phonemesrc whole-utterances=true text=\"Hello world, once more.\" name=s "
      "s.audio ! fakesink sync=false s.phonemes ! unitselect database=" TABLE " ! fakesink sync=false",
      NULL);
  GstBus *bus;
  GstMessage *msg;

  fail_unless (pipeline != NULL);
  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  bus = gst_element_get_bus (pipeline);
  msg = gst_bus_timed_pop_filtered (bus, 30 * GST_SECOND, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  fail_unless (msg != NULL, "the pipeline hangs");
  fail_unless_equals_int (GST_MESSAGE_TYPE (msg), GST_MESSAGE_EOS);
  gst_message_unref (msg);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
}
GST_END_TEST;

static Suite *
whole_utterances_suite (void)
{
  Suite *s = suite_create ("whole-utterances");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_whole_utterance_is_the_batch_path);
  tcase_add_test (tc, test_latency_by_mode);
  tcase_add_test (tc, test_pipeline_latency_before_caps);
  tcase_add_test (tc, test_mode_change_posts_latency);
  tcase_add_test (tc, test_phonemesrc_sends_ahead);
  tcase_add_test (tc, test_no_queue_pipeline_ends);
  return s;
}

GST_CHECK_MAIN (whole_utterances);
