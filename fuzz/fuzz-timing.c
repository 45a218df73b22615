/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* fuzz-timing.c: one timing reader (TH_FUZZ_READER, "auto" for the detection) on
 * arbitrary bytes; what it reads is written as TextGrid and JSON and read back, and
 * the read-back must succeed (the writers' output is always readable). */
#include <stdlib.h>
#include <string.h>

#include "th-fuzz.h"
#include "th-timing.h"

#ifndef TH_FUZZ_READER
#error "TH_FUZZ_READER names the reader (meson passes it)"
#endif

/* Segments with a label. The formats differ in what else they keep: a TextGrid has no
 * flags (a "pause" flag is lost, the label's mapping decides) and writes an empty
 * label as a gap, not a segment. */
static guint
count_labelled (const ThTiming *timing)
{
  guint n = 0;
  for (guint i = 0; i < th_timing_n_segments (timing); i++)
    n += th_timing_segment (timing, i)->symbol[0] != '\0';
  return n;
}

static void
read_back (const ThTiming *timing, char *text, const char *format)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) again = th_timing_read_data (text, strlen (text), format, NULL, &error);
  if (again == NULL) {
    fprintf (stderr, "%s written from a timing read of the input does not read back: %s\n",
             format, error->message);
    abort ();
  }
  if (count_labelled (again) != count_labelled (timing)) {
    fprintf (stderr, "%s read back with %u labelled segments, written with %u\n", format,
             count_labelled (again), count_labelled (timing));
    abort ();
  }
  g_free (text);
}

int
LLVMFuzzerTestOneInput (const guint8 *data, size_t size)
{
  const char *format = strcmp (TH_FUZZ_READER, "auto") == 0 ? NULL : TH_FUZZ_READER;
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) timing = NULL;

  th_fuzz_init ();
  timing = th_timing_read_data ((const char *) data, size, format, NULL, &error);
  if (timing == NULL) {
    /* every failure says what: a message, never an empty one */
    if (error == NULL || error->message == NULL || error->message[0] == '\0')
      abort ();
    return 0;
  }
  read_back (timing, th_timing_to_json (timing), "json");
  read_back (timing, th_timing_to_textgrid (timing), "textgrid");
  return 0;
}
