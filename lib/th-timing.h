/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing.h: timed phoneme (or word, or viseme) sequences, the readers and
 * writers of the timing formats people have, and sampling onto a video frame grid.
 *
 * Times are integer nanoseconds (as GStreamer's clock times) so that nothing drifts.
 */
#pragma once

#include <glib.h>

#include "th-phoneme.h"

G_BEGIN_DECLS

#define TH_SECOND G_GINT64_CONSTANT (1000000000)
/* Longest input we accept: 1000 hours. Bounds every product of times. */
#define TH_TIMING_MAX_TIME (G_GINT64_CONSTANT (3600000) * TH_SECOND)

typedef enum {
  TH_SEGMENT_WORD_START = 1 << 0, /* first segment of a word */
  TH_SEGMENT_STRESS = 1 << 1,     /* stressed vowel */
  TH_SEGMENT_PAUSE = 1 << 2,      /* silence or pause */
} ThSegmentFlags;

typedef struct {
  gint64 start;        /* ns from the start of the sequence */
  gint64 duration;     /* ns, > 0 */
  char *symbol;        /* as the source wrote it (UTF-8), owned */
  ThPhoneme phoneme;   /* mapped to the internal set; TH_PH_SIL for pauses */
  guint flags;         /* ThSegmentFlags */
} ThSegment;

/* What the segments of a sequence are. */
typedef enum {
  TH_TIMING_PHONEMES,
  TH_TIMING_WORDS,     /* e.g. GRID .align: symbols are words */
  TH_TIMING_VISEMES,   /* e.g. Polly: symbols are visemes, phoneme = representative */
} ThTimingKind;

/* One espeak-ng synthesis event, kept by the project's JSON format. */
typedef struct {
  char *type;          /* "phoneme", "word", "sentence", "end" ... owned */
  gint64 sample;       /* sample position in the synthesized audio */
  gint64 text_position;
  char *id;            /* phoneme mnemonic for phoneme events, owned, may be NULL */
} ThTimingEvent;

/* A timed sequence: segments sorted by start, not overlapping. Gaps between
 * segments are silence. */
typedef struct {
  ThTimingKind kind;
  ThAlphabet alphabet;      /* of the symbols */
  GArray *segments;         /* of ThSegment */
  GArray *words;            /* of ThSegment, the word level where the source has one */
  GArray *events;           /* of ThTimingEvent (may be empty) */
  guint sample_rate;        /* of the events' samples, 0 if none */
  char *text;               /* the transcript if known, owned, may be NULL */
} ThTiming;

#define TH_TIMING_ERROR (th_timing_error_quark ())
GQuark th_timing_error_quark (void);

typedef enum {
  TH_TIMING_ERROR_PARSE,      /* syntax: line and column in the message */
  TH_TIMING_ERROR_VALUE,      /* negative, overlapping, non-finite or huge times */
  TH_TIMING_ERROR_ENCODING,   /* not UTF-8 (or UTF-16 with BOM for TextGrid) */
  TH_TIMING_ERROR_FORMAT,     /* no reader recognises the data */
  TH_TIMING_ERROR_SYMBOL,     /* a symbol that does not map (strict mode only) */
  TH_TIMING_ERROR_IO,
} ThTimingError;

ThTiming *th_timing_new (ThTimingKind kind, ThAlphabet alphabet);
void th_timing_free (ThTiming *timing);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThTiming, th_timing_free)

/* Appends a segment; SYMBOL is copied and mapped to a phoneme in the timing's
 * alphabet (unknown symbols fall back as th_phoneme_lookup_fallback documents).
 * Fails on a negative start, a duration <= 0, a time past TH_TIMING_MAX_TIME or a
 * start before the end of the previous segment (overlap). */
gboolean th_timing_append (ThTiming *timing, gint64 start, gint64 duration,
                           const char *symbol, guint flags, GError **error);
gboolean th_timing_append_word (ThTiming *timing, gint64 start, gint64 duration,
                                const char *word, GError **error);
void th_timing_add_event (ThTiming *timing, const char *type, gint64 sample,
                          gint64 text_position, const char *id);

guint th_timing_n_segments (const ThTiming *timing);
const ThSegment *th_timing_segment (const ThTiming *timing, guint i);
/* End of the last segment (or word), 0 when empty. */
gint64 th_timing_end (const ThTiming *timing);

/* Re-maps every segment's symbol in ALPHABET (e.g. after auto-detection). */
void th_timing_set_alphabet (ThTiming *timing, ThAlphabet alphabet);
/* Guesses the alphabet of the symbols: non-ASCII -> IPA, upper case with stress
 * digits -> ARPAbet, otherwise the alphabet in which most symbols are known. */
ThAlphabet th_timing_guess_alphabet (const ThTiming *timing);

/* Frame grid: frame i starts at i * fps_d / fps_n seconds, computed exactly. */
gint64 th_frame_time (guint64 frame, int fps_n, int fps_d);
/* Parses a frame rate "N" or "N/D" (30000/1001), 0 < N/D <= 1000 fps. */
gboolean th_frame_rate_parse (const char *text, int *fps_n, int *fps_d);
/* Number of frames that cover DURATION: ceil (duration * fps_n / fps_d). */
guint64 th_frame_count (gint64 duration, int fps_n, int fps_d);
/* The phoneme at each frame's middle, (k + 1/2) T: a frame is shown over its whole
 * interval, and a camera records the mouth over it (unitselect targets frames
 * there too). SIL in gaps and past the end. Returns a newly allocated array of
 * N_FRAMES ThPhoneme values as guint8. */
guint8 *th_timing_sample_frames (const ThTiming *timing, int fps_n, int fps_d,
                                 guint64 n_frames);

/* ---- readers and writers ------------------------------------------------ */

typedef struct {
  const char *name;            /* "textgrid", "htk", "polly", "festival", "grid", "json", ... */
  const char *description;
  const char *const *extensions; /* NULL-terminated, without the dot */
  /* How sure the reader is that DATA is its format: 0 (no) .. 100 (certain). */
  int (*probe) (const char *data, gsize len);
  ThTiming *(*read) (const char *data, gsize len, GError **error);
} ThTimingReader;

/* The table of readers, NULL-terminated. */
const ThTimingReader *const *th_timing_readers (void);
const ThTimingReader *th_timing_reader_by_name (const char *name);

/* Reads DATA with the reader named FORMAT, or the one that probes best when
 * FORMAT is NULL or "auto" (FILENAME's extension breaks ties; may be NULL). */
ThTiming *th_timing_read_data (const char *data, gsize len, const char *format,
                               const char *filename, GError **error);
ThTiming *th_timing_read_file (const char *path, const char *format, GError **error);

/* Writers. TextGrid: long text form with a "phones" tier (and "words" if any).
 * JSON: the project's own format, docs/timing-json.md. */
char *th_timing_to_textgrid (const ThTiming *timing);
char *th_timing_to_json (const ThTiming *timing);
gboolean th_timing_write_file (const ThTiming *timing, const char *path,
                               const char *format, GError **error);

/* ---- for the readers (th-timing-*.c): shared checks and conversions ---- */

/* Overlaps up to this much (ns) are float round-off of the source: clamped, not errors. */
#define TH_TIMING_TOLERANCE G_GINT64_CONSTANT (1000)
/* Duration given to the last mark of formats that only have start times (Polly). */
#define TH_TIMING_LAST_MARK_DURATION (TH_SECOND / 10)

/* Whether SYMBOL is a pause label of any tool: "", "sil", "sp", "pau", "_", "<p:>" ... */
gboolean th_timing_is_pause_label (const char *symbol);
/* As th_timing_append_word, with ThSegmentFlags (TH_SEGMENT_PAUSE for "sil"). */
gboolean th_timing_append_word_full (ThTiming *timing, gint64 start, gint64 duration,
                                     const char *word, guint flags, GError **error);
/* Sets TH_SEGMENT_WORD_START on the first non-pause segment of each word: the first
 * one that starts at or after the word's start (within TH_TIMING_TOLERANCE) and
 * before its end. Linear in segments + words. */
void th_timing_mark_word_starts (ThTiming *timing);

/* SECONDS rounded to ns; TH_TIMING_ERROR_VALUE if not finite or past
 * +-TH_TIMING_MAX_TIME. */
gboolean th_timing_seconds_to_ns (double seconds, gint64 *ns, GError **error);
/* Parses the LEN bytes of TEXT, a decimal number of seconds ("-1.25", "3e-2"), exactly
 * into ns (rounded half away from zero, no float on the way): TH_TIMING_ERROR_PARSE
 * when it is not a number, _VALUE past +-TH_TIMING_MAX_TIME. */
gboolean th_timing_parse_seconds (const char *text, gsize len, gint64 *ns, GError **error);
/* Parses the LEN bytes of TEXT, a decimal integer with optional sign, into *VALUE:
 * _PARSE when not an integer, _VALUE when |value| > MAX. */
gboolean th_timing_parse_int (const char *text, gsize len, gint64 max, gint64 *value,
                              GError **error);
/* NS as exact decimal seconds without trailing zeros: "0", "0.55", "-3.000000001". */
char *th_timing_format_seconds (gint64 ns);
/* TH_TIMING_ERROR_ENCODING unless the LEN bytes are UTF-8 without NUL bytes. */
gboolean th_timing_check_utf8 (const char *data, gsize len, GError **error);

/* JSON nested deeper than this is no timing file (the formats need 3 or 4 levels). */
#define TH_TIMING_JSON_MAX_DEPTH 64
/* TH_TIMING_ERROR_PARSE, "Line L, column C: what" (L counted from FIRST_LINE), unless
 * the LEN bytes (valid UTF-8) are one strict JSON value (RFC 8259) nested at most
 * TH_TIMING_JSON_MAX_DEPTH deep, without lone UTF-16 surrogates or \u0000 in strings.
 * Every JSON reader calls it before json-glib, which recurses per level (a deep file
 * overflows the stack), accepts what is checked here and reports errors cryptically. */
gboolean th_timing_check_json (const char *data, gsize len, guint first_line, GError **error);

/* A whitespace-separated field of a line; COLUMN counts from 1 (bytes). */
typedef struct {
  const char *text;
  gsize len;
  guint column;
} ThField;
/* Splits LINE at spaces and tabs into at most MAX_FIELDS fields; returns how many
 * fields the line has (which may be more than MAX_FIELDS). */
guint th_timing_split_fields (const char *line, ThField *fields, guint max_fields);
/* The "start end" integer fields F[0] and F[1] of line LINENO in UNIT ns each,
 * as ns; a bad number is an error naming the line and column. */
gboolean th_timing_parse_interval (const ThField *f, gint64 unit, guint lineno, gint64 *start,
                                   gint64 *end, GError **error);

/* The reader descriptors, as th_timing_readers lists them. */
extern const ThTimingReader th_timing_reader_textgrid;
extern const ThTimingReader th_timing_reader_htk;
extern const ThTimingReader th_timing_reader_polly;
extern const ThTimingReader th_timing_reader_festival;
extern const ThTimingReader th_timing_reader_grid;
extern const ThTimingReader th_timing_reader_json;
extern const ThTimingReader th_timing_reader_azure;
extern const ThTimingReader th_timing_reader_elevenlabs;
extern const ThTimingReader th_timing_reader_google;

G_END_DECLS
