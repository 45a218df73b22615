/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-textgrid.c: Praat TextGrid, read in the long and the short text form,
 * written in the long form.
 *
 * Both text forms hold the same values in the same order; the long form only adds
 * labels ("xmin =", "intervals [1]:"). So one tokenizer that keeps numbers, strings
 * and <flags> and skips everything else reads both, as Praat itself does.
 *
 * Tiers: the one named phones/phone/phonemes/segments gives the segments, one named
 * words/word the word level; a lone tier gives the segments. Empty labels are not
 * kept: the gaps they leave are silence (what th_timing_to_textgrid writes back).
 */
#include "th-timing.h"

#include <string.h>

/* ---- tokenizer ---------------------------------------------------------- */

typedef enum {
  TOK_EOF,
  TOK_NUMBER,
  TOK_STRING,
  TOK_FLAG,     /* <exists>, <absent> */
} TokenType;

typedef struct {
  TokenType type;
  const char *text;   /* numbers and flags: into the data */
  gsize len;
  GString *string;    /* strings, unescaped */
  guint line, column;
} Token;

typedef struct {
  const char *p, *end, *line_start;
  guint line;
  GString *string;    /* reused for every string token */
} Lexer;

static void
lexer_newline (Lexer *lx)
{
  lx->line++;
  lx->line_start = lx->p + 1;
}

static gboolean
is_number_start (const Lexer *lx)
{
  const char *p = lx->p;

  if (p < lx->end && (*p == '-' || *p == '+'))
    p++;
  if (p < lx->end && *p == '.')
    p++;
  return p < lx->end && g_ascii_isdigit (*p);
}

static gboolean
lex_string (Lexer *lx, Token *tok, GError **error)
{
  g_string_truncate (lx->string, 0);
  for (lx->p++; lx->p < lx->end; lx->p++) {
    if (*lx->p == '"') {
      /* "" is an escaped quote */
      if (lx->p + 1 < lx->end && lx->p[1] == '"') {
        g_string_append_c (lx->string, '"');
        lx->p++;
        continue;
      }
      lx->p++;
      tok->type = TOK_STRING;
      tok->string = lx->string;
      return TRUE;
    }
    if (*lx->p == '\n')
      lexer_newline (lx);
    g_string_append_c (lx->string, *lx->p);
  }
  g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
               "Line %u, column %u: string not terminated", tok->line, tok->column);
  return FALSE;
}

static gboolean
lex_flag (Lexer *lx, Token *tok, GError **error)
{
  const char *start = ++lx->p;

  while (lx->p < lx->end && *lx->p != '>' && *lx->p != '\n')
    lx->p++;
  if (lx->p == lx->end || *lx->p != '>') {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: flag not terminated by '>'", tok->line, tok->column);
    return FALSE;
  }
  tok->type = TOK_FLAG;
  tok->text = start;
  tok->len = (gsize) (lx->p - start);
  lx->p++;
  return TRUE;
}

static void
lex_skip_until (Lexer *lx, char stop)
{
  while (lx->p < lx->end && *lx->p != stop && *lx->p != '\n')
    lx->p++;
}

/* Whether WORD stands where the long form has a value: after '=' (and a sign), as
 * "xmax = nan" or "xmin = -inf". Skipped as a label it would let the next token
 * (a flag, a string) be reported as the unexpected one. */
static gboolean
follows_equals (const Lexer *lx, const char *word)
{
  const char *p = word;
  while (p > lx->line_start && (p[-1] == ' ' || p[-1] == '\t'))
    p--;
  if (p > lx->line_start && (p[-1] == '-' || p[-1] == '+'))
    p--;
  while (p > lx->line_start && (p[-1] == ' ' || p[-1] == '\t'))
    p--;
  return p > lx->line_start && p[-1] == '=';
}

/* The next number, string or flag; labels, "[index]" and "!" comments are skipped. */
static gboolean
lexer_next (Lexer *lx, Token *tok, GError **error)
{
  memset (tok, 0, sizeof *tok);
  while (lx->p < lx->end) {
    char c = *lx->p;

    tok->line = lx->line;
    tok->column = (guint) (lx->p - lx->line_start) + 1;
    if (c == '"')
      return lex_string (lx, tok, error);
    if (c == '<')
      return lex_flag (lx, tok, error);
    if (is_number_start (lx)) {
      tok->type = TOK_NUMBER;
      tok->text = lx->p;
      while (lx->p < lx->end && *lx->p && strchr ("0123456789.eE+-", *lx->p))
        lx->p++;
      tok->len = (gsize) (lx->p - tok->text);
      return TRUE;
    }
    if (g_ascii_isalpha (c) || c == '_') {
      const char *word = lx->p;
      /* a label: digits inside it are no numbers */
      while (lx->p < lx->end && (g_ascii_isalnum (*lx->p) || *lx->p == '_'))
        lx->p++;
      if (follows_equals (lx, word)) {
        g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                     "Line %u, column %u: “%.*s” is no value: expected a number, a \"string\" "
                     "or a <flag> after '='", tok->line, tok->column,
                     (int) MIN (lx->p - word, 40), word);
        return FALSE;
      }
      continue;
    }
    if (c == '!') {
      lex_skip_until (lx, '\n');   /* the newline is counted next round */
      continue;
    }
    if (c == '[') {
      lex_skip_until (lx, ']');
      if (lx->p < lx->end && *lx->p == ']')
        lx->p++;
      continue;
    }
    if (c == '\n')
      lexer_newline (lx);
    lx->p++;
  }
  tok->type = TOK_EOF;
  tok->line = lx->line;
  tok->column = (guint) (lx->p - lx->line_start) + 1;
  return TRUE;
}

static const char *const token_names[] = { "end of data", "number", "string", "flag" };

/* The next token, which must be of TYPE (WHAT names it in the message). */
static gboolean
expect (Lexer *lx, TokenType type, const char *what, Token *tok, GError **error)
{
  if (!lexer_next (lx, tok, error))
    return FALSE;
  if (tok->type != type) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: expected %s (a %s), found %s", tok->line, tok->column,
                 what, token_names[type], tok->type == TOK_EOF ? "the end of the data"
                                                               : token_names[tok->type]);
    return FALSE;
  }
  return TRUE;
}

static gboolean
expect_time (Lexer *lx, const char *what, gint64 *ns, guint *line, GError **error)
{
  Token tok;

  if (!expect (lx, TOK_NUMBER, what, &tok, error))
    return FALSE;
  if (line)
    *line = tok.line;
  if (!th_timing_parse_seconds (tok.text, tok.len, ns, error)) {
    g_prefix_error (error, "Line %u, column %u: ", tok.line, tok.column);
    return FALSE;
  }
  return TRUE;
}

static gboolean
expect_count (Lexer *lx, const char *what, guint *count, GError **error)
{
  Token tok;
  gint64 v;

  if (!expect (lx, TOK_NUMBER, what, &tok, error))
    return FALSE;
  if (!th_timing_parse_int (tok.text, tok.len, G_MAXINT32, &v, error) || v < 0) {
    g_clear_error (error);
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: %s is not a count", tok.line, tok.column, what);
    return FALSE;
  }
  *count = (guint) v;
  return TRUE;
}

static gboolean
expect_string (Lexer *lx, const char *what, char **out, guint *line, GError **error)
{
  Token tok;

  if (!expect (lx, TOK_STRING, what, &tok, error))
    return FALSE;
  if (line)
    *line = tok.line;
  *out = g_strdup (tok.string->str);
  return TRUE;
}

/* ---- tiers -------------------------------------------------------------- */

typedef struct {
  gint64 start, end;   /* TextTier: end unused */
  char *text;
  guint line;
} Item;

typedef struct {
  char *name;
  gboolean points;     /* TextTier */
  gint64 xmin, xmax;
  GArray *items;       /* of Item */
} Tier;

static void
item_clear (gpointer data)
{
  g_free (((Item *) data)->text);
}

static void
tier_clear (gpointer data)
{
  Tier *tier = data;
  g_free (tier->name);
  if (tier->items)
    g_array_unref (tier->items);
}

static gboolean
read_item (Lexer *lx, gboolean points, Item *item, GError **error)
{
  if (!expect_time (lx, points ? "point time" : "interval start", &item->start, &item->line,
                    error))
    return FALSE;
  if (!points && !expect_time (lx, "interval end", &item->end, NULL, error))
    return FALSE;
  return expect_string (lx, points ? "point mark" : "interval text", &item->text, NULL, error);
}

static gboolean
read_tier (Lexer *lx, Tier *tier, GError **error)
{
  g_autofree char *klass = NULL;
  guint line, count;

  if (!expect_string (lx, "tier class", &klass, &line, error))
    return FALSE;
  if (strcmp (klass, "IntervalTier") == 0) {
    tier->points = FALSE;
  } else if (strcmp (klass, "TextTier") == 0) {
    tier->points = TRUE;
  } else {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u: unknown tier class \"%s\"", line, klass);
    return FALSE;
  }
  if (!expect_string (lx, "tier name", &tier->name, NULL, error)
      || !expect_time (lx, "tier xmin", &tier->xmin, NULL, error)
      || !expect_time (lx, "tier xmax", &tier->xmax, NULL, error)
      || !expect_count (lx, "item count", &count, error))
    return FALSE;
  tier->items = g_array_new (FALSE, TRUE, sizeof (Item));
  g_array_set_clear_func (tier->items, item_clear);
  /* no preallocation: a huge count in a short file ends at EOF, not in malloc */
  for (guint i = 0; i < count; i++) {
    Item item = { 0 };
    if (!read_item (lx, tier->points, &item, error)) {
      item_clear (&item);
      return FALSE;
    }
    g_array_append_val (tier->items, item);
  }
  return TRUE;
}

static gboolean
read_header (Lexer *lx, gboolean *has_tiers, GError **error)
{
  g_autofree char *file_type = NULL, *object_class = NULL;
  gint64 xmin, xmax;
  Token tok;

  if (!expect_string (lx, "file type", &file_type, NULL, error)
      || !expect_string (lx, "object class", &object_class, NULL, error))
    return FALSE;
  if (!g_str_has_prefix (file_type, "ooTextFile") || strcmp (object_class, "TextGrid") != 0) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Not a Praat TextGrid text file (\"%s\", \"%s\")", file_type, object_class);
    return FALSE;
  }
  if (!expect_time (lx, "xmin", &xmin, NULL, error)
      || !expect_time (lx, "xmax", &xmax, NULL, error)
      || !expect (lx, TOK_FLAG, "<exists> or <absent>", &tok, error))
    return FALSE;
  *has_tiers = tok.len == 6 && memcmp (tok.text, "exists", 6) == 0;
  if (!*has_tiers && !(tok.len == 6 && memcmp (tok.text, "absent", 6) == 0)) {
    g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %u: expected <exists> or <absent>", tok.line, tok.column);
    return FALSE;
  }
  return TRUE;
}

static GArray *
read_tiers (const char *text, gsize len, GError **error)
{
  Lexer lx = { text, text + len, text, 1, g_string_new (NULL) };
  g_autoptr (GArray) tiers = g_array_new (FALSE, TRUE, sizeof (Tier));
  gboolean has_tiers, ok;
  guint count = 0;

  g_array_set_clear_func (tiers, tier_clear);
  ok = read_header (&lx, &has_tiers, error)
       && (!has_tiers || expect_count (&lx, "tier count", &count, error));
  for (guint i = 0; ok && i < count; i++) {
    Tier tier = { 0 };
    ok = read_tier (&lx, &tier, error);
    g_array_append_val (tiers, tier);
  }
  g_string_free (lx.string, TRUE);
  return ok ? g_steal_pointer (&tiers) : NULL;
}

/* ---- tiers to a timing -------------------------------------------------- */

/* NAME is one of NAMES, case-insensitive; MFA's "speaker - phones" counts too. */
static gboolean
tier_is (const Tier *tier, const char *const *names)
{
  const char *name = tier->name;
  const char *dash = g_strrstr (name, " - ");

  if (dash)
    name = dash + 3;
  for (; *names; names++)
    if (g_ascii_strcasecmp (name, *names) == 0)
      return TRUE;
  return FALSE;
}

static const char *const phone_names[] = { "phones", "phone", "phonemes", "segments", NULL };
static const char *const word_names[] = { "words", "word", NULL };

/* Segments from the phone tier, else the first one that is not a word tier. */
static void
choose_tiers (GArray *tiers, int *seg_tier, int *word_tier)
{
  *seg_tier = *word_tier = -1;
  for (guint i = 0; i < tiers->len; i++) {
    const Tier *tier = &g_array_index (tiers, Tier, i);
    if (*seg_tier < 0 && tier_is (tier, phone_names))
      *seg_tier = (int) i;
    else if (*word_tier < 0 && tier_is (tier, word_names))
      *word_tier = (int) i;
  }
  for (guint i = 0; *seg_tier < 0 && i < tiers->len; i++)
    if ((int) i != *word_tier)
      *seg_tier = (int) i;
  if (*seg_tier < 0) {
    /* a lone word tier: the words are the segments */
    *seg_tier = *word_tier;
  }
}

/* The end of item I: an interval's own, a point's at the next point (the last one
 * at the tier's end). 0 when the item lasts no time (two points at one time). */
static gint64
item_end (const Tier *tier, guint i)
{
  const Item *item = &g_array_index (tier->items, Item, i);
  gint64 end;

  if (!tier->points)
    return item->end;
  if (i + 1 < tier->items->len)
    return g_array_index (tier->items, Item, i + 1).start;
  end = tier->xmax;
  return end > item->start ? end : item->start + TH_TIMING_LAST_MARK_DURATION;
}

static gboolean
add_tier (ThTiming *timing, const Tier *tier, gboolean words, GError **error)
{
  for (guint i = 0; i < tier->items->len; i++) {
    const Item *item = &g_array_index (tier->items, Item, i);
    g_autofree char *label = g_strstrip (g_strdup (item->text));
    gint64 end = item_end (tier, i);
    gboolean ok;

    if (*label == '\0' || (tier->points && end == item->start))
      continue;
    if (words && th_timing_is_pause_label (label))
      continue;
    if (words)
      ok = th_timing_append_word (timing, item->start, end - item->start, label, error);
    else
      ok = th_timing_append (timing, item->start, end - item->start, label, 0, error);
    if (!ok) {
      g_prefix_error (error, "Line %u: ", item->line);
      return FALSE;
    }
  }
  return TRUE;
}

static ThTiming *
timing_from_tiers (GArray *tiers, GError **error)
{
  g_autoptr (ThTiming) timing = NULL;
  int seg_tier, word_tier;
  const Tier *seg;

  choose_tiers (tiers, &seg_tier, &word_tier);
  if (seg_tier < 0)
    return th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
  seg = &g_array_index (tiers, Tier, seg_tier);
  if (seg_tier == word_tier) {
    timing = th_timing_new (TH_TIMING_WORDS, TH_ALPHABET_AUTO);
    if (!add_tier (timing, seg, FALSE, error) || !add_tier (timing, seg, TRUE, error))
      return NULL;
  } else {
    timing = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_AUTO);
    if (!add_tier (timing, seg, FALSE, error))
      return NULL;
    if (word_tier >= 0 && !add_tier (timing, &g_array_index (tiers, Tier, word_tier), TRUE,
                                     error))
      return NULL;
    th_timing_set_alphabet (timing, th_timing_guess_alphabet (timing));
  }
  th_timing_mark_word_starts (timing);
  return g_steal_pointer (&timing);
}

/* ---- encoding ----------------------------------------------------------- */

/* DATA as UTF-8 (Praat writes UTF-8, or UTF-16 with a BOM), NUL-terminated. */
static char *
decode (const char *data, gsize len, gsize *out_len, GError **error)
{
  const guchar *u = (const guchar *) data;
  const char *charset = NULL;
  char *text;

  if (len >= 2 && u[0] == 0xFF && u[1] == 0xFE)
    charset = "UTF-16LE";
  else if (len >= 2 && u[0] == 0xFE && u[1] == 0xFF)
    charset = "UTF-16BE";
  if (charset) {
    g_autoptr (GError) local = NULL;
    text = g_convert (data + 2, (gssize) (len - 2), "UTF-8", charset, NULL, out_len, &local);
    if (!text) {
      g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_ENCODING,
                   "Not valid %s: %s", charset, local->message);
      return NULL;
    }
  } else {
    if (len >= 3 && u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF) {
      data += 3;
      len -= 3;
    }
    text = g_strndup (data, len);
    *out_len = len;
  }
  if (!th_timing_check_utf8 (text, *out_len, error)) {
    g_free (text);
    return NULL;
  }
  return text;
}

static ThTiming *
textgrid_read (const char *data, gsize len, GError **error)
{
  g_autofree char *text = NULL;
  g_autoptr (GArray) tiers = NULL;
  gsize text_len;

  g_return_val_if_fail (data != NULL || len == 0, NULL);

  text = decode (data, len, &text_len, error);
  if (!text)
    return NULL;
  tiers = read_tiers (text, text_len, error);
  if (!tiers)
    return NULL;
  return timing_from_tiers (tiers, error);
}

/* Whether NEEDLE (ASCII) occurs in the first bytes of DATA, as UTF-8 or as UTF-16
 * (WIDTH 2, BIG_ENDIAN or not). */
static gboolean
contains (const char *data, gsize len, const char *needle, gsize width, gboolean big_endian)
{
  gsize n = strlen (needle), lo = width == 2 && big_endian, hi = 1 - lo;

  len = MIN (len, 512);
  for (gsize i = 0; i + n * width <= len; i++) {
    gsize k = 0;
    while (k < n && data[i + k * width + lo] == needle[k]
           && (width == 1 || data[i + k * width + hi] == '\0'))
      k++;
    if (k == n)
      return TRUE;
  }
  return FALSE;
}

static int
textgrid_probe (const char *data, gsize len)
{
  const guchar *u = (const guchar *) data;
  gboolean le = len >= 2 && u[0] == 0xFF && u[1] == 0xFE;
  gboolean be = len >= 2 && u[0] == 0xFE && u[1] == 0xFF;
  gsize width = le || be ? 2 : 1;
  int score = 0;

  if (contains (data, len, "ooTextFile", width, be))
    score = 60;
  if (contains (data, len, "TextGrid", width, be))
    score += 40;
  return score;
}

/* ---- writer ------------------------------------------------------------- */

static void
append_quoted (GString *out, const char *s)
{
  g_string_append_c (out, '"');
  for (; *s; s++) {
    if (*s == '"')
      g_string_append_c (out, '"');
    g_string_append_c (out, *s);
  }
  g_string_append_c (out, '"');
}

static void
append_time (GString *out, const char *indent, const char *label, gint64 ns)
{
  g_autofree char *s = th_timing_format_seconds (ns);
  g_string_append_printf (out, "%s%s = %s\n", indent, label, s);
}

static void
append_interval (GString *out, guint *n, gint64 start, gint64 end, const char *text)
{
  g_string_append_printf (out, "        intervals [%u]:\n", ++*n);
  append_time (out, "            ", "xmin", start);
  append_time (out, "            ", "xmax", end);
  g_string_append (out, "            text = ");
  append_quoted (out, text);
  g_string_append_c (out, '\n');
}

/* An IntervalTier of SEGMENTS covering [0, END], gaps as empty intervals. */
static void
append_tier (GString *out, guint index, const char *name, const GArray *segments, gint64 end)
{
  g_autoptr (GString) items = g_string_new (NULL);
  gint64 cursor = 0;
  guint n = 0;

  for (guint i = 0; i < segments->len; i++) {
    const ThSegment *seg = &g_array_index (segments, ThSegment, i);
    if (seg->start > cursor)
      append_interval (items, &n, cursor, seg->start, "");
    append_interval (items, &n, seg->start, seg->start + seg->duration, seg->symbol);
    cursor = seg->start + seg->duration;
  }
  if (cursor < end)
    append_interval (items, &n, cursor, end, "");

  g_string_append_printf (out, "    item [%u]:\n        class = \"IntervalTier\"\n", index);
  g_string_append (out, "        name = ");
  append_quoted (out, name);
  g_string_append_c (out, '\n');
  append_time (out, "        ", "xmin", 0);
  append_time (out, "        ", "xmax", end);
  g_string_append_printf (out, "        intervals: size = %u\n", n);
  g_string_append_len (out, items->str, (gssize) items->len);
}

char *
th_timing_to_textgrid (const ThTiming *timing)
{
  /* a word-level timing is one "words" tier; others get "phones" (+ "words") */
  gboolean words_only = timing && timing->kind == TH_TIMING_WORDS;
  gboolean with_words = timing && !words_only && timing->words->len > 0;
  GString *out;
  gint64 end;

  g_return_val_if_fail (timing != NULL, NULL);

  end = th_timing_end (timing);
  out = g_string_new ("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n");
  append_time (out, "", "xmin", 0);
  append_time (out, "", "xmax", end);
  g_string_append_printf (out, "tiers? <exists>\nsize = %u\nitem []:\n", with_words ? 2 : 1);
  append_tier (out, 1, words_only ? "words" : "phones", timing->segments, end);
  if (with_words)
    append_tier (out, 2, "words", timing->words, end);
  return g_string_free (out, FALSE);
}

const ThTimingReader th_timing_reader_textgrid = {
  .name = "textgrid",
  .description = "Praat TextGrid, long or short text form (UTF-8 or UTF-16)",
  .extensions = (const char *const[]) { "TextGrid", "textgrid", NULL },
  .probe = textgrid_probe,
  .read = textgrid_read,
};
