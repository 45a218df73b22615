/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-corpus.c: corpus files, coverage counts and greedy selection. */
#include "th-corpus.h"

#include <gio/gio.h>
#include <string.h>

#include "th-tts.h"

#define CORPUS_RESOURCE "/org/talkinghead/corpus-en.txt"

ThSentence *
th_sentence_new (const char *id, const char *text)
{
  ThSentence *s = g_new0 (ThSentence, 1);
  s->id = g_strdup (id);
  s->text = g_strdup (text);
  return s;
}

void
th_sentence_free (gpointer p)
{
  ThSentence *s = p;
  g_free (s->id);
  g_free (s->text);
  g_free (s);
}

GPtrArray *
th_corpus_load (const char *path, GError **error)
{
  g_autofree char *data = NULL;
  g_auto (GStrv) lines = NULL;
  GPtrArray *out;
  gsize len;

  if (path) {
    if (!g_file_get_contents (path, &data, &len, error))
      return NULL;
  } else {
    g_autoptr (GBytes) bytes = g_resources_lookup_data (CORPUS_RESOURCE, 0, error);
    if (bytes == NULL)
      return NULL;
    data = g_strndup (g_bytes_get_data (bytes, NULL), g_bytes_get_size (bytes));
  }
  if (!g_utf8_validate (data, -1, NULL)) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA, "%s is not UTF-8",
                 path ? path : "the corpus");
    return NULL;
  }
  out = g_ptr_array_new_with_free_func (th_sentence_free);
  lines = g_strsplit (data, "\n", -1);
  for (guint i = 0; lines[i]; i++) {
    char *line = g_strstrip (lines[i]), *tab;
    ThSentence *s;
    if (*line == '\0' || *line == '#')
      continue;
    s = g_new0 (ThSentence, 1);
    tab = strchr (line, '\t');
    if (tab) {
      *tab = '\0';
      s->id = g_strdup (g_strstrip (line));
      s->text = g_strdup (g_strstrip (tab + 1));
    } else {
      s->id = g_strdup_printf ("s%03u", out->len + 1);
      s->text = g_strdup (line);
    }
    g_ptr_array_add (out, s);
  }
  return out;
}

/* The phoneme sequence of a sentence, silence at both ends, repeats merged. */
static GArray *
phonemize (const char *text, const char *voice, GError **error)
{
  ThTtsOptions o = TH_TTS_OPTIONS_INIT;
  g_autoptr (ThTiming) timing = NULL;
  g_autofree gint16 *samples = NULL;
  gsize n;
  GArray *seq;
  guint8 last = TH_PH_SIL;

  o.voice = voice;
  if (!th_tts_synthesize (&o, text, &samples, &n, &timing, error))
    return NULL;
  seq = g_array_new (FALSE, FALSE, 1);
  g_array_append_val (seq, last);
  for (guint i = 0; i < th_timing_n_segments (timing); i++) {
    guint8 ph = th_timing_segment (timing, i)->phoneme;
    if (ph != last)
      g_array_append_val (seq, ph);
    last = ph;
  }
  if (last != TH_PH_SIL) {
    last = TH_PH_SIL;
    g_array_append_val (seq, last);
  }
  return seq;
}

typedef struct {
  gboolean phone[TH_N_PHONEMES];
  gboolean pair[TH_N_PHONEMES * TH_N_PHONEMES];
} Seen;

static guint
gain (const Seen *seen, const GArray *seq)
{
  Seen local = *seen;
  guint g = 0;
  for (guint i = 0; i < seq->len; i++) {
    guint8 a = g_array_index (seq, guint8, i);
    if (!local.phone[a]) {
      local.phone[a] = TRUE;
      g += 10;
    }
    if (i > 0) {
      guint k = g_array_index (seq, guint8, i - 1) * TH_N_PHONEMES + a;
      if (!local.pair[k]) {
        local.pair[k] = TRUE;
        g += 1;
      }
    }
  }
  return g;
}

static void
mark (Seen *seen, const GArray *seq)
{
  for (guint i = 0; i < seq->len; i++) {
    guint8 a = g_array_index (seq, guint8, i);
    seen->phone[a] = TRUE;
    if (i > 0)
      seen->pair[g_array_index (seq, guint8, i - 1) * TH_N_PHONEMES + a] = TRUE;
  }
}

gboolean
th_corpus_coverage (GPtrArray *sentences, guint n, const char *voice, ThCoverage *cov,
                    GError **error)
{
  g_autofree Seen *seen = g_new0 (Seen, 1);
  GString *missing = g_string_new (NULL);

  memset (cov, 0, sizeof *cov);
  for (guint i = 0; i < MIN (n, sentences->len); i++) {
    ThSentence *s = g_ptr_array_index (sentences, i);
    g_autoptr (GArray) seq = phonemize (s->text, voice, error);
    if (seq == NULL) {
      g_prefix_error (error, "sentence %s: ", s->id);
      g_string_free (missing, TRUE);
      return FALSE;
    }
    mark (seen, seq);
  }
  for (int p = 1; p < TH_N_PHONEMES; p++) {
    cov->n_phonemes_total++;
    if (seen->phone[p])
      cov->n_phonemes++;
    else
      g_string_append_printf (missing, "%s%s", missing->len ? " " : "", th_phoneme_name (p));
  }
  for (guint k = 0; k < G_N_ELEMENTS (seen->pair); k++)
    cov->n_diphones += seen->pair[k];
  cov->missing = g_string_free (missing, FALSE);
  return TRUE;
}

void
th_coverage_clear (ThCoverage *cov)
{
  g_clear_pointer (&cov->missing, g_free);
}

GPtrArray *
th_corpus_select (GPtrArray *pool, guint n, const char *voice, GError **error)
{
  g_autoptr (GPtrArray) seqs = g_ptr_array_new_with_free_func ((GDestroyNotify) g_array_unref);
  g_autofree Seen *seen = g_new0 (Seen, 1);
  g_autofree gboolean *used = g_new0 (gboolean, pool->len);
  GPtrArray *picked = g_ptr_array_new ();

  for (guint i = 0; i < pool->len; i++) {
    ThSentence *s = g_ptr_array_index (pool, i);
    GArray *seq = phonemize (s->text, voice, error);
    if (seq == NULL) {
      g_prefix_error (error, "sentence %s: ", s->id);
      g_ptr_array_unref (picked);
      return NULL;
    }
    g_ptr_array_add (seqs, seq);
  }
  while (picked->len < MIN (n, pool->len)) {
    guint best = G_MAXUINT, best_gain = 0;
    for (guint i = 0; i < pool->len; i++) {
      guint g;
      if (used[i])
        continue;
      g = gain (seen, g_ptr_array_index (seqs, i));
      /* ties: the shorter sentence, cheaper to record */
      if (best == G_MAXUINT || g > best_gain ||
          (g == best_gain && ((GArray *) g_ptr_array_index (seqs, i))->len <
                             ((GArray *) g_ptr_array_index (seqs, best))->len)) {
        best = i;
        best_gain = g;
      }
    }
    used[best] = TRUE;
    mark (seen, g_ptr_array_index (seqs, best));
    g_ptr_array_add (picked, g_ptr_array_index (pool, best));
  }
  return picked;
}
