/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-json-check.c: strict JSON syntax (RFC 8259) before json-glib sees it.
 *
 * json-glib recurses once per nesting level (a 200 KB file of '[' overflows the
 * stack), accepts lone UTF-16 surrogates ("\ud800", which then make text that is not
 * UTF-8), "\u0000" (which cuts a C string short), leading zeros and unknown escapes,
 * and reports errors as "<data>:1:8: Parse error: scanner: unknown error". This
 * checker walks the text once, with the nesting bounded, and says where and what.
 * The text must be valid UTF-8 already (th_timing_check_utf8).
 */
#include "th-timing.h"

#include <string.h>

typedef struct {
  const char *p, *end;
  const char *line_start;
  guint line;
  guint depth;
  GError **error;
} Scan;

static gboolean
fail (Scan *s, const char *format, ...) G_GNUC_PRINTF (2, 3);

static gboolean
fail (Scan *s, const char *format, ...)
{
  g_autofree char *what = NULL;
  va_list args;
  glong column = g_utf8_strlen (s->line_start, s->p - s->line_start) + 1;

  va_start (args, format);
  what = g_strdup_vprintf (format, args);
  va_end (args);
  g_set_error (s->error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
               "Line %u, column %ld: %s (the file is no valid JSON)", s->line, column, what);
  return FALSE;
}

/* "the end of the file" or “c” for the character at P. */
static char *
describe_here (const Scan *s)
{
  const char *next;
  if (s->p >= s->end)
    return g_strdup ("the end of the file");
  next = g_utf8_find_next_char (s->p, s->end);
  if (next == NULL)
    next = s->end;
  if ((guchar) *s->p < 0x20)
    return g_strdup_printf ("control character U+%04X", (guint) (guchar) *s->p);
  return g_strdup_printf ("“%.*s”", (int) (next - s->p), s->p);
}

static gboolean
unexpected (Scan *s, const char *expected)
{
  g_autofree char *found = describe_here (s);
  return fail (s, "expected %s, found %s", expected, found);
}

static void
skip_space (Scan *s)
{
  while (s->p < s->end) {
    char c = *s->p;
    if (c == '\n') {
      s->line++;
      s->line_start = s->p + 1;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      return;
    }
    s->p++;
  }
}

static int
hex_value (char c)
{
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

/* The four hex digits after "\u" at P (P at the backslash), or -1. */
static int
read_u_escape (const Scan *s, const char *p)
{
  int v = 0;
  if (s->end - p < 6 || p[1] != 'u')
    return -1;
  for (int i = 2; i < 6; i++) {
    int h = hex_value (p[i]);
    if (h < 0)
      return -1;
    v = v * 16 + h;
  }
  return v;
}

static gboolean
scan_string (Scan *s)
{
  s->p++; /* the opening quote */
  while (s->p < s->end) {
    guchar c = (guchar) *s->p;
    if (c == '"') {
      s->p++;
      return TRUE;
    }
    if (c < 0x20)
      return fail (s, "control character U+%04X inside a string (write it as \\u%04X)", c, c);
    if (c != '\\') {
      s->p++;
      continue;
    }
    if (s->p + 1 >= s->end)
      break;
    if (strchr ("\"\\/bfnrt", s->p[1]) != NULL && s->p[1] != '\0') {
      s->p += 2;
    } else if (s->p[1] == 'u') {
      int u = read_u_escape (s, s->p);
      if (u < 0)
        return fail (s, "\\u needs four hex digits");
      if (u == 0)
        return fail (s, "\\u0000 (NUL) is not allowed in a string");
      if (u >= 0xDC00 && u <= 0xDFFF)
        return fail (s, "\\u%04X is the second half of a UTF-16 surrogate pair without "
                        "its first", (guint) u);
      if (u >= 0xD800 && u <= 0xDBFF) {
        int low = read_u_escape (s, s->p + 6);
        if (s->p + 6 >= s->end || s->p[6] != '\\' || low < 0xDC00 || low > 0xDFFF)
          return fail (s, "\\u%04X is half a UTF-16 surrogate pair (a lone surrogate is no "
                          "character)", (guint) u);
        s->p += 6;
      }
      s->p += 6;
    } else {
      g_autofree char *found = NULL;
      s->p++;
      found = describe_here (s);
      s->p--;
      return fail (s, "\\ followed by %s is no JSON escape (\\\" \\\\ \\/ \\b \\f \\n \\r \\t "
                      "\\uXXXX)", found);
    }
  }
  return unexpected (s, "the closing “\"” of the string");
}

static gboolean
scan_digits (Scan *s, const char *what)
{
  if (s->p >= s->end || !g_ascii_isdigit (*s->p))
    return unexpected (s, what);
  while (s->p < s->end && g_ascii_isdigit (*s->p))
    s->p++;
  return TRUE;
}

static gboolean
scan_number (Scan *s)
{
  if (*s->p == '-')
    s->p++;
  if (s->p < s->end && *s->p == '0') {
    s->p++;
    if (s->p < s->end && g_ascii_isdigit (*s->p))
      return fail (s, "a number with a leading zero");
  } else if (!scan_digits (s, "a digit")) {
    return FALSE;
  }
  if (s->p < s->end && *s->p == '.') {
    s->p++;
    if (!scan_digits (s, "a digit after the decimal point"))
      return FALSE;
  }
  if (s->p < s->end && (*s->p == 'e' || *s->p == 'E')) {
    s->p++;
    if (s->p < s->end && (*s->p == '+' || *s->p == '-'))
      s->p++;
    if (!scan_digits (s, "a digit of the exponent"))
      return FALSE;
  }
  return TRUE;
}

static gboolean
scan_literal (Scan *s, const char *word)
{
  gsize n = strlen (word);
  if ((gsize) (s->end - s->p) < n || memcmp (s->p, word, n) != 0)
    return unexpected (s, "a value (object, array, string, number, true, false or null)");
  s->p += n;
  return TRUE;
}

static gboolean scan_value (Scan *s);

/* An object or an array: OPEN at P, values (objects: "name": value) up to CLOSE. */
static gboolean
scan_container (Scan *s, gboolean object)
{
  const char close = object ? '}' : ']';

  if (++s->depth > TH_TIMING_JSON_MAX_DEPTH) {
    glong column = g_utf8_strlen (s->line_start, s->p - s->line_start) + 1;
    g_set_error (s->error, TH_TIMING_ERROR, TH_TIMING_ERROR_PARSE,
                 "Line %u, column %ld: JSON nested deeper than %d levels, which no timing file "
                 "is (is it the right file?)", s->line, column, TH_TIMING_JSON_MAX_DEPTH);
    return FALSE;
  }
  s->p++;
  skip_space (s);
  if (s->p < s->end && *s->p == close) {
    s->p++;
    s->depth--;
    return TRUE;
  }
  for (;;) {
    if (object) {
      if (s->p >= s->end || *s->p != '"')
        return unexpected (s, "a member name in quotes");
      if (!scan_string (s))
        return FALSE;
      skip_space (s);
      if (s->p >= s->end || *s->p != ':')
        return unexpected (s, "“:” after the member name");
      s->p++;
      skip_space (s);
    }
    if (!scan_value (s))
      return FALSE;
    skip_space (s);
    if (s->p < s->end && *s->p == ',') {
      s->p++;
      skip_space (s);
      if (s->p < s->end && *s->p == close)
        return fail (s, "a comma before “%c”", close);
      continue;
    }
    if (s->p < s->end && *s->p == close) {
      s->p++;
      s->depth--;
      return TRUE;
    }
    return unexpected (s, object ? "“,” or “}”" : "“,” or “]”");
  }
}

static gboolean
scan_value (Scan *s)
{
  if (s->p >= s->end)
    return unexpected (s, "a value");
  switch (*s->p) {
  case '{':
    return scan_container (s, TRUE);
  case '[':
    return scan_container (s, FALSE);
  case '"':
    return scan_string (s);
  case 't':
    return scan_literal (s, "true");
  case 'f':
    return scan_literal (s, "false");
  case 'n':
    return scan_literal (s, "null");
  default:
    if (*s->p == '-' || g_ascii_isdigit (*s->p))
      return scan_number (s);
    return unexpected (s, "a value (object, array, string, number, true, false or null)");
  }
}

gboolean
th_timing_check_json (const char *data, gsize len, guint first_line, GError **error)
{
  Scan s = { data, data + len, data, first_line, 0, error };

  g_return_val_if_fail (data != NULL || len == 0, FALSE);

  skip_space (&s);
  if (!scan_value (&s))
    return FALSE;
  skip_space (&s);
  if (s.p < s.end) {
    g_autofree char *found = describe_here (&s);
    return fail (&s, "%s after the end of the JSON value", found);
  }
  return TRUE;
}
