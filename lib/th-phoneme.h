/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-phoneme.h: the internal English phoneme set, its visemes and the phoneme
 * distance matrix M of eq. (1), with mappings from the alphabets other programs use.
 *
 * Internal phonemes are small integers (ThPhoneme) so that unit tables and frame
 * grids stay compact; symbols of other alphabets are mapped on input.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* The internal set: ARPAbet's 39 English phonemes, British /ɒ/ (OH) and silence.
 * The order is part of the database format: append, never reorder. */
typedef enum {
  TH_PH_SIL = 0,
  /* vowels */
  TH_PH_IY, TH_PH_IH, TH_PH_EH, TH_PH_AE, TH_PH_AA, TH_PH_AO, TH_PH_OH, TH_PH_AH,
  TH_PH_AX, TH_PH_ER, TH_PH_UH, TH_PH_UW,
  /* diphthongs */
  TH_PH_EY, TH_PH_AY, TH_PH_OY, TH_PH_AW, TH_PH_OW,
  /* consonants */
  TH_PH_P, TH_PH_B, TH_PH_M, TH_PH_F, TH_PH_V, TH_PH_TH, TH_PH_DH, TH_PH_T, TH_PH_D,
  TH_PH_N, TH_PH_L, TH_PH_S, TH_PH_Z, TH_PH_SH, TH_PH_ZH, TH_PH_CH, TH_PH_JH,
  TH_PH_K, TH_PH_G, TH_PH_NG, TH_PH_HH, TH_PH_W, TH_PH_R, TH_PH_Y,
  TH_N_PHONEMES
} ThPhoneme;

/* Visemes: the 15 visemes of MPEG-4 FBA (ISO/IEC 14496-2, Annex C), 0 = silence/rest.
 * Unit selection takes its candidates from the target frame's viseme. */
typedef enum {
  TH_VIS_SIL = 0,   /* rest: closed, neutral mouth */
  TH_VIS_PBM,       /* bilabial closure: p b m */
  TH_VIS_FV,        /* labiodental: f v */
  TH_VIS_TH,        /* dental: th dh */
  TH_VIS_TD,        /* alveolar stops: t d */
  TH_VIS_KG,        /* velar and glottal: k g ng h */
  TH_VIS_CH,        /* postalveolar: ch jh sh zh */
  TH_VIS_SZ,        /* sibilants: s z */
  TH_VIS_NL,        /* n l */
  TH_VIS_R,         /* r, er */
  TH_VIS_AA,        /* open: aa ae ah ay aw */
  TH_VIS_E,         /* mid spread: eh ey ax */
  TH_VIS_I,         /* close spread: iy ih y */
  TH_VIS_O,         /* rounded open: ao oh ow oy */
  TH_VIS_U,         /* rounded close: uw uh w */
  TH_N_VISEMES
} ThViseme;

/* Alphabets the readers meet. */
typedef enum {
  TH_ALPHABET_INTERNAL = 0, /* this file's names: "AA", "SIL", ... */
  TH_ALPHABET_ARPABET,      /* CMUdict, Montreal Forced Aligner (english_us_arpa), HTK */
  TH_ALPHABET_IPA,          /* espeak-ng --ipa, MFA english_mfa, Praat */
  TH_ALPHABET_ESPEAK,       /* espeak-ng ASCII phoneme mnemonics (Kirshenbaum-like) */
  TH_ALPHABET_SAMPA,        /* X-SAMPA as MaryTTS writes it */
  TH_ALPHABET_POLLY_VISEME, /* Amazon Polly viseme speech marks */
  TH_ALPHABET_AZURE_VISEME, /* Azure Speech viseme IDs "0" .. "21" */
  TH_ALPHABET_AUTO,         /* try the others in turn (see th_phoneme_lookup) */
  TH_N_ALPHABETS
} ThAlphabet;

/* Articulatory features of a phoneme's typical mouth shape, each in [0, 1]. */
typedef struct {
  float opening;    /* jaw and lip opening */
  float spreading;  /* lip corners pulled apart */
  float rounding;   /* lip rounding and protrusion */
  float closure;    /* lips pressed together (bilabials) */
  float teeth;      /* upper teeth visible / on the lower lip */
  float tongue;     /* tongue tip visible */
} ThArticulation;

#define TH_PHONEME_ERROR (th_phoneme_error_quark ())
GQuark th_phoneme_error_quark (void);

typedef enum {
  TH_PHONEME_ERROR_UNKNOWN,   /* no mapping for the symbol */
  TH_PHONEME_ERROR_INVALID,   /* empty or not UTF-8 */
} ThPhonemeError;

const char *th_phoneme_name (ThPhoneme ph);
const char *th_phoneme_ipa (ThPhoneme ph);
ThViseme th_phoneme_viseme (ThPhoneme ph);
gboolean th_phoneme_is_vowel (ThPhoneme ph);
const ThArticulation *th_phoneme_articulation (ThPhoneme ph);

const char *th_viseme_name (ThViseme vis);
/* A phoneme that stands for the viseme (for viseme-only input such as Polly). */
ThPhoneme th_viseme_representative (ThViseme vis);

const char *th_alphabet_name (ThAlphabet alphabet);
/* Parses "ipa", "arpabet", "espeak", "sampa", "polly", "azure", "internal", "auto". */
gboolean th_alphabet_from_name (const char *name, ThAlphabet *alphabet);

/* Maps SYMBOL of ALPHABET to the internal set. Stress marks, length marks and
 * diacritics are ignored; empty symbols, pause marks ("_", "sil", "sp", "pau", "<p:>")
 * are silence. TH_ALPHABET_AUTO tries IPA, ARPAbet, espeak, SAMPA and internal names
 * in that order. Returns FALSE with TH_PHONEME_ERROR_UNKNOWN when nothing matches. */
gboolean th_phoneme_lookup (ThAlphabet alphabet, const char *symbol,
                            ThPhoneme *phoneme, GError **error);

/* As th_phoneme_lookup, but never fails: an unknown symbol maps to the neutral
 * schwa TH_PH_AX (a half-open, relaxed mouth is the least wrong guess for a sound
 * we cannot name) and *known, if given, is set to FALSE. */
ThPhoneme th_phoneme_lookup_fallback (ThAlphabet alphabet, const char *symbol,
                                      gboolean *known);

/* The phoneme distance matrix M of eq. (1): the visual dissimilarity of two
 * phonemes' mouth shapes, a weighted Euclidean distance of their articulatory
 * features scaled into [0, 1]. M(a, a) = 0 and M(a, b) = M(b, a). */
float th_phoneme_distance (ThPhoneme a, ThPhoneme b);
/* The whole matrix, row-major TH_N_PHONEMES x TH_N_PHONEMES. */
const float *th_phoneme_distance_matrix (void);

G_END_DECLS
