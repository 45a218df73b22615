/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-tts.c: espeak-ng synthesis into memory, timed by its phoneme events. */
#include "th-tts.h"

#include <espeak-ng/speak_lib.h>
#include <stdlib.h>
#include <string.h>

G_DEFINE_QUARK (th-tts-error-quark, th_tts_error)

#define TTS_RATE 22050
#define DEFAULT_VOICE "en"
#define DEFAULT_RATE 175
#define DEFAULT_PITCH 50
#define DEFAULT_RANGE 50

/* espeak-ng keeps one global synthesizer: every use holds this lock. */
static GMutex tts_lock;
static int tts_init_rate; /* espeak_Initialize's result, 0 = not yet */

typedef struct {
  GArray *samples;  /* gint16 */
  GArray *events;   /* espeak_EVENT, copied (id.string is only valid in the callback) */
} Collect;

static int
synth_callback (short *wav, int n, espeak_EVENT *events)
{
  Collect *c = events ? events->user_data : NULL;

  if (c == NULL)
    return 0;
  if (wav && n > 0)
    g_array_append_vals (c->samples, wav, n);
  for (espeak_EVENT *ev = events; ev->type != espeakEVENT_LIST_TERMINATED; ev++)
    g_array_append_val (c->events, *ev);
  return 0;
}

static gboolean
ensure_init_locked (GError **error)
{
  if (tts_init_rate == 0) {
    /* phoneme events are off unless asked for; DONT_EXIT: never exit() on bad data */
    int rate = espeak_Initialize (AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL,
                                  espeakINITIALIZE_PHONEME_EVENTS |
                                  espeakINITIALIZE_DONT_EXIT);
    tts_init_rate = rate > 0 ? rate : -1;
    if (rate > 0)
      espeak_SetSynthCallback (synth_callback);
  }
  if (tts_init_rate != TTS_RATE) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_INIT,
                 "espeak-ng could not be initialized (is espeak-ng-data installed?)");
    return FALSE;
  }
  return TRUE;
}

/* Whether espeak-ng-data has the variant NAME (voices/!v/NAME): espeak-ng takes
 * "en+nonsense" without a word and speaks plain "en". */
static gboolean
variant_exists_locked (const char *name)
{
  const char *data = NULL;
  g_autofree char *path = NULL;

  if (*name == '\0' || strchr (name, '/') || strcmp (name, "..") == 0)
    return FALSE;
  espeak_Info (&data);
  if (data == NULL)
    return FALSE;
  path = g_build_filename (data, "voices", "!v", name, NULL);
  return g_file_test (path, G_FILE_TEST_IS_REGULAR);
}

static gboolean
set_voice_locked (const char *voice, GError **error)
{
  const char *plus = strchr (voice, '+');
  espeak_VOICE *current;

  if (plus && !variant_exists_locked (plus + 1)) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_VOICE,
                 "espeak-ng has no voice variant \"%s\" (in \"%s\"; variants: m1..m7, "
                 "f1..f5, croak, klatt, whisper ...)", plus + 1, voice);
    return FALSE;
  }
  /* a variant alone ("m1") is accepted by espeak-ng but has no language */
  if (espeak_SetVoiceByName (voice) != EE_OK || (current = espeak_GetCurrentVoice ()) == NULL
      || current->languages == NULL || current->languages[0] == '\0') {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_VOICE,
                 "espeak-ng has no voice \"%s\" (a language: en, en-us, de, fr, es, "
                 "cmn, ja; see espeak-ng --voices)", voice);
    return FALSE;
  }
  return TRUE;
}

guint
th_tts_sample_rate (void)
{
  return TTS_RATE;
}

gboolean
th_tts_voice_exists (const char *voice, GError **error)
{
  gboolean ok;

  g_return_val_if_fail (voice != NULL, FALSE);

  g_mutex_lock (&tts_lock);
  ok = ensure_init_locked (error) && set_voice_locked (voice, error);
  g_mutex_unlock (&tts_lock);
  return ok;
}

static gboolean
check_options (const ThTtsOptions *o, GError **error)
{
  if (o->rate != 0 && (o->rate < espeakRATE_MINIMUM || o->rate > espeakRATE_MAXIMUM)) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_OPTION,
                 "speech rate %d is outside %d..%d words per minute", o->rate,
                 espeakRATE_MINIMUM, espeakRATE_MAXIMUM);
    return FALSE;
  }
  if (o->pitch < -1 || o->pitch > 99 || o->range < -1 || o->range > 99) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_OPTION,
                 "pitch %d or pitch range %d is outside 0..99", o->pitch, o->range);
    return FALSE;
  }
  return TRUE;
}

static gboolean
check_text (const char *text, GError **error)
{
  if (!g_utf8_validate (text, -1, NULL)) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_TEXT, "the text is not UTF-8");
    return FALSE;
  }
  for (const char *p = text; *p; p = g_utf8_next_char (p))
    if (!g_unichar_isspace (g_utf8_get_char (p)))
      return TRUE;
  g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_TEXT, "the text to speak is empty");
  return FALSE;
}

static gint64
sample_to_ns (gint64 sample)
{
  return (sample * TH_SECOND + TTS_RATE / 2) / TTS_RATE;
}

static void
event_id (const espeak_EVENT *ev, char out[9])
{
  /* id.string is 8 bytes and NUL-terminated only when shorter */
  memcpy (out, ev->id.string, 8);
  out[8] = '\0';
}

/* Where each character of a text starts: espeak counts text_position in
 * characters from 1, and a long text has many words, so the offsets are found
 * once (a search from the start per word would be quadratic). */
typedef struct {
  const char *text;
  GArray *offsets;   /* gsize: byte offset of character i, then the text's length */
} CharIndex;

static void
char_index_init (CharIndex *ci, const char *text)
{
  ci->text = text;
  ci->offsets = g_array_new (FALSE, FALSE, sizeof (gsize));
  for (const char *p = text; *p; p = g_utf8_next_char (p)) {
    gsize off = p - text;
    g_array_append_val (ci->offsets, off);
  }
  {
    gsize end = strlen (text);
    g_array_append_val (ci->offsets, end);
  }
}

/* The word's text: LENGTH characters from TEXT_POSITION (from 1). */
static char *
word_text (const CharIndex *ci, const espeak_EVENT *ev)
{
  glong n_chars = ci->offsets->len - 1;
  glong pos = MAX (ev->text_position - 1, 0);
  glong len = MAX (ev->length, 1);
  gsize from, to;

  if (pos >= n_chars)
    return g_strdup ("?");
  from = g_array_index (ci->offsets, gsize, pos);
  to = g_array_index (ci->offsets, gsize, MIN (pos + len, n_chars));
  return g_strndup (ci->text + from, to - from);
}

/* espeak-ng's language switches ("(en)", "(fr)": a word spoken with another
 * language's rules) come as phoneme events: they are no sound. */
static gboolean
is_language_switch (const char *id)
{
  gsize len = strlen (id);
  return len >= 3 && id[0] == '(' && id[len - 1] == ')';
}

typedef struct {
  gint64 sample;
  char symbol[9];
  gboolean word_start;
  gboolean pause;
} Phone;

/* Segments from the phoneme events: each lasts until the next one starts. */
static gboolean
build_timing (ThTiming *timing, const char *text, GArray *events, gint64 total,
              GError **error)
{
  g_autoptr (GArray) phones = g_array_new (FALSE, TRUE, sizeof (Phone));
  g_autoptr (GPtrArray) words = g_ptr_array_new_with_free_func (g_free);
  const espeak_EVENT *pending_word = NULL;
  gboolean carry_word_start = FALSE;
  gint64 last_end = 0;   /* the sample the previous phoneme segment ended at */
  CharIndex ci;

  char_index_init (&ci, text);

  for (guint i = 0; i < events->len; i++) {
    const espeak_EVENT *ev = &g_array_index (events, espeak_EVENT, i);
    const char *type = NULL;
    char id[9] = "";

    switch (ev->type) {
    case espeakEVENT_WORD: type = "word"; pending_word = ev; break;
    case espeakEVENT_SENTENCE: type = "sentence"; break;
    case espeakEVENT_END: type = "end"; break;
    case espeakEVENT_MSG_TERMINATED: type = "msg_terminated"; break;
    case espeakEVENT_PHONEME: type = "phoneme"; event_id (ev, id); break;
    default: break;
    }
    if (type == NULL)
      continue;
    th_timing_add_event (timing, type, ev->sample, ev->text_position, *id ? id : NULL);
    if (ev->type == espeakEVENT_PHONEME && *id && !is_language_switch (id)) {
      Phone ph = { .sample = CLAMP (ev->sample, 0, total) };
      gboolean pause = id[0] == '_' && th_phoneme_lookup_fallback (TH_ALPHABET_ESPEAK, id,
                                                                   NULL) == TH_PH_SIL;
      g_strlcpy (ph.symbol, id, sizeof ph.symbol);
      ph.pause = pause;
      ph.word_start = pending_word != NULL && !pause;
      if (ph.word_start) {
        g_ptr_array_add (words, word_text (&ci, pending_word));
        pending_word = NULL;
      }
      g_array_append_val (phones, ph);
    }
  }

  /* the lead-in before the first phoneme is silence */
  if (phones->len == 0 || g_array_index (phones, Phone, 0).sample > 0) {
    Phone lead = { .sample = 0, .symbol = "_", .pause = TRUE };
    g_array_prepend_val (phones, lead);
  }
  for (guint i = 0; i < phones->len; i++) {
    const Phone *ph = &g_array_index (phones, Phone, i);
    gint64 end = i + 1 < phones->len ? g_array_index (phones, Phone, i + 1).sample : total;
    /* at fast rates espeak-ng may mark a phoneme before the one it follows: it
     * begins where the previous one ended */
    gint64 begin = MAX (ph->sample, last_end);
    gint64 start_ns = sample_to_ns (begin);
    guint flags = 0;

    if (end <= begin) {
      /* espeak marks some phonemes without sound: nothing to show, but the
       * word still starts here */
      carry_word_start |= ph->word_start;
      continue;
    }
    if (ph->pause)
      flags |= TH_SEGMENT_PAUSE;
    else if (ph->word_start || carry_word_start)
      flags |= TH_SEGMENT_WORD_START;
    if (!(flags & TH_SEGMENT_PAUSE))
      carry_word_start = FALSE;
    if (!th_timing_append (timing, start_ns, sample_to_ns (end) - start_ns, ph->symbol,
                           flags, error)) {
      g_array_unref (ci.offsets);
      return FALSE;
    }
    last_end = end;
  }

  /* words: from their first phoneme to the end of their last spoken one */
  for (guint i = 0, w = 0; i < th_timing_n_segments (timing); i++) {
    const ThSegment *first = th_timing_segment (timing, i);
    gint64 end;
    guint j;

    if (!(first->flags & TH_SEGMENT_WORD_START))
      continue;
    end = first->start + first->duration;
    for (j = i + 1; j < th_timing_n_segments (timing); j++) {
      const ThSegment *seg = th_timing_segment (timing, j);
      if (seg->flags & (TH_SEGMENT_WORD_START | TH_SEGMENT_PAUSE))
        break;
      end = seg->start + seg->duration;
    }
    if (w < words->len &&
        !th_timing_append_word (timing, first->start, end - first->start,
                                g_ptr_array_index (words, w), error)) {
      g_array_unref (ci.offsets);
      return FALSE;
    }
    w++;
  }
  g_array_unref (ci.offsets);
  return TRUE;
}

gboolean
th_tts_synthesize (const ThTtsOptions *opts, const char *text, gint16 **samples,
                   gsize *n_samples, ThTiming **timing, GError **error)
{
  static const ThTtsOptions defaults = TH_TTS_OPTIONS_INIT;
  const ThTtsOptions *o = opts ? opts : &defaults;
  Collect c;
  espeak_ERROR err;
  g_autoptr (ThTiming) t = NULL;

  g_return_val_if_fail (text != NULL, FALSE);
  g_return_val_if_fail (samples != NULL && n_samples != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (!check_text (text, error) || !check_options (o, error))
    return FALSE;

  c.samples = g_array_new (FALSE, FALSE, sizeof (gint16));
  c.events = g_array_new (FALSE, FALSE, sizeof (espeak_EVENT));

  g_mutex_lock (&tts_lock);
  if (!ensure_init_locked (error) || !set_voice_locked (o->voice ? o->voice : DEFAULT_VOICE, error)) {
    g_mutex_unlock (&tts_lock);
    goto fail;
  }
  /* parameters are global and sticky: set every one, every time */
  espeak_SetParameter (espeakRATE, o->rate > 0 ? o->rate : DEFAULT_RATE, 0);
  espeak_SetParameter (espeakPITCH, o->pitch >= 0 ? o->pitch : DEFAULT_PITCH, 0);
  espeak_SetParameter (espeakRANGE, o->range >= 0 ? o->range : DEFAULT_RANGE, 0);
  espeak_SetParameter (espeakPUNCTUATION, espeakPUNCT_NONE, 0);
  err = espeak_Synth (text, strlen (text) + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8,
                      NULL, &c);
  /* synchronous mode: espeak_Synth returns when all is spoken (and
   * espeak_Synchronize would wait forever after a re-initialization) */
  g_mutex_unlock (&tts_lock);

  if (err != EE_OK || c.samples->len == 0) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_SYNTH,
                 "espeak-ng produced no speech for \"%s\"", text);
    goto fail;
  }

  t = th_timing_new (TH_TIMING_PHONEMES, TH_ALPHABET_ESPEAK);
  t->sample_rate = TTS_RATE;
  t->text = g_strdup (text);
  if (!build_timing (t, text, c.events, c.samples->len, error))
    goto fail;

  g_array_unref (c.events);
  *n_samples = c.samples->len;
  *samples = (gint16 *) g_array_free (c.samples, FALSE);
  if (timing)
    *timing = g_steal_pointer (&t);
  return TRUE;

fail:
  g_array_unref (c.samples);
  g_array_unref (c.events);
  return FALSE;
}

/* Ends a sentence: . ! ? and their CJK and Devanagari/Arabic forms. */
static gboolean
ends_sentence (gunichar c)
{
  return c == '.' || c == '!' || c == '?' || c == 0x3002 /* 。 */ || c == 0xFF01 /* ！ */
         || c == 0xFF1F /* ？ */ || c == 0x0964 /* । */ || c == 0x061F /* ؟ */ || c == 0x2026;
}

static void
add_piece (GPtrArray *pieces, const char *from, const char *to)
{
  char *piece = g_strstrip (g_strndup (from, to - from));
  if (*piece)
    g_ptr_array_add (pieces, piece);
  else
    g_free (piece);
}

GPtrArray *
th_tts_split_sentences (const char *text, gsize max_bytes)
{
  GPtrArray *pieces = g_ptr_array_new_with_free_func (g_free);
  const char *start = text, *last_space = NULL;

  g_return_val_if_fail (text != NULL && g_utf8_validate (text, -1, NULL), pieces);
  max_bytes = MAX (max_bytes, 16);
  for (const char *p = text; *p; p = g_utf8_next_char (p)) {
    gunichar c = g_utf8_get_char (p);
    const char *next = g_utf8_next_char (p);
    gunichar after = g_utf8_get_char (next);

    if (g_unichar_isspace (c))
      last_space = p;
    /* a sentence ends at its mark followed by a space or the end; CJK marks
     * need no space */
    if (ends_sentence (c) && (after == 0 || g_unichar_isspace (after) || c >= 0x3000)) {
      add_piece (pieces, start, next);
      start = next;
      last_space = NULL;
    } else if ((gsize) (next - start) >= max_bytes) {
      /* a sentence too long to wait for: cut at its last space (or here) */
      const char *cut = last_space && last_space > start ? last_space : next;
      add_piece (pieces, start, cut);
      start = cut;
      last_space = NULL;
    }
  }
  add_piece (pieces, start, start + strlen (start));
  return pieces;
}
