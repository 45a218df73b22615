/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-festival.c: segment files of Festival and MaryTTS (xwaves label format).
 *
 *   separator ;        <- header lines, anything, up to a line "#"
 *   nfields 1
 *   #
 *   0.130 125 pau      <- end time in seconds, a number (xwaves colour), the phone
 *   0.200 125 hh
 *
 * Each segment starts where the previous one ends (the first at 0). A line whose end
 * equals the previous end (a zero-length segment) is skipped; an earlier end is an
 * error. Festival writes lowercase ARPAbet-like phones with "pau", MaryTTS SAMPA with
 * "_": the alphabet is guessed. Pauses are kept as pause segments.
 */
#include "th-timing.h"

#include <string.h>

static gboolean
is_header_end (const char *line)
{
  ThField f;
  return th_timing_split_fields (line, &f, 1) == 1 && f.len == 1 && f.text[0] == '#';
}

static gboolean
read_line (ThTiming *timing, const char *line, guint lineno, gint64 *prev_end, GError **error)
{
  ThField f[3];
  guint n = th_timing_split_fields (line, f, G_N_ELEMENTS (f));
  g_autofree char *phone = NULL;
  gint64 end, number;

  if (n == 0)
    return TRUE;
  if (n < 3) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: expected \"end_time number phone\"", lineno,
                 f[0].column);
    return FALSE;
  }
  if (!th_timing_parse_seconds (f[0].text, f[0].len, &end, error)) {
    g_prefix_error (error, "Line %u, column %u: ", lineno, f[0].column);
    return FALSE;
  }
  /* the middle field only has to be a number; its value means nothing to us */
  if (!th_timing_parse_seconds (f[1].text, f[1].len, &number, NULL)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: expected a number", lineno, f[1].column);
    return FALSE;
  }
  if (end < *prev_end) {
    g_autofree char *e = th_timing_format_seconds (end);
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "Line %u: end time %s s lies before the previous one", lineno, e);
    return FALSE;
  }
  if (end == *prev_end)
    return TRUE;
  phone = g_strndup (f[2].text, f[2].len);
  if (!th_timing_append (timing, *prev_end, end - *prev_end, phone, 0, error)) {
    g_prefix_error (error, "Line %u: ", lineno);
    return FALSE;
  }
  *prev_end = end;
  return TRUE;
}

static ThTiming *
festival_read (const char *data, gsize len, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  g_auto (GStrv) lines = NULL;
  g_autofree char *text = NULL;
  gint64 prev_end = 0;
  guint i = 0;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  if (!th_timing_check_utf8 (data, len, error))
    return NULL;
  text = g_strndup (data, len);
  lines = g_strsplit (text, "\n", -1);
  while (lines[i] && !is_header_end (lines[i]))
    i++;
  if (!lines[i]) {
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                         "No line \"#\" ends the header");
    return NULL;
  }
  timing = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
  for (i++; lines[i]; i++)
    if (!read_line (timing, lines[i], i + 1, &prev_end, error))
      return NULL;
  th_timing_set_alphabet (timing, th_timing_guess_alphabet (timing));
  return g_steal_pointer (&timing);
}

/* A "#" line among the first ones, and "number number label" after it. */
static int
festival_probe (const char *data, gsize len)
{
  g_autofree char *head = g_strndup (data, MIN (len, 4096));
  g_auto (GStrv) lines = g_strsplit (head, "\n", 41);
  guint i = 0, n_lines = g_strv_length (lines);

  /* the last line of a cut head may be incomplete */
  if (len > 4096 || n_lines > 40)
    n_lines--;
  while (i < n_lines && !is_header_end (lines[i]))
    i++;
  if (i == n_lines)
    return 0;
  for (i++; i < n_lines; i++) {
    ThField f[3];
    guint n = th_timing_split_fields (lines[i], f, 3);
    gint64 v;

    if (n == 0)
      continue;
    if (n >= 3 && th_timing_parse_seconds (f[0].text, f[0].len, &v, NULL)
        && th_timing_parse_seconds (f[1].text, f[1].len, &v, NULL))
      return 85;
    return 0;
  }
  return 40;   /* a header without (complete) data lines */
}

const ThTimingReader th_timing_reader_festival = {
  .name = "festival",
  .description = "Festival / MaryTTS segment file: header, \"#\", \"end_time number phone\"",
  .extensions = (const char *const[]) { "lab", "seg", "segs", NULL },
  .probe = festival_probe,
  .read = festival_read,
};
