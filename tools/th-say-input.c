/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-input.c: th-say's language, voice, rate, database and speech timing. */
#include "th-say-input.h"

#include <gio/gio.h>
#include <string.h>

#include "th-align.h"
#include "th-db.h"
#include "th-media-audio.h"
#include "th-tts.h"

#define MIN_RATE 80   /* espeak-ng's espeakRATE_MINIMUM .. MAXIMUM */
#define MAX_RATE 450
#define ALIGN_RATE 16000

char *
th_say_resolve_voice (const char *language, const char *voice, GError **error)
{
  g_autoptr (GError) lang_error = NULL;
  const char *lang = language && *language ? language : "en";
  char *full;

  if (language && (!*language || strchr (language, '+'))) {
    g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                 "--language \"%s\" is no language: give one as en, en-us, de, fr, cmn "
                 "(a variant goes to --voice)", language);
    return NULL;
  }
  if (!th_tts_voice_exists (lang, &lang_error)) {
    g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE, "unknown --language: %s",
                 lang_error->message);
    return NULL;
  }
  if (!voice || !*voice)
    return g_strdup (lang);
  /* a full voice name: "en-us+f2", or a language given as --voice en-us */
  if (strchr (voice, '+') || th_tts_voice_exists (voice, NULL))
    full = g_strdup (voice);
  else
    full = g_strconcat (lang, "+", voice, NULL);
  if (!th_tts_voice_exists (full, &lang_error)) {
    g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                 "unknown --voice \"%s\": %s", voice, lang_error->message);
    g_free (full);
    return NULL;
  }
  if (language && !strchr (voice, '+') && !g_str_has_prefix (full, language)) {
    g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
                 "--voice %s is a language of its own and contradicts --language %s "
                 "(give a variant such as m3 or f2 as --voice)", voice, language);
    g_free (full);
    return NULL;
  }
  return full;
}

gboolean
th_say_check_rate (int rate, GError **error)
{
  if (rate == 0 || (rate >= MIN_RATE && rate <= MAX_RATE))
    return TRUE;
  g_set_error (error, G_OPTION_ERROR, G_OPTION_ERROR_BAD_VALUE,
               "--rate %d is outside %d..%d words per minute", rate, MIN_RATE, MAX_RATE);
  return FALSE;
}

gboolean
th_say_check_database (const char *path, GError **error)
{
  g_autoptr (GError) why = NULL;
  g_autoptr (ThDb) db = NULL;

  if (g_str_has_prefix (path, "random:"))
    return TRUE;
  if (!g_file_test (path, G_FILE_TEST_IS_REGULAR)) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND,
                 "the database \"%s\" does not exist (make one with th-build-db, or leave "
                 "--database out for the default speaker)", path);
    return FALSE;
  }
  db = th_db_open (path, &why);
  if (!db) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "Could not open the speaker database \"%s\": %s", path, why->message);
    return FALSE;
  }
  return TRUE;
}

ThTiming *
th_say_speech_timing (const char *audio, const char *timing_path, const char *transcript,
                      const char *voice, gint64 *duration, GError **error)
{
  g_autofree float *samples = NULL;
  g_autoptr (ThTiming) given = NULL, words = NULL;
  ThAlignOptions opts;
  gsize n = 0;

  if (!th_media_audio_decode_float (audio, ALIGN_RATE, &samples, &n, error)) {
    g_prefix_error (error, "cannot read the audio \"%s\": ", audio);
    return NULL;
  }
  if (n == 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "the audio \"%s\" is empty", audio);
    return NULL;
  }
  *duration = (gint64) n * TH_SECOND / ALIGN_RATE;
  if (timing_path) {
    given = th_timing_read_file (timing_path, NULL, error);
    if (!given) {
      g_prefix_error (error, "cannot read the timing \"%s\": ", timing_path);
      return NULL;
    }
    if (given->kind != TH_TIMING_WORDS && th_timing_n_segments (given) > 0)
      return g_steal_pointer (&given);
    words = th_align_given_words (given, error);
    if (!words) {
      if (error && !*error)
        g_set_error (error, TH_TIMING_ERROR, TH_TIMING_ERROR_FORMAT,
                     "the timing \"%s\" has neither phonemes nor words", timing_path);
      return NULL;
    }
  }
  th_align_options_init (&opts);
  opts.tts.voice = voice;
  return th_align (&opts, samples, n, ALIGN_RATE, words ? NULL : transcript, words, error);
}
