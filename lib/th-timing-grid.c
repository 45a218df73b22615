/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-grid.c: word alignments of the GRID audio-visual corpus (.align).
 *
 * One word a line: "start end word", times as integers in 1/25000 s. "sil" and "sp"
 * are pauses: pause segments with phoneme SIL. Words become segments too (kind
 * TH_TIMING_WORDS, flag WORD_START), with the neutral schwa as phoneme: a word has no
 * single phoneme, only an alignment of its pronunciation can give the real ones.
 * The words (not the pauses) also fill timing->words.
 */
#include "th-timing.h"

#define GRID_UNIT G_GINT64_CONSTANT (40000)   /* ns in 1/25000 s */

static gboolean
read_line (ThTiming *timing, const char *line, guint lineno, GError **error)
{
  ThField f[4];
  guint n = th_timing_split_fields (line, f, G_N_ELEMENTS (f));
  g_autofree char *word = NULL;
  gint64 start, end;
  gboolean pause;

  if (n == 0)
    return TRUE;
  if (n != 3) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: expected \"start end word\"", lineno, f[0].column);
    return FALSE;
  }
  if (!th_timing_parse_interval (f, GRID_UNIT, lineno, &start, &end, error))
    return FALSE;
  word = g_strndup (f[2].text, f[2].len);
  pause = th_timing_is_pause_label (word);
  if (!th_timing_append (timing, start, end - start, word,
                         pause ? TH_SEGMENT_PAUSE : TH_SEGMENT_WORD_START, error)
      || (!pause && !th_timing_append_word (timing, start, end - start, word, error))) {
    g_prefix_error (error, "Line %u: ", lineno);
    return FALSE;
  }
  return TRUE;
}

static ThTiming *
grid_read (const char *data, gsize len, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  g_auto (GStrv) lines = NULL;
  g_autofree char *text = NULL;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  if (!th_timing_check_utf8 (data, len, error))
    return NULL;
  text = g_strndup (data, len);
  lines = g_strsplit (text, "\n", -1);
  timing = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_AUTO);
  for (guint i = 0; lines[i]; i++)
    if (!read_line (timing, lines[i], i + 1, error))
      return NULL;
  if (timing->segments->len == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No word lines (\"start end word\")");
    return NULL;
  }
  return g_steal_pointer (&timing);
}

/* Exactly three columns, integers, and a mean length plausible for words in
 * 1/25000 s (40 ms .. 2 s); see htk_probe for the other reading of such lines. */
static int
grid_probe (const char *data, gsize len)
{
  g_autofree char *head = g_strndup (data, MIN (len, 4096));
  g_auto (GStrv) lines = g_strsplit (head, "\n", 21);
  guint good = 0, n_lines = g_strv_length (lines);
  gint64 first = -1, last = 0;
  double mean;

  if (len > 4096 || n_lines > 20)
    n_lines--;
  for (guint i = 0; i < n_lines; i++) {
    ThField f[4];
    guint n = th_timing_split_fields (lines[i], f, 4);
    gint64 start, end;

    if (n == 0)
      continue;
    if (n != 3 || !th_timing_parse_int (f[0].text, f[0].len, G_MAXINT64, &start, NULL)
        || !th_timing_parse_int (f[1].text, f[1].len, G_MAXINT64, &end, NULL))
      return 0;
    if (first < 0)
      first = start;
    last = end;
    good++;
  }
  if (good == 0)
    return 0;
  /* implausible for both: let the extension decide between HTK and GRID */
  mean = ((double) last - (double) first) / good; /* no overflow, as in htk_probe */
  return mean >= 1000 && mean <= 50000 ? 65 : 40;
}

const ThTimingReader th_timing_reader_grid = {
  .name = "grid",
  .description = "GRID corpus word alignment: \"start end word\" in 1/25000 s",
  .extensions = (const char *const[]) { "align", NULL },
  .probe = grid_probe,
  .read = grid_read,
};
