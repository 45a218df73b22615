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

static gboolean
set_voice_locked (const char *voice, GError **error)
{
  if (espeak_SetVoiceByName (voice) != EE_OK) {
    g_set_error (error, TH_TTS_ERROR, TH_TTS_ERROR_VOICE,
                 "espeak-ng has no voice \"%s\" (see espeak-ng --voices)", voice);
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

/* The word's text: espeak counts text_position in characters from 1. */
static char *
word_text (const char *text, const espeak_EVENT *ev)
{
  glong n_chars = g_utf8_strlen (text, -1);
  glong pos = MAX (ev->text_position - 1, 0);
  glong len = MAX (ev->length, 1);

  if (pos >= n_chars)
    return g_strdup ("?");
  return g_utf8_substring (text, pos, MIN (pos + len, n_chars));
}

typedef struct {
  gint64 sample;
  char symbol[9];
  gboolean word_start;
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
    if (ev->type == espeakEVENT_PHONEME && *id) {
      Phone ph = { .sample = CLAMP (ev->sample, 0, total) };
      gboolean pause = id[0] == '_';
      g_strlcpy (ph.symbol, id, sizeof ph.symbol);
      ph.word_start = pending_word != NULL && !pause;
      if (ph.word_start) {
        g_ptr_array_add (words, word_text (text, pending_word));
        pending_word = NULL;
      }
      g_array_append_val (phones, ph);
    }
  }

  /* the lead-in before the first phoneme is silence */
  if (phones->len == 0 || g_array_index (phones, Phone, 0).sample > 0) {
    Phone lead = { .sample = 0, .symbol = "_" };
    g_array_prepend_val (phones, lead);
  }
  for (guint i = 0; i < phones->len; i++) {
    const Phone *ph = &g_array_index (phones, Phone, i);
    gint64 end = i + 1 < phones->len ? g_array_index (phones, Phone, i + 1).sample : total;
    gint64 start_ns = sample_to_ns (ph->sample);
    guint flags = 0;

    if (end <= ph->sample) {
      /* espeak marks some phonemes without sound: nothing to show, but the
       * word still starts here */
      carry_word_start |= ph->word_start;
      continue;
    }
    if (ph->symbol[0] == '_')
      flags |= TH_SEGMENT_PAUSE;
    else if (ph->word_start || carry_word_start)
      flags |= TH_SEGMENT_WORD_START;
    if (!(flags & TH_SEGMENT_PAUSE))
      carry_word_start = FALSE;
    if (!th_timing_append (timing, start_ns, sample_to_ns (end) - start_ns, ph->symbol,
                           flags, error))
      return FALSE;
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
                                g_ptr_array_index (words, w), error))
      return FALSE;
    w++;
  }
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
