/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Element tests of phonemesrc: caps, speech from text, timing files, bad input,
 * the live source with the test clock (say, interrupt, EOS), state changes. */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <glib/gstdio.h>
#include <string.h>

#include "th-phoneme.h"
#include "th-stream.h"
#include "th-timing.h"

#define RATE 22050
#define CHUNK 882                         /* samples per audio buffer */
#define CHUNK_TIME (40 * GST_MSECOND)

#define LONG_TEXT "This is a rather long sentence, so that there is plenty of " \
  "speech left to interrupt while the source is still speaking it."

typedef struct {
  GstElement *src;
  GstHarness *ph;   /* on the phonemes pad */
  GstHarness *au;   /* on the audio pad */
  GstBus *bus;
} Fixture;

static void
fixture_init (Fixture *f, const char *first_property, ...)
{
  va_list args;

  f->src = gst_element_factory_make ("phonemesrc", NULL);
  fail_unless (f->src != NULL, "phonemesrc is not in the registry");
  gst_object_ref_sink (f->src);
  va_start (args, first_property);
  if (first_property)
    g_object_set_valist (G_OBJECT (f->src), first_property, args);
  va_end (args);
  f->bus = gst_bus_new ();
  gst_element_set_bus (f->src, f->bus);
  f->ph = gst_harness_new_with_element (f->src, NULL, "phonemes");
  f->au = gst_harness_new_with_element (f->src, NULL, "audio");
}

static void
fixture_clear (Fixture *f)
{
  fail_unless_equals_int (gst_element_set_state (f->src, GST_STATE_NULL),
      GST_STATE_CHANGE_SUCCESS);
  gst_harness_teardown (f->ph);
  gst_harness_teardown (f->au);
  gst_element_set_bus (f->src, NULL);
  gst_object_unref (f->bus);
  gst_object_unref (f->src);
}

static char *
fixture_path (const char *name)
{
  const char *dir = g_getenv ("TH_FIXTURES");
  return g_build_filename (dir ? dir : "tests/fixtures", name, NULL);
}

static ThPhonemeRecord
record_of (GstBuffer *buf)
{
  ThPhonemeRecord rec;

  fail_unless_equals_int (gst_buffer_get_size (buf), sizeof (rec));
  gst_buffer_extract (buf, 0, &rec, sizeof (rec));
  fail_unless (memchr (rec.symbol, '\0', sizeof (rec.symbol)) != NULL);
  return rec;
}

/* Pulls the events up to EOS, then the buffers (all pushed before the EOS). */
static void
pull_until_eos (GstHarness *h, GPtrArray *events, GPtrArray *bufs)
{
  GstEvent *event;
  GstBuffer *buf;

  do {
    event = gst_harness_pull_event (h);
    fail_unless (event != NULL, "no EOS");
    g_ptr_array_add (events, event);
  } while (GST_EVENT_TYPE (event) != GST_EVENT_EOS);
  while ((buf = gst_harness_try_pull (h)))
    g_ptr_array_add (bufs, buf);
}

static GPtrArray *
new_events (void)
{
  return g_ptr_array_new_with_free_func ((GDestroyNotify) gst_event_unref);
}

static GPtrArray *
new_buffers (void)
{
  return g_ptr_array_new_with_free_func ((GDestroyNotify) gst_buffer_unref);
}

/* The first events: stream-start, caps, segment (TIME from 0). */
static void
check_stream_head (GPtrArray *events, guint *group_id)
{
  const GstSegment *segment;

  fail_unless (events->len >= 4);
  fail_unless_equals_int (GST_EVENT_TYPE (events->pdata[0]), GST_EVENT_STREAM_START);
  fail_unless (gst_event_parse_group_id (events->pdata[0], group_id));
  fail_unless_equals_int (GST_EVENT_TYPE (events->pdata[1]), GST_EVENT_CAPS);
  fail_unless_equals_int (GST_EVENT_TYPE (events->pdata[2]), GST_EVENT_SEGMENT);
  gst_event_parse_segment (events->pdata[2], &segment);
  fail_unless_equals_int (segment->format, GST_FORMAT_TIME);
  fail_unless_equals_uint64 (segment->start, 0);
  fail_unless_equals_int (GST_EVENT_TYPE (events->pdata[events->len - 1]),
      GST_EVENT_EOS);
}

static void
check_caps (GstHarness *h, const char *expected)
{
  GstCaps *caps = gst_pad_get_current_caps (h->sinkpad);
  GstCaps *want = gst_caps_from_string (expected);

  fail_unless (caps != NULL);
  fail_unless (gst_caps_is_equal (caps, want), "caps %" GST_PTR_FORMAT
      ", want %" GST_PTR_FORMAT, caps, want);
  gst_caps_unref (caps);
  gst_caps_unref (want);
}

/* Audio buffers: contiguous, timestamps and offsets from the sample counter.
 * Returns the number of samples. */
static guint64
check_audio (GPtrArray *bufs, guint64 first_sample)
{
  guint64 n = first_sample;

  for (guint i = 0; i < bufs->len; i++) {
    GstBuffer *buf = bufs->pdata[i];
    guint64 len = gst_buffer_get_size (buf) / 2;

    fail_unless (len > 0 && len <= CHUNK);
    fail_unless_equals_uint64 (GST_BUFFER_OFFSET (buf), n);
    fail_unless_equals_uint64 (GST_BUFFER_OFFSET_END (buf), n + len);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf),
        gst_util_uint64_scale_round (n, GST_SECOND, RATE));
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf),
        gst_util_uint64_scale_round (n + len, GST_SECOND, RATE));
    fail_unless_equals_int (GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_DISCONT),
        i == 0);
    n += len;
  }
  return n - first_sample;
}

/* Phoneme buffers of one synthesis: in time order, each starting where the one
 * before ended. Returns the end. */
static GstClockTime
check_phonemes_contiguous (GPtrArray *bufs, GstClockTime start, guint *flags)
{
  GstClockTime t = start;

  *flags = 0;
  fail_unless (bufs->len > 0);
  for (guint i = 0; i < bufs->len; i++) {
    GstBuffer *buf = bufs->pdata[i];
    ThPhonemeRecord rec = record_of (buf);

    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), t);
    fail_unless (GST_BUFFER_DURATION_IS_VALID (buf) && GST_BUFFER_DURATION (buf) > 0);
    fail_unless (rec.symbol[0] != '\0');
    *flags |= rec.flags;
    t += GST_BUFFER_DURATION (buf);
  }
  return t;
}

/* ---- text --------------------------------------------------------------- */

GST_START_TEST (test_text_caps_and_speech)
{
  Fixture f;
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();
  guint ph_group, au_group, flags;
  GstClockTime end;
  guint64 n_samples, expected;

  fixture_init (&f, "text", "Hello world. This is a talking head.", NULL);
  gst_harness_play (f.ph);
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);

  check_stream_head (ph_events, &ph_group);
  check_stream_head (au_events, &au_group);
  fail_unless_equals_int (ph_group, au_group);
  check_caps (f.ph, "application/x-th-phonemes, alphabet=(string)espeak");
  check_caps (f.au, "audio/x-raw, format=(string)S16LE, rate=(int)22050, "
      "channels=(int)1, layout=(string)interleaved");
  /* speech covers its time: no gaps */
  for (guint i = 0; i < ph_events->len; i++)
    fail_if (GST_EVENT_TYPE (ph_events->pdata[i]) == GST_EVENT_GAP);

  end = check_phonemes_contiguous (ph_bufs, 0, &flags);
  fail_unless (flags & TH_SEGMENT_WORD_START);
  fail_unless (flags & TH_SEGMENT_PAUSE);
  fail_unless (GST_BUFFER_FLAG_IS_SET (ph_bufs->pdata[0], GST_BUFFER_FLAG_DISCONT));

  n_samples = check_audio (au_bufs, 0);
  expected = gst_util_uint64_scale_round (end, RATE, GST_SECOND);
  fail_unless (n_samples + CHUNK >= expected && n_samples <= expected + CHUNK,
      "%" G_GUINT64_FORMAT " samples for %" GST_TIME_FORMAT, n_samples,
      GST_TIME_ARGS (end));
  /* and not silence */
  {
    GstMapInfo map;
    gboolean loud = FALSE;

    for (guint i = 0; i < au_bufs->len && !loud; i++) {
      fail_if (GST_BUFFER_FLAG_IS_SET (au_bufs->pdata[i], GST_BUFFER_FLAG_GAP));
      gst_buffer_map (au_bufs->pdata[i], &map, GST_MAP_READ);
      for (gsize j = 0; j < map.size / 2 && !loud; j++)
        loud = ABS (((gint16 *) map.data)[j]) > 1000;
      gst_buffer_unmap (au_bufs->pdata[i], &map);
    }
    fail_unless (loud);
  }
  fixture_clear (&f);
}
GST_END_TEST;

/* Texts said before the end follow the text, back to back. */
GST_START_TEST (test_text_then_say)
{
  Fixture f;
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();
  guint flags, n_pauses = 0;
  GstClockTime end;
  guint64 n_samples;

  fixture_init (&f, "text", "One.", NULL);
  g_signal_emit_by_name (f.src, "say", "Two.");
  g_signal_emit_by_name (f.src, "say", "   ");   /* ignored */
  gst_harness_play (f.ph);
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);

  end = check_phonemes_contiguous (ph_bufs, 0, &flags);
  n_samples = check_audio (au_bufs, 0);
  fail_unless_equals_uint64 (gst_util_uint64_scale_round (n_samples, GST_SECOND, RATE),
      end);
  /* each utterance starts with espeak-ng's lead-in pause */
  for (guint i = 0; i < ph_bufs->len; i++)
    n_pauses += (record_of (ph_bufs->pdata[i]).flags & TH_SEGMENT_PAUSE) != 0;
  fail_unless (n_pauses >= 2);
  /* after EOS nothing more is said */
  g_signal_emit_by_name (f.src, "say", "Three.");
  fixture_clear (&f);
}
GST_END_TEST;

/* Voice, rate and pitch reach espeak-ng: a slower rate speaks longer. */
GST_START_TEST (test_text_voice_and_rate)
{
  GstClockTime ends[2];
  const int rates[2] = { 350, 120 };

  for (guint k = 0; k < 2; k++) {
    Fixture f;
    g_autoptr (GPtrArray) ph_events = new_events ();
    g_autoptr (GPtrArray) au_events = new_events ();
    g_autoptr (GPtrArray) ph_bufs = new_buffers ();
    g_autoptr (GPtrArray) au_bufs = new_buffers ();
    guint flags;

    fixture_init (&f, "text", "The rate of speech", "rate", rates[k], "voice", "m3",
        "pitch", 20, NULL);
    gst_harness_play (f.ph);
    pull_until_eos (f.ph, ph_events, ph_bufs);
    pull_until_eos (f.au, au_events, au_bufs);
    ends[k] = check_phonemes_contiguous (ph_bufs, 0, &flags);
    fixture_clear (&f);
  }
  fail_unless (ends[1] > ends[0] * 18 / 10, "%" GST_TIME_FORMAT " %" GST_TIME_FORMAT,
      GST_TIME_ARGS (ends[0]), GST_TIME_ARGS (ends[1]));
}
GST_END_TEST;

static void
expect_error (Fixture *f, const char *fragment)
{
  GstMessage *msg = gst_bus_pop_filtered (f->bus, GST_MESSAGE_ERROR);
  g_autoptr (GError) error = NULL;
  g_autofree char *debug = NULL;

  fail_unless (msg != NULL, "no error message");
  gst_message_parse_error (msg, &error, &debug);
  GST_INFO ("error: %s (%s)", error->message, debug);
  fail_unless (strstr (error->message, fragment) != NULL, "\"%s\" not in \"%s\"",
      fragment, error->message);
  gst_message_unref (msg);
}

GST_START_TEST (test_empty_text)
{
  const char *texts[] = { NULL, "", "  \t\n" };

  for (guint i = 0; i < G_N_ELEMENTS (texts); i++) {
    Fixture f;

    fixture_init (&f, "text", texts[i], NULL);
    fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_PLAYING),
        GST_STATE_CHANGE_FAILURE);
    expect_error (&f, "Nothing to say");
    fixture_clear (&f);
  }
}
GST_END_TEST;

GST_START_TEST (test_bad_language)
{
  Fixture f;
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();

  fixture_init (&f, "text", "Hello", "language", "no-such-language", NULL);
  gst_harness_play (f.ph);
  /* the error, and EOS on both pads */
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);
  fail_unless_equals_int (ph_bufs->len, 0);
  fail_unless_equals_int (au_bufs->len, 0);
  expect_error (&f, "no-such-language");
  fixture_clear (&f);
}
GST_END_TEST;

/* ---- timing files --------------------------------------------------------- */

static const char *timing_files[] = {
  "timing/hello-short.TextGrid",
  "timing/hello-points.TextGrid",
  "timing/hello-utf16le.TextGrid",
  "timing/hello.lab",
  "timing/hello-festival.lab",
  "timing/hello-mary.lab",
  "timing/hello.json",
  "formats/textgrid/mfa-words-and-ipa-phones.TextGrid",
  "formats/textgrid/unlabelled-gaps.TextGrid",
  "formats/textgrid/short-form-one-tier.TextGrid",
  "formats/polly/mary-had-a-little-lamb.marks",
};

/* Plays a timing file: one buffer per segment as the lib reads it, GAP events
 * for the time between them, the file's alphabet in the caps, no audio. */
GST_START_TEST (test_timing_file)
{
  g_autofree char *path = fixture_path (timing_files[__i__]);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) timing = th_timing_read_file (path, NULL, &error);
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();
  g_autofree char *caps = NULL;
  ThAlphabet alphabet;
  GstClockTime covered = 0, gaps = 0;
  guint group;
  Fixture f;

  fail_unless (timing != NULL, "%s", error ? error->message : "");
  alphabet = timing->alphabet == TH_ALPHABET_AUTO ?
      th_timing_guess_alphabet (timing) : timing->alphabet;
  if (alphabet == TH_ALPHABET_AUTO)
    alphabet = TH_ALPHABET_INTERNAL;

  fixture_init (&f, "location", path, NULL);
  gst_harness_play (f.ph);
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);

  check_stream_head (ph_events, &group);
  caps = g_strdup_printf ("application/x-th-phonemes, alphabet=(string)%s",
      th_alphabet_name (alphabet));
  check_caps (f.ph, caps);
  /* the audio comes from elsewhere: only the stream's events */
  fail_unless_equals_int (au_events->len, 4);
  check_stream_head (au_events, &group);
  fail_unless_equals_int (au_bufs->len, 0);

  fail_unless_equals_int (ph_bufs->len, th_timing_n_segments (timing));
  for (guint i = 0; i < ph_bufs->len; i++) {
    const ThSegment *seg = th_timing_segment (timing, i);
    GstBuffer *buf = ph_bufs->pdata[i];
    ThPhonemeRecord rec = record_of (buf);

    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), seg->start);
    fail_unless_equals_uint64 (GST_BUFFER_DURATION (buf), seg->duration);
    fail_unless (strncmp (rec.symbol, seg->symbol, TH_PHONEME_SYMBOL_MAX) == 0);
    fail_unless_equals_int (rec.flags, seg->flags);
    covered = MAX (covered, (GstClockTime) (seg->start + seg->duration));
  }
  /* the gaps fill the holes, in time order, never over a phoneme */
  for (guint i = 0; i < ph_events->len; i++) {
    GstClockTime ts, dur;

    if (GST_EVENT_TYPE (ph_events->pdata[i]) != GST_EVENT_GAP)
      continue;
    gst_event_parse_gap (ph_events->pdata[i], &ts, &dur);
    fail_unless (ts >= gaps);
    for (guint j = 0; j < ph_bufs->len; j++) {
      GstBuffer *buf = ph_bufs->pdata[j];
      fail_unless (ts + dur <= GST_BUFFER_PTS (buf) ||
          ts >= GST_BUFFER_PTS (buf) + GST_BUFFER_DURATION (buf));
    }
    gaps = ts + dur;
  }
  fail_unless (gaps <= (GstClockTime) th_timing_end (timing));
  fail_unless (MAX (gaps, covered) == (GstClockTime) th_timing_end (timing));
  fixture_clear (&f);
}
GST_END_TEST;

/* The example of the issue: exact values of hello-short.TextGrid. */
GST_START_TEST (test_timing_file_values)
{
  g_autofree char *path = fixture_path ("timing/hello-short.TextGrid");
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();
  static const struct { const char *symbol; guint ms, dur_ms, flags; } want[] = {
    { "HH", 150, 80, TH_SEGMENT_WORD_START }, { "AH0", 230, 80, 0 },
    { "L", 310, 90, 0 }, { "OW1", 400, 200, 0 }, { "sil", 600, 200, TH_SEGMENT_PAUSE },
  };
  GstClockTime ts, dur;
  Fixture f;

  fixture_init (&f, "location", path, NULL);
  gst_harness_play (f.ph);
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);
  fail_unless_equals_int (ph_bufs->len, G_N_ELEMENTS (want));
  for (guint i = 0; i < G_N_ELEMENTS (want); i++) {
    ThPhonemeRecord rec = record_of (ph_bufs->pdata[i]);
    fail_unless_equals_string (rec.symbol, want[i].symbol);
    fail_unless_equals_int (rec.flags, want[i].flags);
    fail_unless_equals_uint64 (GST_BUFFER_PTS (ph_bufs->pdata[i]),
        want[i].ms * GST_MSECOND);
    fail_unless_equals_uint64 (GST_BUFFER_DURATION (ph_bufs->pdata[i]),
        want[i].dur_ms * GST_MSECOND);
  }
  /* the unlabelled start is a gap: in 40 ms steps at most */
  fail_unless_equals_int (GST_EVENT_TYPE (ph_events->pdata[3]), GST_EVENT_GAP);
  gst_event_parse_gap (ph_events->pdata[3], &ts, &dur);
  fail_unless_equals_uint64 (ts, 0);
  fail_unless_equals_uint64 (dur, 40 * GST_MSECOND);
  fixture_clear (&f);
}
GST_END_TEST;

static char *
write_temp (const char *name_template, const char *contents)
{
  g_autoptr (GError) error = NULL;
  char *path = NULL;
  int fd = g_file_open_tmp (name_template, &path, &error);

  fail_unless (fd >= 0, "%s", error ? error->message : "");
  g_close (fd, NULL);
  fail_unless (g_file_set_contents (path, contents, -1, &error));
  return path;
}

/* Symbols nobody knows pass through: unitselect maps them. */
GST_START_TEST (test_unknown_symbols)
{
  g_autofree char *path = write_temp ("phonemesrc-XXXXXX.lab",
      "0 1000000 sil\n1000000 3000000 zzz\n3000000 5000000 qq\n"
      "5000000 6000000 averyveryverylongsymbolthatdoesnotfit\n");
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();
  Fixture f;

  fixture_init (&f, "location", path, NULL);
  gst_harness_play (f.ph);
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);
  fail_unless_equals_int (ph_bufs->len, 4);
  fail_unless_equals_string (record_of (ph_bufs->pdata[1]).symbol, "zzz");
  fail_unless_equals_string (record_of (ph_bufs->pdata[2]).symbol, "qq");
  fail_unless_equals_uint64 (GST_BUFFER_PTS (ph_bufs->pdata[2]), 300 * GST_MSECOND);
  fail_unless_equals_int (strlen (record_of (ph_bufs->pdata[3]).symbol),
      TH_PHONEME_SYMBOL_MAX);
  fixture_clear (&f);
  g_unlink (path);
}
GST_END_TEST;

/* Files that cannot be read or parsed: an error message, no crash, no hang. */
GST_START_TEST (test_bad_timing_files)
{
  g_autofree char *malformed = fixture_path ("formats/polly/malformed-line.marks");
  g_autofree char *garbage = write_temp ("phonemesrc-XXXXXX.txt",
      "this is not\na timing file \x01\x02\n");
  g_autofree char *missing = g_build_filename (g_get_tmp_dir (),
      "phonemesrc-no-such-file.TextGrid", NULL);
  /* a sentence mark only: neither phonemes, visemes nor words */
  g_autofree char *no_phonemes = write_temp ("phonemesrc-XXXXXX.marks",
      "{\"time\":0,\"type\":\"sentence\",\"start\":0,\"end\":5,\"value\":\"Hello\"}\n");
  const char *paths[] = { malformed, garbage, missing, no_phonemes };

  for (guint i = 0; i < G_N_ELEMENTS (paths); i++) {
    g_autofree char *base = g_path_get_basename (paths[i]);
    Fixture f;

    fixture_init (&f, "location", paths[i], NULL);
    fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_PLAYING),
        GST_STATE_CHANGE_FAILURE);
    expect_error (&f, base);
    fixture_clear (&f);
  }
  g_unlink (garbage);
  g_unlink (no_phonemes);
}
GST_END_TEST;

/* Timing files of words only: Polly word marks (with an SSML break), a GRID
 * .align, Azure word boundaries, ElevenLabs' character alignment. */
static const char *word_files[] = {
  "formats/polly/ssml-break-and-mark.marks",
  "grid/bbaf2n.align",
  "formats/azure/hello-words-timespan.json",
  "formats/elevenlabs/hello-world-with-timestamps.json",
};

/* Words become the phonemes espeak-ng speaks them with, inside each word's
 * interval ("has no segments" before): every word starts with a phoneme that
 * starts it, no phoneme lies outside a word, every one is a known phoneme, and
 * the stream lasts as long as the file. */
GST_START_TEST (test_word_only_timing)
{
  g_autofree char *path = fixture_path (word_files[__i__]);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) timing = th_timing_read_file (path, NULL, &error);
  g_autoptr (GPtrArray) ph_events = new_events ();
  g_autoptr (GPtrArray) au_events = new_events ();
  g_autoptr (GPtrArray) ph_bufs = new_buffers ();
  g_autoptr (GPtrArray) au_bufs = new_buffers ();
  g_autoptr (GArray) words = g_array_new (FALSE, FALSE, sizeof (ThSegment));
  GstClockTime end = 0;
  guint spoken = 0;
  Fixture f;

  fail_unless (timing != NULL, "%s", error ? error->message : "");
  /* the words as the file gives them: the segments of a GRID .align, else the
   * word level */
  if (timing->kind == TH_TIMING_WORDS)
    g_array_append_vals (words, timing->segments->data, timing->segments->len);
  else
    g_array_append_vals (words, timing->words->data, timing->words->len);
  fail_unless (words->len >= 2);

  fixture_init (&f, "location", path, NULL);
  gst_harness_play (f.ph);
  pull_until_eos (f.ph, ph_events, ph_bufs);
  pull_until_eos (f.au, au_events, au_bufs);
  check_caps (f.ph, "application/x-th-phonemes, alphabet=(string)espeak");

  for (guint w = 0; w < words->len; w++) {
    const ThSegment *word = &g_array_index (words, ThSegment, w);
    gboolean started = FALSE;
    guint inside = 0;

    if (th_timing_is_pause_label (word->symbol))
      continue;
    spoken++;
    for (guint i = 0; i < ph_bufs->len; i++) {
      GstBuffer *buf = ph_bufs->pdata[i];
      ThPhonemeRecord rec = record_of (buf);
      if (GST_BUFFER_PTS (buf) == (GstClockTime) word->start)
        started = (rec.flags & TH_SEGMENT_WORD_START) && !(rec.flags & TH_SEGMENT_PAUSE);
      if (GST_BUFFER_PTS (buf) >= (GstClockTime) word->start
          && GST_BUFFER_PTS (buf) < (GstClockTime) (word->start + word->duration)
          && !(rec.flags & TH_SEGMENT_PAUSE))
        inside++;
    }
    fail_unless (started, "%s: no phoneme starts the word \"%s\" at %" GST_TIME_FORMAT,
        word_files[__i__], word->symbol, GST_TIME_ARGS (word->start));
    fail_unless (inside >= 1, "%s: \"%s\" has no phonemes", word_files[__i__], word->symbol);
  }
  /* more phonemes than words: the words are spoken, not a schwa each */
  fail_unless (ph_bufs->len > 2 * spoken, "%s: %u phonemes for %u words",
      word_files[__i__], ph_bufs->len, spoken);
  for (guint i = 0; i < ph_bufs->len; i++) {
    GstBuffer *buf = ph_bufs->pdata[i];
    ThPhonemeRecord rec = record_of (buf);
    GstClockTime a = GST_BUFFER_PTS (buf), b = a + GST_BUFFER_DURATION (buf);
    gboolean in_word = FALSE;
    ThPhoneme ph;

    end = MAX (end, b);
    if (rec.flags & TH_SEGMENT_PAUSE)
      continue;
    fail_unless (th_phoneme_lookup (TH_ALPHABET_ESPEAK, rec.symbol, &ph, NULL),
        "%s: unknown phoneme \"%s\"", word_files[__i__], rec.symbol);
    for (guint w = 0; w < words->len && !in_word; w++) {
      const ThSegment *word = &g_array_index (words, ThSegment, w);
      in_word = !th_timing_is_pause_label (word->symbol) && a >= (GstClockTime) word->start
          && b <= (GstClockTime) (word->start + word->duration);
    }
    fail_unless (in_word, "%s: \"%s\" at %" GST_TIME_FORMAT " lies outside the words",
        word_files[__i__], rec.symbol, GST_TIME_ARGS (a));
  }
  fail_unless_equals_uint64 (end, th_timing_end (timing));
  fixture_clear (&f);
}
GST_END_TEST;

/* ---- live ----------------------------------------------------------------- */

static void
check_latency (GstHarness *h)
{
  GstQuery *query = gst_query_new_latency ();
  gboolean live;
  GstClockTime min, max;

  fail_unless (gst_pad_peer_query (h->sinkpad, query));
  gst_query_parse_latency (query, &live, &min, &max);
  fail_unless (live);
  fail_unless_equals_uint64 (min, CHUNK_TIME);
  gst_query_unref (query);
}

/* The next event that is not a GAP. */
static GstEvent *
pull_non_gap_event (GstHarness *h)
{
  for (;;) {
    GstEvent *event = gst_harness_pull_event (h);

    fail_unless (event != NULL);
    if (GST_EVENT_TYPE (event) != GST_EVENT_GAP)
      return event;
    gst_event_unref (event);
  }
}

static void
expect_event (GstHarness *h, GstEventType type)
{
  GstEvent *event = pull_non_gap_event (h);

  fail_unless_equals_int (GST_EVENT_TYPE (event), type);
  gst_event_unref (event);
}

/* Pulls events up to one of TYPE. */
static void
skip_to_event (GstHarness *h, GstEventType type)
{
  for (;;) {
    GstEvent *event = gst_harness_pull_event (h);
    gboolean found;

    fail_unless (event != NULL, "no %s event", gst_event_type_get_name (type));
    found = GST_EVENT_TYPE (event) == type;
    gst_event_unref (event);
    if (found)
      return;
  }
}

/* One tick of a live source: lets its clock wait pass, returns its audio. */
static GstBuffer *
tick (Fixture *f)
{
  GstBuffer *buf;

  fail_unless (gst_harness_crank_single_clock_wait (f->ph));
  buf = gst_harness_pull (f->au);
  fail_unless (buf != NULL);
  return buf;
}

/* Ticks until an audio buffer with speech (not flagged GAP); returns its PTS. */
static GstClockTime
tick_until_speech (Fixture *f, guint max_ticks)
{
  for (guint i = 0; i < max_ticks; i++) {
    GstBuffer *buf = tick (f);
    gboolean speech = !GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_GAP);
    GstClockTime pts = GST_BUFFER_PTS (buf);

    gst_buffer_unref (buf);
    if (speech)
      return pts;
  }
  fail ("no speech after %u ticks", max_ticks);
  return GST_CLOCK_TIME_NONE;
}

GST_START_TEST (test_live_idle)
{
  Fixture f;
  GstClockTime ts, dur;
  GstMapInfo map;
  GstTestClock *clock;

  fixture_init (&f, "is-live", TRUE, NULL);
  check_latency (f.ph);
  check_latency (f.au);
  /* a live source does not preroll */
  fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_PAUSED),
      GST_STATE_CHANGE_NO_PREROLL);
  check_latency (f.ph);
  gst_harness_play (f.ph);

  expect_event (f.ph, GST_EVENT_STREAM_START);
  expect_event (f.ph, GST_EVENT_CAPS);
  expect_event (f.ph, GST_EVENT_SEGMENT);
  expect_event (f.au, GST_EVENT_STREAM_START);
  expect_event (f.au, GST_EVENT_CAPS);
  expect_event (f.au, GST_EVENT_SEGMENT);

  /* nothing is due before its time */
  fail_unless (gst_harness_try_pull (f.au) == NULL);
  for (guint i = 0; i < 5; i++) {
    GstBuffer *buf = tick (&f);
    GstEvent *gap = gst_harness_pull_event (f.ph);

    /* silence of 40 ms on the audio, a gap of 40 ms on the phonemes */
    fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), i * CHUNK_TIME);
    fail_unless_equals_uint64 (GST_BUFFER_DURATION (buf), CHUNK_TIME);
    fail_unless_equals_uint64 (GST_BUFFER_OFFSET (buf), i * CHUNK);
    fail_unless (GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_GAP));
    fail_unless_equals_int (gst_buffer_get_size (buf), CHUNK * 2);
    gst_buffer_map (buf, &map, GST_MAP_READ);
    for (gsize j = 0; j < map.size; j++)
      fail_unless_equals_int (map.data[j], 0);
    gst_buffer_unmap (buf, &map);
    gst_buffer_unref (buf);
    /* paced by the clock */
    clock = gst_harness_get_testclock (f.ph);
    fail_unless_equals_uint64 (gst_clock_get_time (GST_CLOCK (clock)),
        (i + 1) * CHUNK_TIME);
    gst_object_unref (clock);

    fail_unless_equals_int (GST_EVENT_TYPE (gap), GST_EVENT_GAP);
    gst_event_parse_gap (gap, &ts, &dur);
    fail_unless_equals_uint64 (ts, i * CHUNK_TIME);
    fail_unless_equals_uint64 (dur, CHUNK_TIME);
    gst_event_unref (gap);
  }
  fail_unless (gst_harness_try_pull (f.ph) == NULL);
  fixture_clear (&f);
}
GST_END_TEST;

/* Ticks until the utterance is over; returns the phoneme buffers of it. */
static GPtrArray *
speak_to_end (Fixture *f, GstClockTime start, guint64 *n_speech)
{
  GPtrArray *bufs = new_buffers ();
  GstClockTime end = start;
  guint flags;

  /* the first speech tick was pulled already */
  *n_speech = CHUNK;
  for (;;) {
    GstBuffer *buf = tick (f);
    gboolean speech = !GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_GAP);

    if (speech)
      *n_speech += gst_buffer_get_size (buf) / 2;
    else
      end = GST_BUFFER_PTS (buf);
    gst_buffer_unref (buf);
    if (!speech)
      break;
  }
  /* every phoneme of it has been pushed before the silence after it */
  while (bufs->len == 0 || GST_BUFFER_PTS (bufs->pdata[bufs->len - 1]) +
      GST_BUFFER_DURATION (bufs->pdata[bufs->len - 1]) < end)
    g_ptr_array_add (bufs, gst_harness_pull (f->ph));
  fail_unless_equals_uint64 (check_phonemes_contiguous (bufs, start, &flags), end);
  return bufs;
}

GST_START_TEST (test_live_say)
{
  Fixture f;
  g_autoptr (GPtrArray) bufs = NULL;
  GstClockTime start;
  guint64 n_speech;
  GstEvent *event;

  fixture_init (&f, "is-live", TRUE, NULL);
  gst_harness_play (f.ph);
  gst_buffer_unref (tick (&f));
  gst_buffer_unref (tick (&f));
  g_signal_emit_by_name (f.src, "say", "Hello there.");
  /* an idle source speaks from the tick it waits for on */
  start = tick_until_speech (&f, 1);
  fail_unless_equals_uint64 (start, 2 * CHUNK_TIME);
  bufs = speak_to_end (&f, start, &n_speech);
  fail_unless (bufs->len > 4);
  fail_unless (n_speech > RATE / 4);

  /* gaps before and after, none over the speech */
  while ((event = gst_harness_try_pull_event (f.ph))) {
    if (GST_EVENT_TYPE (event) == GST_EVENT_GAP) {
      GstClockTime ts, dur;
      gst_event_parse_gap (event, &ts, &dur);
      fail_unless (ts + dur <= start || ts >= start + gst_util_uint64_scale_round (
              n_speech, GST_SECOND, RATE));
    }
    gst_event_unref (event);
  }

  /* the text property queues an utterance too */
  g_object_set (f.src, "text", "Yes.", NULL);
  start = tick_until_speech (&f, 3);
  g_ptr_array_unref (speak_to_end (&f, start, &n_speech));

  /* EOS from the application ends the stream */
  fail_unless (gst_element_send_event (f.src, gst_event_new_eos ()));
  skip_to_event (f.ph, GST_EVENT_EOS);
  skip_to_event (f.au, GST_EVENT_EOS);
  fixture_clear (&f);
}
GST_END_TEST;

GST_START_TEST (test_live_interrupt)
{
  Fixture f;
  g_autoptr (GPtrArray) bufs = NULL;
  GstClockTime start, cut, ts, dur;
  const GstSegment *segment;
  GstBuffer *buf;
  GstEvent *event;
  guint64 n_speech;

  fixture_init (&f, "is-live", TRUE, "text", LONG_TEXT, NULL);
  gst_harness_play (f.ph);
  for (guint k = 0; k < 2; k++) {
    expect_event (k ? f.au : f.ph, GST_EVENT_STREAM_START);
    expect_event (k ? f.au : f.ph, GST_EVENT_CAPS);
    expect_event (k ? f.au : f.ph, GST_EVENT_SEGMENT);
  }
  start = tick_until_speech (&f, 2);
  fail_unless_equals_uint64 (start, 0);
  for (guint i = 0; i < 10; i++)
    gst_buffer_unref (tick (&f));
  g_signal_emit_by_name (f.src, "say", "Yes.");
  /* the clock stands: the barge-in does not wait for it */
  g_signal_emit_by_name (f.src, "interrupt");

  for (guint k = 0; k < 2; k++) {
    GstHarness *h = k == 0 ? f.ph : f.au;
    gboolean reset_time = TRUE;

    event = pull_non_gap_event (h);
    fail_unless_equals_int (GST_EVENT_TYPE (event), GST_EVENT_FLUSH_START);
    gst_event_unref (event);
    event = pull_non_gap_event (h);
    fail_unless_equals_int (GST_EVENT_TYPE (event), GST_EVENT_FLUSH_STOP);
    gst_event_parse_flush_stop (event, &reset_time);
    fail_if (reset_time);
    gst_event_unref (event);
    event = pull_non_gap_event (h);
    fail_unless_equals_int (GST_EVENT_TYPE (event), GST_EVENT_SEGMENT);
    gst_event_parse_segment (event, &segment);
    /* continues where the output stopped: 11 ticks of speech */
    fail_unless_equals_uint64 (segment->start, 11 * CHUNK_TIME);
    fail_unless_equals_uint64 (segment->base, segment->start);
    cut = segment->start;
    gst_event_unref (event);
  }
  /* what was sent before the flush */
  while ((buf = gst_harness_try_pull (f.ph))) {
    fail_unless (GST_BUFFER_PTS (buf) < cut);
    gst_buffer_unref (buf);
  }
  while ((event = gst_harness_try_pull_event (f.ph)))
    gst_event_unref (event);

  /* the queued utterance follows at once, the long one is gone */
  buf = tick (&f);
  fail_unless_equals_uint64 (GST_BUFFER_PTS (buf), cut);
  fail_unless (GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_DISCONT));
  fail_if (GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_GAP));
  gst_buffer_unref (buf);
  bufs = speak_to_end (&f, cut, &n_speech);
  fail_unless (GST_BUFFER_FLAG_IS_SET (bufs->pdata[0], GST_BUFFER_FLAG_DISCONT));
  /* "Yes." is short */
  fail_unless (n_speech < RATE);
  /* the applications are told: the long one interrupted, "Yes." not (the loop
   * had taken the request off before it posted, so both said false) */
  for (guint k = 0; k < 2; k++) {
    GstMessage *msg = gst_bus_pop_filtered (f.bus, GST_MESSAGE_ELEMENT);
    gboolean interrupted = !k;
    fail_unless (msg != NULL);
    fail_unless (gst_message_has_name (msg, "phonemesrc-utterance-end"));
    fail_unless (gst_structure_get_boolean (gst_message_get_structure (msg), "interrupted",
            &interrupted));
    fail_unless_equals_int (interrupted, k == 0);
    gst_message_unref (msg);
  }

  /* then silence; an interrupt while idle does nothing */
  g_signal_emit_by_name (f.src, "interrupt");
  buf = tick (&f);
  fail_unless (GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_GAP));
  fail_if (GST_BUFFER_FLAG_IS_SET (buf, GST_BUFFER_FLAG_DISCONT));
  gst_buffer_unref (buf);
  while ((event = gst_harness_try_pull_event (f.ph))) {
    fail_if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_START);
    if (GST_EVENT_TYPE (event) == GST_EVENT_GAP) {
      gst_event_parse_gap (event, &ts, &dur);
      fail_unless (ts >= cut);
    }
    gst_event_unref (event);
  }
  fixture_clear (&f);
}
GST_END_TEST;

/* A live source played from a timing file: paced, then EOS. */
GST_START_TEST (test_live_timing_file)
{
  g_autofree char *path = fixture_path ("timing/hello-short.TextGrid");
  Fixture f;
  guint n = 0, ticks = 0;
  GstEvent *event;

  fixture_init (&f, "is-live", TRUE, "location", path, NULL);
  gst_harness_play (f.ph);
  expect_event (f.au, GST_EVENT_STREAM_START);
  expect_event (f.au, GST_EVENT_CAPS);
  expect_event (f.au, GST_EVENT_SEGMENT);
  expect_event (f.au, GST_EVENT_EOS);
  /* 0.8 s in 40 ms ticks */
  while (gst_harness_crank_single_clock_wait (f.ph) && ++ticks < 20)
    ;
  do {
    event = gst_harness_pull_event (f.ph);
    fail_unless (event != NULL);
    n += GST_EVENT_TYPE (event) == GST_EVENT_EOS;
    if (GST_EVENT_TYPE (event) == GST_EVENT_EOS)
      fail_unless (gst_clock_get_time (GST_ELEMENT_CLOCK (f.src)) >= 760 * GST_MSECOND);
    gst_event_unref (event);
  } while (n == 0);
  fail_unless_equals_int (gst_harness_buffers_received (f.ph), 5);
  fixture_clear (&f);
}
GST_END_TEST;

/* ---- state changes -------------------------------------------------------- */

GST_START_TEST (test_stop_mid_utterance)
{
  Fixture f;
  GstBuffer *buf;

  /* non-live, stopped after the first buffers, twice */
  fixture_init (&f, "text", LONG_TEXT " " LONG_TEXT, NULL);
  for (guint k = 0; k < 2; k++) {
    gst_harness_play (f.ph);
    buf = gst_harness_pull (f.ph);
    fail_unless (buf != NULL);
    gst_buffer_unref (buf);
    fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_NULL),
        GST_STATE_CHANGE_SUCCESS);
  }
  fixture_clear (&f);

  /* live: speaking, waiting on the clock */
  fixture_init (&f, "is-live", TRUE, "text", LONG_TEXT, NULL);
  gst_harness_play (f.ph);
  tick_until_speech (&f, 2);
  gst_buffer_unref (tick (&f));
  /* PLAYING -> PAUSED -> PLAYING keeps going */
  fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_PAUSED),
      GST_STATE_CHANGE_NO_PREROLL);
  gst_harness_play (f.ph);
  gst_buffer_unref (tick (&f));
  fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_NULL),
      GST_STATE_CHANGE_SUCCESS);
  fixture_clear (&f);

  /* live, never played */
  fixture_init (&f, "is-live", TRUE, NULL);
  fail_unless_equals_int (gst_element_set_state (f.src, GST_STATE_PAUSED),
      GST_STATE_CHANGE_NO_PREROLL);
  fixture_clear (&f);

  /* live, synthesizing when stopped */
  fixture_init (&f, "is-live", TRUE, NULL);
  gst_harness_play (f.ph);
  g_signal_emit_by_name (f.src, "say", LONG_TEXT);
  gst_harness_crank_single_clock_wait (f.ph);
  fixture_clear (&f);
}
GST_END_TEST;

/* Inside a pipeline, without queues: both sinks preroll, the stream ends. */
GST_START_TEST (test_pipeline)
{
  GstElement *pipeline = gst_parse_launch ("phonemesrc text=\"Hello world\" name=s "
      "s.audio ! audioconvert ! fakesink sync=false s.phonemes ! fakesink sync=false",
      NULL);
  GstBus *bus;
  GstMessage *msg;

  fail_unless (pipeline != NULL);
  fail_unless (gst_element_set_state (pipeline, GST_STATE_PLAYING) !=
      GST_STATE_CHANGE_FAILURE);
  bus = gst_element_get_bus (pipeline);
  msg = gst_bus_timed_pop_filtered (bus, 30 * GST_SECOND,
      GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  fail_unless (msg != NULL);
  fail_unless_equals_int (GST_MESSAGE_TYPE (msg), GST_MESSAGE_EOS);
  gst_message_unref (msg);
  gst_object_unref (bus);
  fail_unless_equals_int (gst_element_set_state (pipeline, GST_STATE_NULL),
      GST_STATE_CHANGE_SUCCESS);
  gst_object_unref (pipeline);
}
GST_END_TEST;

static Suite *
phonemesrc_suite (void)
{
  Suite *s = suite_create ("phonemesrc");
  TCase *tc = tcase_create ("general");

  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_text_caps_and_speech);
  tcase_add_test (tc, test_text_then_say);
  tcase_add_test (tc, test_text_voice_and_rate);
  tcase_add_test (tc, test_empty_text);
  tcase_add_test (tc, test_bad_language);
  tcase_add_loop_test (tc, test_timing_file, 0, G_N_ELEMENTS (timing_files));
  tcase_add_test (tc, test_timing_file_values);
  tcase_add_test (tc, test_unknown_symbols);
  tcase_add_test (tc, test_bad_timing_files);
  tcase_add_loop_test (tc, test_word_only_timing, 0, G_N_ELEMENTS (word_files));
  tcase_add_test (tc, test_live_idle);
  tcase_add_test (tc, test_live_say);
  tcase_add_test (tc, test_live_interrupt);
  tcase_add_test (tc, test_live_timing_file);
  tcase_add_test (tc, test_stop_mid_utterance);
  tcase_add_test (tc, test_pipeline);
  return s;
}

GST_CHECK_MAIN (phonemesrc);
