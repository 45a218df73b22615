/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-htk.c: HTK label files (.lab), as HVite, HLEd and most aligners write.
 *
 * One segment a line: "start end label [score [auxiliary ...]]", times as integers
 * in units of 100 ns. A "///" line starts the next level of a multi-level file; only
 * the first level is read. Pause labels (sil, sp) are kept as pause segments. The
 * alphabet is guessed from the labels (ARPAbet in most files).
 */
#include "th-timing.h"

#include <string.h>

#define HTK_UNIT G_GINT64_CONSTANT (100)   /* ns */

static gboolean
is_level_separator (const char *line)
{
  ThField f;
  return th_timing_split_fields (line, &f, 1) == 1 && f.len == 3 && memcmp (f.text, "///", 3) == 0;
}

/* Reads one line into TIMING; blank lines are skipped. */
static gboolean
read_line (ThTiming *timing, const char *line, guint lineno, GError **error)
{
  ThField f[3];
  guint n = th_timing_split_fields (line, f, G_N_ELEMENTS (f));
  g_autofree char *label = NULL;
  gint64 start, end;

  if (n == 0)
    return TRUE;
  if (n < 3) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: expected \"start end label\"", lineno, f[0].column);
    return FALSE;
  }
  if (!th_timing_parse_interval (f, HTK_UNIT, lineno, &start, &end, error))
    return FALSE;
  label = g_strndup (f[2].text, f[2].len);
  if (!th_timing_append (timing, start, end - start, label, 0, error)) {
    g_prefix_error (error, "Line %u: ", lineno);
    return FALSE;
  }
  return TRUE;
}

static ThTiming *
htk_read (const char *data, gsize len, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  g_auto (GStrv) lines = NULL;
  g_autofree char *text = NULL;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  if (!th_timing_check_utf8 (data, len, error))
    return NULL;
  text = g_strndup (data, len);
  lines = g_strsplit (text, "\n", -1);
  timing = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
  for (guint i = 0; lines[i]; i++) {
    if (is_level_separator (lines[i]))
      break;
    if (!read_line (timing, lines[i], i + 1, error))
      return NULL;
  }
  if (timing->segments->len == 0) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No label lines (\"start end label\")");
    return NULL;
  }
  th_timing_set_alphabet (timing, th_timing_guess_alphabet (timing));
  return g_steal_pointer (&timing);
}

/* Lines of "int int label ..." and a mean segment length that is plausible for
 * phones in 100 ns units (20 ms .. 3 s): GRID's .align has the same syntax in
 * 1/25000 s, where the same numbers would make phones of a few ms. */
static int
htk_probe (const char *data, gsize len)
{
  g_autofree char *head = g_strndup (data, MIN (len, 4096));
  g_auto (GStrv) lines = g_strsplit (head, "\n", 21);
  guint good = 0, n_lines = g_strv_length (lines);
  gboolean extra_columns = FALSE;
  gint64 first = -1, last = 0;
  double mean;

  /* the last line of a cut head may be incomplete */
  if (len > 4096 || n_lines > 20)
    n_lines--;
  for (guint i = 0; i < n_lines && !is_level_separator (lines[i]); i++) {
    ThField f[3];
    guint n = th_timing_split_fields (lines[i], f, 3);
    gint64 start, end;

    if (n == 0)
      continue;
    if (n < 3 || !th_timing_parse_int (f[0].text, f[0].len, G_MAXINT64, &start, NULL)
        || !th_timing_parse_int (f[1].text, f[1].len, G_MAXINT64, &end, NULL))
      return 0;
    if (first < 0)
      first = start;
    last = end;
    extra_columns = extra_columns || n > 3;
    good++;
  }
  if (good == 0)
    return 0;
  /* in double: any two int64 times, however wild, have a difference there */
  mean = ((double) last - (double) first) / good;
  if (mean >= 200000 && mean <= 30000000)
    return extra_columns ? 80 : 70;
  return extra_columns ? 50 : 40;
}

const ThTimingReader th_timing_reader_htk = {
  .name = "htk",
  .description = "HTK label file: \"start end label\" in 100 ns units",
  .extensions = (const char *const[]) { "lab", "rec", NULL },
  .probe = htk_probe,
  .read = htk_read,
};
