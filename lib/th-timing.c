/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing.c: timed segment sequences, their checks, and the video frame grid.
 *
 * Times are integer ns. Everything that turns text into times goes through the exact
 * decimal parser below, so that a time written by a writer reads back to the same ns.
 */
#include "th-timing.h"

#include <math.h>
#include <string.h>

G_DEFINE_QUARK (th-timing-error-quark, th_timing_error)

static void
segment_clear (gpointer data)
{
  ThSegment *seg = data;
  g_clear_pointer (&seg->symbol, g_free);
}

static void
event_clear (gpointer data)
{
  ThTimingEvent *ev = data;
  g_clear_pointer (&ev->type, g_free);
  g_clear_pointer (&ev->id, g_free);
}

static GArray *
segment_array_new (void)
{
  GArray *array = g_array_new (FALSE, TRUE, sizeof (ThSegment));
  g_array_set_clear_func (array, segment_clear);
  return array;
}

ThTiming *
th_timing_new (ThTimingKind kind, ThAlphabet alphabet)
{
  ThTiming *timing;

  g_return_val_if_fail (alphabet < TH_N_ALPHABETS, NULL);

  timing = g_new0 (ThTiming, 1);
  timing->kind = kind;
  timing->alphabet = alphabet;
  timing->segments = segment_array_new ();
  timing->words = segment_array_new ();
  timing->events = g_array_new (FALSE, TRUE, sizeof (ThTimingEvent));
  g_array_set_clear_func (timing->events, event_clear);
  return timing;
}

void
th_timing_free (ThTiming *timing)
{
  if (timing == NULL)
    return;
  g_array_unref (timing->segments);
  g_array_unref (timing->words);
  g_array_unref (timing->events);
  g_free (timing->text);
  g_free (timing);
}

/* ---- appending ---------------------------------------------------------- */

static gboolean
set_segment_error (GError **error, gint64 start, const char *problem, gint64 other)
{
  g_autofree char *s = th_timing_format_seconds (start);
  g_autofree char *o = th_timing_format_seconds (other);
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE, "Segment at %s s %s%s%s", s,
               problem, other ? o : "", other ? " s" : "");
  return FALSE;
}

/* Checks [*START, *START + *DURATION) against the rules of th_timing_append and
 * clamps an overlap within TH_TIMING_TOLERANCE onto the previous entry's end. */
static gboolean
check_interval (const GArray *array, gint64 *start, gint64 *duration, GError **error)
{
  if (*start < 0)
    return set_segment_error (error, *start, "starts before 0", 0);
  if (*duration <= 0)
    return set_segment_error (error, *start, "does not end after it starts", 0);
  if (*start > TH_TIMING_MAX_TIME || *duration > TH_TIMING_MAX_TIME - *start)
    return set_segment_error (error, *start, "ends past the limit of 1000 hours", 0);
  if (array->len > 0) {
    const ThSegment *prev = &g_array_index (array, ThSegment, array->len - 1);
    gint64 prev_end = prev->start + prev->duration;

    if (*start < prev_end) {
      if (prev_end - *start > TH_TIMING_TOLERANCE)
        return set_segment_error (error, *start,
                                  "overlaps the previous one, which ends at ", prev_end);
      *duration -= prev_end - *start;
      *start = prev_end;
      if (*duration <= 0)
        return set_segment_error (error, *start, "lies within the previous one", 0);
    }
  }
  return TRUE;
}

gboolean
th_timing_is_pause_label (const char *symbol)
{
  ThPhoneme ph;

  g_return_val_if_fail (symbol != NULL, FALSE);
  /* the pause labels are the same in every alphabet */
  return th_phoneme_lookup (TH_ALPHABET_INTERNAL, symbol, &ph, NULL) && ph == TH_PH_SIL;
}

/* The phoneme of SYMBOL in TIMING; adds TH_SEGMENT_PAUSE to *FLAGS for silences.
 * Words have no phoneme of their own: only an alignment can give them one, so they
 * get the neutral schwa. A source's explicit pause flag always wins. */
static ThPhoneme
map_symbol (const ThTiming *timing, const char *symbol, guint *flags)
{
  ThPhoneme ph;

  if (*flags & TH_SEGMENT_PAUSE)
    return TH_PH_SIL;
  if (timing->kind == TH_TIMING_WORDS)
    ph = th_timing_is_pause_label (symbol) ? TH_PH_SIL : TH_PH_AX;
  else
    ph = th_phoneme_lookup_fallback (timing->alphabet, symbol, NULL);
  if (ph == TH_PH_SIL)
    *flags |= TH_SEGMENT_PAUSE;
  return ph;
}

static gboolean
append_to (GArray *array, const ThTiming *timing, gint64 start, gint64 duration,
           const char *symbol, guint flags, gboolean is_word, GError **error)
{
  ThSegment seg = { 0 };

  if (!check_interval (array, &start, &duration, error))
    return FALSE;
  seg.start = start;
  seg.duration = duration;
  seg.symbol = g_strdup (symbol);
  if (is_word) {
    if (!(flags & TH_SEGMENT_PAUSE) && th_timing_is_pause_label (symbol))
      flags |= TH_SEGMENT_PAUSE;
    seg.phoneme = (flags & TH_SEGMENT_PAUSE) ? TH_PH_SIL : TH_PH_AX;
  } else {
    seg.phoneme = map_symbol (timing, symbol, &flags);
  }
  seg.flags = flags;
  g_array_append_val (array, seg);
  return TRUE;
}

gboolean
th_timing_append (ThTiming *timing, gint64 start, gint64 duration, const char *symbol,
                  guint flags, GError **error)
{
  g_return_val_if_fail (timing != NULL, FALSE);
  g_return_val_if_fail (symbol != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  return append_to (timing->segments, timing, start, duration, symbol, flags, FALSE, error);
}

gboolean
th_timing_append_word_full (ThTiming *timing, gint64 start, gint64 duration,
                            const char *word, guint flags, GError **error)
{
  g_return_val_if_fail (timing != NULL, FALSE);
  g_return_val_if_fail (word != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  return append_to (timing->words, timing, start, duration, word, flags, TRUE, error);
}

gboolean
th_timing_append_word (ThTiming *timing, gint64 start, gint64 duration, const char *word,
                       GError **error)
{
  return th_timing_append_word_full (timing, start, duration, word, 0, error);
}

void
th_timing_add_event (ThTiming *timing, const char *type, gint64 sample,
                     gint64 text_position, const char *id)
{
  ThTimingEvent ev;

  g_return_if_fail (timing != NULL);
  g_return_if_fail (type != NULL);

  ev.type = g_strdup (type);
  ev.sample = sample;
  ev.text_position = text_position;
  ev.id = g_strdup (id);
  g_array_append_val (timing->events, ev);
}

void
th_timing_mark_word_starts (ThTiming *timing)
{
  guint j = 0;

  g_return_if_fail (timing != NULL);

  for (guint w = 0; w < timing->words->len; w++) {
    const ThSegment *word = &g_array_index (timing->words, ThSegment, w);
    gint64 word_end = word->start + word->duration;

    if (word->flags & TH_SEGMENT_PAUSE)
      continue;
    /* both lists are sorted: the pointer only moves forward */
    while (j < timing->segments->len
           && g_array_index (timing->segments, ThSegment, j).start
                  < word->start - TH_TIMING_TOLERANCE)
      j++;
    for (guint k = j; k < timing->segments->len; k++) {
      ThSegment *seg = &g_array_index (timing->segments, ThSegment, k);
      if (seg->start >= word_end)
        break;
      if (!(seg->flags & TH_SEGMENT_PAUSE)) {
        seg->flags |= TH_SEGMENT_WORD_START;
        break;
      }
    }
  }
}

/* ---- accessors ---------------------------------------------------------- */

guint
th_timing_n_segments (const ThTiming *timing)
{
  g_return_val_if_fail (timing != NULL, 0);
  return timing->segments->len;
}

const ThSegment *
th_timing_segment (const ThTiming *timing, guint i)
{
  g_return_val_if_fail (timing != NULL, NULL);
  g_return_val_if_fail (i < timing->segments->len, NULL);
  return &g_array_index (timing->segments, ThSegment, i);
}

static gint64
array_end (const GArray *array)
{
  const ThSegment *last;

  if (array->len == 0)
    return 0;
  last = &g_array_index (array, ThSegment, array->len - 1);
  return last->start + last->duration;
}

gint64
th_timing_end (const ThTiming *timing)
{
  g_return_val_if_fail (timing != NULL, 0);
  return MAX (array_end (timing->segments), array_end (timing->words));
}

void
th_timing_set_alphabet (ThTiming *timing, ThAlphabet alphabet)
{
  g_return_if_fail (timing != NULL);
  g_return_if_fail (alphabet < TH_N_ALPHABETS);

  timing->alphabet = alphabet;
  for (guint i = 0; i < timing->segments->len; i++) {
    ThSegment *seg = &g_array_index (timing->segments, ThSegment, i);
    seg->phoneme = map_symbol (timing, seg->symbol, &seg->flags);
  }
}

static gboolean
is_ascii (const char *s)
{
  for (; *s; s++)
    if ((guchar) *s >= 0x80)
      return FALSE;
  return TRUE;
}

/* "AH0", "ER1": a known ARPAbet vowel in upper case with a stress digit. (espeak's
 * "I2" or "E2" are no ARPAbet symbols, so they do not count.) */
static gboolean
is_stressed_arpabet (const char *s)
{
  gsize len = strlen (s);
  ThPhoneme ph;

  if (len < 2 || s[len - 1] < '0' || s[len - 1] > '2')
    return FALSE;
  for (gsize i = 0; i + 1 < len; i++)
    if (!g_ascii_isupper (s[i]))
      return FALSE;
  return th_phoneme_lookup (TH_ALPHABET_ARPABET, s, &ph, NULL) && th_phoneme_is_vowel (ph);
}

ThAlphabet
th_timing_guess_alphabet (const ThTiming *timing)
{
  /* the order breaks ties: ARPAbet is what aligners and HTK write most */
  static const ThAlphabet candidates[] = {
    TH_ALPHABET_ARPABET, TH_ALPHABET_SAMPA, TH_ALPHABET_IPA, TH_ALPHABET_ESPEAK,
  };
  guint known[G_N_ELEMENTS (candidates)] = { 0 };
  gboolean stressed = FALSE;
  guint best = 0;

  g_return_val_if_fail (timing != NULL, TH_ALPHABET_AUTO);

  for (guint i = 0; i < timing->segments->len; i++) {
    const ThSegment *seg = &g_array_index (timing->segments, ThSegment, i);
    ThPhoneme ph;

    if (seg->flags & TH_SEGMENT_PAUSE)
      continue;
    if (!is_ascii (seg->symbol))
      return TH_ALPHABET_IPA;
    stressed = stressed || is_stressed_arpabet (seg->symbol);
    for (guint c = 0; c < G_N_ELEMENTS (candidates); c++)
      if (th_phoneme_lookup (candidates[c], seg->symbol, &ph, NULL))
        known[c]++;
  }
  if (stressed)
    return TH_ALPHABET_ARPABET;
  for (guint c = 1; c < G_N_ELEMENTS (candidates); c++)
    if (known[c] > known[best])
      best = c;
  return known[best] > 0 ? candidates[best] : TH_ALPHABET_AUTO;
}

/* ---- frame grid --------------------------------------------------------- */

gint64
th_frame_time (guint64 frame, int fps_n, int fps_d)
{
  unsigned __int128 t;

  g_return_val_if_fail (fps_n > 0 && fps_d > 0, 0);

  /* < 2^64 * 2^31 * 2^30: no overflow in 128 bits, and no rounding ever adds up */
  t = (unsigned __int128) frame * (guint64) fps_d * (guint64) TH_SECOND / (guint64) fps_n;
  return t > G_MAXINT64 ? G_MAXINT64 : (gint64) t;
}

gboolean
th_frame_rate_parse (const char *text, int *fps_n, int *fps_d)
{
  char *end;
  guint64 n, d = 1;

  g_return_val_if_fail (text != NULL, FALSE);
  n = g_ascii_strtoull (text, &end, 10);
  if (end == text || !g_ascii_isdigit (*text))
    return FALSE;
  if (*end == '/') {
    const char *den = end + 1;
    if (!g_ascii_isdigit (*den))
      return FALSE;
    d = g_ascii_strtoull (den, &end, 10);
  }
  if (*end || n == 0 || d == 0 || n > G_MAXINT32 || d > G_MAXINT32 || n > 1000 * d)
    return FALSE;
  *fps_n = (int) n;
  *fps_d = (int) d;
  return TRUE;
}

guint64
th_frame_count (gint64 duration, int fps_n, int fps_d)
{
  unsigned __int128 num, den;

  g_return_val_if_fail (fps_n > 0 && fps_d > 0, 0);

  if (duration <= 0)
    return 0;
  /* the frames whose th_frame_time lies before DURATION */
  num = (unsigned __int128) duration * (guint64) fps_n;
  den = (unsigned __int128) fps_d * (guint64) TH_SECOND;
  return (guint64) ((num + den - 1) / den);
}

guint8 *
th_timing_sample_frames (const ThTiming *timing, int fps_n, int fps_d, guint64 n_frames)
{
  guint8 *frames;
  guint j = 0;

  g_return_val_if_fail (timing != NULL, NULL);
  g_return_val_if_fail (fps_n > 0 && fps_d > 0, NULL);

  frames = g_new0 (guint8, MAX (n_frames, 1));
  for (guint64 i = 0; i < n_frames; i++) {
    gint64 start = th_frame_time (i, fps_n, fps_d);
    gint64 t = start + (th_frame_time (i + 1, fps_n, fps_d) - start) / 2;
    const ThSegment *seg = NULL;

    /* frame times only grow: one pass over the segments */
    while (j < timing->segments->len) {
      seg = &g_array_index (timing->segments, ThSegment, j);
      if (seg->start + seg->duration > t)
        break;
      j++;
    }
    if (j < timing->segments->len && seg->start <= t)
      frames[i] = seg->phoneme;
    else
      frames[i] = TH_PH_SIL;
  }
  return frames;
}

/* ---- conversions for the readers ---------------------------------------- */

gboolean
th_timing_seconds_to_ns (double seconds, gint64 *ns, GError **error)
{
  double v = seconds * 1e9;

  if (!isfinite (v) || fabs (v) > (double) TH_TIMING_MAX_TIME) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
                 "Time %g s is not finite or past the limit of 1000 hours", seconds);
    return FALSE;
  }
  *ns = (gint64) llround (v);
  return TRUE;
}

static gboolean
set_not_a_number (const char *text, gsize len, const char *what, GError **error)
{
  g_autofree char *copy = g_strndup (text, MIN (len, 40));
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
               "\"%s\" is not %s", copy, what);
  return FALSE;
}

static gboolean
set_too_large (const char *text, gsize len, GError **error)
{
  g_autofree char *copy = g_strndup (text, MIN (len, 40));
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_VALUE,
               "%s is out of range (the limit is 1000 hours)", copy);
  return FALSE;
}

/* The digits of a decimal number without leading zeros, and its power of ten. */
typedef struct {
  char digits[20];  /* enough for anything below 10^19, more is out of range anyway */
  guint n;          /* significant digits seen (may exceed sizeof digits) */
  gint64 exp10;     /* value = digits * 10^exp10 */
  gboolean negative;
} Decimal;

static void
decimal_add_digit (Decimal *d, char c, gboolean frac)
{
  if (d->n == 0 && c == '0') {
    d->exp10 -= frac;       /* a leading zero only moves the point */
  } else if (d->n < sizeof d->digits) {
    d->digits[d->n++] = c;
    d->exp10 -= frac;
  } else {
    d->exp10 += !frac;      /* a digit past our precision still scales the value */
  }
}

static gboolean
decimal_parse (const char *t, gsize len, Decimal *d)
{
  gsize i = 0, n_digits = 0, exp_start;
  gint64 exp = 0;
  gboolean frac = FALSE, exp_negative = FALSE;

  memset (d, 0, sizeof *d);
  if (i < len && (t[i] == '-' || t[i] == '+'))
    d->negative = t[i++] == '-';
  for (; i < len; i++) {
    if (t[i] == '.' && !frac)
      frac = TRUE;
    else if (!g_ascii_isdigit (t[i]))
      break;
    else {
      decimal_add_digit (d, t[i], frac);
      n_digits++;
    }
  }
  if (n_digits == 0)
    return FALSE;
  if (i < len && (t[i] == 'e' || t[i] == 'E')) {
    i++;
    if (i < len && (t[i] == '-' || t[i] == '+'))
      exp_negative = t[i++] == '-';
    for (exp_start = i; i < len && g_ascii_isdigit (t[i]); i++)
      exp = MIN (exp * 10 + (t[i] - '0'), G_GINT64_CONSTANT (1000000000));
    if (i == exp_start)
      return FALSE;
  }
  d->exp10 += exp_negative ? -exp : exp;
  return i == len;
}

gboolean
th_timing_parse_seconds (const char *text, gsize len, gint64 *ns, GError **error)
{
  Decimal d;
  gint64 k;   /* digits of D that lie in the integer part of the ns value */
  guint64 value = 0;

  g_return_val_if_fail (text != NULL || len == 0, FALSE);

  if (!decimal_parse (text, len, &d))
    return set_not_a_number (text, len, "a number", error);
  if (d.n == 0) {
    *ns = 0;
    return TRUE;
  }
  /* ns = D * 10^(exp10 + 9): keep the first K digits, round on the next one */
  k = (gint64) d.n + d.exp10 + 9;
  if (k > 17)
    return set_too_large (text, len, error);
  for (gint64 i = 0; i < k; i++)
    value = value * 10 + (i < (gint64) d.n ? (guint64) (d.digits[i] - '0') : 0);
  if (k >= 0 && k < (gint64) d.n && d.digits[k] >= '5')
    value++;
  if (value > (guint64) TH_TIMING_MAX_TIME)
    return set_too_large (text, len, error);
  *ns = d.negative ? -(gint64) value : (gint64) value;
  return TRUE;
}

gboolean
th_timing_parse_int (const char *text, gsize len, gint64 max, gint64 *value, GError **error)
{
  gsize i = 0;
  gboolean negative = FALSE;
  guint64 v = 0;

  g_return_val_if_fail (text != NULL || len == 0, FALSE);

  if (i < len && (text[i] == '-' || text[i] == '+'))
    negative = text[i++] == '-';
  if (i == len)
    return set_not_a_number (text, len, "an integer", error);
  for (; i < len; i++) {
    if (!g_ascii_isdigit (text[i]))
      return set_not_a_number (text, len, "an integer", error);
    v = MIN (v * 10 + (guint64) (text[i] - '0'), (guint64) G_MAXINT64);
  }
  if (v > (guint64) max)
    return set_too_large (text, len, error);
  *value = negative ? -(gint64) v : (gint64) v;
  return TRUE;
}

char *
th_timing_format_seconds (gint64 ns)
{
  guint64 a = ns < 0 ? -(guint64) ns : (guint64) ns;
  guint64 frac = a % (guint64) TH_SECOND;
  char digits[10];
  int n = 9;

  if (frac == 0)
    return g_strdup_printf ("%s%" G_GUINT64_FORMAT, ns < 0 ? "-" : "", a / TH_SECOND);
  g_snprintf (digits, sizeof digits, "%09" G_GUINT64_FORMAT, frac);
  while (digits[n - 1] == '0')
    n--;
  digits[n] = '\0';
  return g_strdup_printf ("%s%" G_GUINT64_FORMAT ".%s", ns < 0 ? "-" : "", a / TH_SECOND,
                          digits);
}

/* ASCII text in UTF-16: in the first pairs of bytes one byte of each is NUL. */
static gboolean
looks_like_utf16 (const char *data, gsize len)
{
  guint pairs = 0, nul_even = 0, nul_odd = 0;
  for (gsize i = 0; i + 1 < len && pairs < 32; i += 2, pairs++) {
    nul_even += data[i] == '\0' && data[i + 1] != '\0';
    nul_odd += data[i] != '\0' && data[i + 1] == '\0';
  }
  return pairs >= 2 && (nul_even == pairs || nul_odd == pairs);
}

gboolean
th_timing_check_utf8 (const char *data, gsize len, GError **error)
{
  const char *end;
  guint line = 1;

  if (len == 0 || g_utf8_validate_len (data, len, &end))
    return TRUE;
  for (const char *p = data; p < end; p++)
    line += *p == '\n';
  if (looks_like_utf16 (data, len))
    g_set_error_literal (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING,
                         "UTF-16 without a byte-order mark (a NUL byte by every character): "
                         "save the file as UTF-8, or as UTF-16 with a BOM (TextGrids only)");
  else if (*end == '\0')
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING,
                 "Line %u: NUL byte at byte %" G_GSIZE_FORMAT " (binary data, not a text file)",
                 line, (gsize) (end - data));
  else
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING,
                 "Line %u: invalid UTF-8 at byte %" G_GSIZE_FORMAT " (save the file as UTF-8)",
                 line, (gsize) (end - data));
  return FALSE;
}

guint
th_timing_split_fields (const char *line, ThField *fields, guint max_fields)
{
  guint n = 0;
  const char *p = line;

  for (;;) {
    const char *start;
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\v' || *p == '\f')
      p++;
    if (*p == '\0')
      return n;
    start = p;
    while (*p && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\v' && *p != '\f')
      p++;
    if (n < max_fields) {
      fields[n].text = start;
      fields[n].len = (gsize) (p - start);
      fields[n].column = (guint) (start - line) + 1;
    }
    n++;
  }
}

gboolean
th_timing_parse_interval (const ThField *f, gint64 unit, guint lineno, gint64 *start,
                          gint64 *end, GError **error)
{
  const ThField *bad = NULL;

  if (!th_timing_parse_int (f[0].text, f[0].len, TH_TIMING_MAX_TIME / unit, start, error))
    bad = &f[0];
  else if (!th_timing_parse_int (f[1].text, f[1].len, TH_TIMING_MAX_TIME / unit, end, error))
    bad = &f[1];
  if (bad) {
    g_prefix_error (error, "Line %u, column %u: ", lineno, bad->column);
    return FALSE;
  }
  *start *= unit;
  *end *= unit;
  return TRUE;
}
