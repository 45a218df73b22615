/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-corpus.h: sentence lists (the embedded English corpus or a file), their
 * phoneme and diphone coverage, and greedy selection for coverage. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct {
  char *id;
  char *text;
} ThSentence;

ThSentence *th_sentence_new (const char *id, const char *text);
void th_sentence_free (gpointer sentence);

/* Lines "text" or "id<TAB>text"; '#' starts a comment line; blank lines are
 * skipped. PATH NULL: the embedded corpus. Returns a GPtrArray of ThSentence. */
GPtrArray *th_corpus_load (const char *path, GError **error);

typedef struct {
  guint n_phonemes, n_phonemes_total;   /* speech phonemes seen / in the set */
  guint n_diphones;                     /* distinct pairs, silence included */
  char *missing;                        /* names of phonemes not seen */
} ThCoverage;

/* Phonemizes SENTENCES[0..N) with espeak-ng (VOICE) and counts coverage. */
gboolean th_corpus_coverage (GPtrArray *sentences, guint n, const char *voice,
                             ThCoverage *coverage, GError **error);
void th_coverage_clear (ThCoverage *coverage);

/* Picks N sentences of POOL greedily, each adding the most unseen phonemes
 * (weight 10) and diphones (weight 1). Returns the picked ones in order
 * (borrowed from POOL). */
GPtrArray *th_corpus_select (GPtrArray *pool, guint n, const char *voice, GError **error);

G_END_DECLS
