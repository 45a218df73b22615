/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-phoneme.c: phoneme table, alphabets, visemes and the distance matrix M. */
#include "th-phoneme.h"

#include <math.h>
#include <string.h>

G_DEFINE_QUARK (th-phoneme-error-quark, th_phoneme_error)

typedef struct {
  const char *name;       /* internal name, also the ARPAbet symbol (but SIL, OH) */
  const char *ipa;
  const char *espeak;
  const char *sampa;
  ThViseme viseme;
  gboolean vowel;
  ThArticulation art;     /* opening, spreading, rounding, closure, teeth, tongue */
} PhonemeInfo;

/* The articulatory values are typical mouth shapes of General American English as
 * seen from the front (after Fisher's viseme studies and the MPEG-4 FBA viseme set):
 * they only need to order phoneme pairs by visual similarity. */
static const PhonemeInfo phonemes[TH_N_PHONEMES] = {
  [TH_PH_SIL] = { "SIL", "", "_", "_", TH_VIS_SIL, FALSE, { 0.00f, 0.30f, 0.10f, 0.80f, 0.00f, 0.00f } },
  [TH_PH_IY]  = { "IY", "i",  "i:", "i",  TH_VIS_I,  TRUE,  { 0.20f, 0.90f, 0.00f, 0.00f, 0.60f, 0.00f } },
  [TH_PH_IH]  = { "IH", "ɪ",  "I",  "I",  TH_VIS_I,  TRUE,  { 0.35f, 0.70f, 0.00f, 0.00f, 0.50f, 0.00f } },
  [TH_PH_EH]  = { "EH", "ɛ",  "E",  "E",  TH_VIS_E,  TRUE,  { 0.50f, 0.60f, 0.00f, 0.00f, 0.40f, 0.00f } },
  [TH_PH_AE]  = { "AE", "æ",  "a",  "{",  TH_VIS_AA, TRUE,  { 0.70f, 0.60f, 0.00f, 0.00f, 0.40f, 0.10f } },
  [TH_PH_AA]  = { "AA", "ɑ",  "A:", "A",  TH_VIS_AA, TRUE,  { 0.90f, 0.30f, 0.10f, 0.00f, 0.20f, 0.10f } },
  [TH_PH_AO]  = { "AO", "ɔ",  "O:", "O",  TH_VIS_O,  TRUE,  { 0.70f, 0.10f, 0.60f, 0.00f, 0.10f, 0.00f } },
  [TH_PH_OH]  = { "OH", "ɒ",  "0",  "Q",  TH_VIS_O,  TRUE,  { 0.75f, 0.15f, 0.50f, 0.00f, 0.10f, 0.00f } },
  [TH_PH_AH]  = { "AH", "ʌ",  "V",  "V",  TH_VIS_AA, TRUE,  { 0.60f, 0.40f, 0.10f, 0.00f, 0.30f, 0.00f } },
  [TH_PH_AX]  = { "AX", "ə",  "@",  "@",  TH_VIS_E,  TRUE,  { 0.35f, 0.40f, 0.10f, 0.00f, 0.30f, 0.00f } },
  [TH_PH_ER]  = { "ER", "ɝ",  "3:", "r=", TH_VIS_R,  TRUE,  { 0.35f, 0.20f, 0.50f, 0.00f, 0.20f, 0.00f } },
  [TH_PH_UH]  = { "UH", "ʊ",  "U",  "U",  TH_VIS_U,  TRUE,  { 0.30f, 0.20f, 0.60f, 0.00f, 0.10f, 0.00f } },
  [TH_PH_UW]  = { "UW", "u",  "u:", "u",  TH_VIS_U,  TRUE,  { 0.20f, 0.00f, 0.90f, 0.00f, 0.00f, 0.00f } },
  [TH_PH_EY]  = { "EY", "eɪ", "eI", "EI", TH_VIS_E,  TRUE,  { 0.45f, 0.70f, 0.00f, 0.00f, 0.50f, 0.00f } },
  [TH_PH_AY]  = { "AY", "aɪ", "aI", "AI", TH_VIS_AA, TRUE,  { 0.75f, 0.45f, 0.00f, 0.00f, 0.30f, 0.10f } },
  [TH_PH_OY]  = { "OY", "ɔɪ", "OI", "OI", TH_VIS_O,  TRUE,  { 0.60f, 0.20f, 0.60f, 0.00f, 0.20f, 0.00f } },
  [TH_PH_AW]  = { "AW", "aʊ", "aU", "aU", TH_VIS_AA, TRUE,  { 0.75f, 0.30f, 0.40f, 0.00f, 0.20f, 0.00f } },
  [TH_PH_OW]  = { "OW", "oʊ", "oU", "@U", TH_VIS_O,  TRUE,  { 0.50f, 0.10f, 0.75f, 0.00f, 0.10f, 0.00f } },
  [TH_PH_P]   = { "P",  "p",  "p",  "p",  TH_VIS_PBM, FALSE, { 0.00f, 0.35f, 0.10f, 1.00f, 0.00f, 0.00f } },
  [TH_PH_B]   = { "B",  "b",  "b",  "b",  TH_VIS_PBM, FALSE, { 0.00f, 0.35f, 0.10f, 1.00f, 0.00f, 0.00f } },
  [TH_PH_M]   = { "M",  "m",  "m",  "m",  TH_VIS_PBM, FALSE, { 0.00f, 0.35f, 0.10f, 0.95f, 0.00f, 0.00f } },
  [TH_PH_F]   = { "F",  "f",  "f",  "f",  TH_VIS_FV, FALSE, { 0.10f, 0.45f, 0.00f, 0.30f, 1.00f, 0.00f } },
  [TH_PH_V]   = { "V",  "v",  "v",  "v",  TH_VIS_FV, FALSE, { 0.10f, 0.45f, 0.00f, 0.30f, 1.00f, 0.00f } },
  [TH_PH_TH]  = { "TH", "θ",  "T",  "T",  TH_VIS_TH, FALSE, { 0.20f, 0.45f, 0.00f, 0.00f, 0.60f, 1.00f } },
  [TH_PH_DH]  = { "DH", "ð",  "D",  "D",  TH_VIS_TH, FALSE, { 0.20f, 0.45f, 0.00f, 0.00f, 0.60f, 1.00f } },
  [TH_PH_T]   = { "T",  "t",  "t",  "t",  TH_VIS_TD, FALSE, { 0.25f, 0.50f, 0.00f, 0.00f, 0.60f, 0.30f } },
  [TH_PH_D]   = { "D",  "d",  "d",  "d",  TH_VIS_TD, FALSE, { 0.25f, 0.50f, 0.00f, 0.00f, 0.60f, 0.30f } },
  [TH_PH_N]   = { "N",  "n",  "n",  "n",  TH_VIS_NL, FALSE, { 0.25f, 0.45f, 0.00f, 0.00f, 0.50f, 0.30f } },
  [TH_PH_L]   = { "L",  "l",  "l",  "l",  TH_VIS_NL, FALSE, { 0.35f, 0.45f, 0.00f, 0.00f, 0.50f, 0.60f } },
  [TH_PH_S]   = { "S",  "s",  "s",  "s",  TH_VIS_SZ, FALSE, { 0.15f, 0.60f, 0.00f, 0.00f, 0.90f, 0.00f } },
  [TH_PH_Z]   = { "Z",  "z",  "z",  "z",  TH_VIS_SZ, FALSE, { 0.15f, 0.60f, 0.00f, 0.00f, 0.90f, 0.00f } },
  [TH_PH_SH]  = { "SH", "ʃ",  "S",  "S",  TH_VIS_CH, FALSE, { 0.20f, 0.20f, 0.70f, 0.00f, 0.70f, 0.00f } },
  [TH_PH_ZH]  = { "ZH", "ʒ",  "Z",  "Z",  TH_VIS_CH, FALSE, { 0.20f, 0.20f, 0.70f, 0.00f, 0.70f, 0.00f } },
  [TH_PH_CH]  = { "CH", "tʃ", "tS", "tS", TH_VIS_CH, FALSE, { 0.20f, 0.20f, 0.65f, 0.00f, 0.70f, 0.00f } },
  [TH_PH_JH]  = { "JH", "dʒ", "dZ", "dZ", TH_VIS_CH, FALSE, { 0.20f, 0.20f, 0.65f, 0.00f, 0.70f, 0.00f } },
  [TH_PH_K]   = { "K",  "k",  "k",  "k",  TH_VIS_KG, FALSE, { 0.35f, 0.45f, 0.00f, 0.00f, 0.30f, 0.00f } },
  [TH_PH_G]   = { "G",  "ɡ",  "g",  "g",  TH_VIS_KG, FALSE, { 0.35f, 0.45f, 0.00f, 0.00f, 0.30f, 0.00f } },
  [TH_PH_NG]  = { "NG", "ŋ",  "N",  "N",  TH_VIS_KG, FALSE, { 0.30f, 0.45f, 0.00f, 0.00f, 0.30f, 0.00f } },
  [TH_PH_HH]  = { "HH", "h",  "h",  "h",  TH_VIS_KG, FALSE, { 0.50f, 0.40f, 0.05f, 0.00f, 0.30f, 0.00f } },
  [TH_PH_W]   = { "W",  "w",  "w",  "w",  TH_VIS_U,  FALSE, { 0.15f, 0.00f, 1.00f, 0.00f, 0.00f, 0.00f } },
  [TH_PH_R]   = { "R",  "ɹ",  "r",  "r",  TH_VIS_R,  FALSE, { 0.25f, 0.20f, 0.60f, 0.00f, 0.20f, 0.00f } },
  [TH_PH_Y]   = { "Y",  "j",  "j",  "j",  TH_VIS_I,  FALSE, { 0.20f, 0.80f, 0.00f, 0.00f, 0.50f, 0.00f } },
};

static const char *const viseme_names[TH_N_VISEMES] = {
  "sil", "p_b_m", "f_v", "th_dh", "t_d", "k_g", "ch_sh", "s_z", "n_l", "r",
  "aa", "e", "i", "o", "u",
};

static const ThPhoneme viseme_representatives[TH_N_VISEMES] = {
  TH_PH_SIL, TH_PH_P, TH_PH_F, TH_PH_TH, TH_PH_T, TH_PH_K, TH_PH_SH, TH_PH_S,
  TH_PH_N, TH_PH_R, TH_PH_AA, TH_PH_EH, TH_PH_IY, TH_PH_AO, TH_PH_UW,
};

static const char *const alphabet_names[TH_N_ALPHABETS] = {
  "internal", "arpabet", "ipa", "espeak", "sampa", "polly", "azure", "auto",
};

/* Symbols beyond each phoneme's primary one in its alphabet. */
typedef struct {
  ThAlphabet alphabet;
  const char *symbol;
  ThPhoneme phoneme;
} Alias;

static const Alias aliases[] = {
  /* ARPAbet extensions (TIMIT, CMUdict variants) */
  { TH_ALPHABET_ARPABET, "AXR", TH_PH_ER }, { TH_ALPHABET_ARPABET, "IX", TH_PH_IH },
  { TH_ALPHABET_ARPABET, "UX", TH_PH_UW }, { TH_ALPHABET_ARPABET, "DX", TH_PH_T },
  { TH_ALPHABET_ARPABET, "NX", TH_PH_N }, { TH_ALPHABET_ARPABET, "EL", TH_PH_L },
  { TH_ALPHABET_ARPABET, "EM", TH_PH_M }, { TH_ALPHABET_ARPABET, "EN", TH_PH_N },
  { TH_ALPHABET_ARPABET, "Q", TH_PH_T }, { TH_ALPHABET_ARPABET, "H", TH_PH_HH },
  { TH_ALPHABET_ARPABET, "AX-H", TH_PH_AX },
  /* IPA: MFA's english_mfa phones, British vowels, common narrow symbols.
   * Length marks and diacritics are stripped before the lookup. */
  { TH_ALPHABET_IPA, "ɚ", TH_PH_ER }, { TH_ALPHABET_IPA, "ɜ", TH_PH_ER },
  { TH_ALPHABET_IPA, "ɝ", TH_PH_ER }, { TH_ALPHABET_IPA, "ɐ", TH_PH_AH },
  { TH_ALPHABET_IPA, "e", TH_PH_EH }, { TH_ALPHABET_IPA, "a", TH_PH_AA },
  { TH_ALPHABET_IPA, "o", TH_PH_OW }, { TH_ALPHABET_IPA, "ʉ", TH_PH_UW },
  { TH_ALPHABET_IPA, "ɵ", TH_PH_OW }, { TH_ALPHABET_IPA, "ᵻ", TH_PH_IH },
  { TH_ALPHABET_IPA, "ɨ", TH_PH_IH }, { TH_ALPHABET_IPA, "ɘ", TH_PH_AX },
  { TH_ALPHABET_IPA, "ej", TH_PH_EY }, { TH_ALPHABET_IPA, "aj", TH_PH_AY },
  { TH_ALPHABET_IPA, "ɑɪ", TH_PH_AY }, { TH_ALPHABET_IPA, "ɔj", TH_PH_OY },
  { TH_ALPHABET_IPA, "aw", TH_PH_AW }, { TH_ALPHABET_IPA, "ow", TH_PH_OW },
  { TH_ALPHABET_IPA, "əʊ", TH_PH_OW }, { TH_ALPHABET_IPA, "əw", TH_PH_OW },
  { TH_ALPHABET_IPA, "ɪə", TH_PH_IH }, { TH_ALPHABET_IPA, "eə", TH_PH_EH },
  { TH_ALPHABET_IPA, "ɛə", TH_PH_EH }, { TH_ALPHABET_IPA, "ʊə", TH_PH_UH },
  { TH_ALPHABET_IPA, "ɑɹ", TH_PH_AA }, { TH_ALPHABET_IPA, "ɔɹ", TH_PH_AO },
  { TH_ALPHABET_IPA, "ʧ", TH_PH_CH }, { TH_ALPHABET_IPA, "ʤ", TH_PH_JH },
  { TH_ALPHABET_IPA, "g", TH_PH_G }, { TH_ALPHABET_IPA, "r", TH_PH_R },
  { TH_ALPHABET_IPA, "ɾ", TH_PH_T }, { TH_ALPHABET_IPA, "ʔ", TH_PH_T },
  { TH_ALPHABET_IPA, "ɫ", TH_PH_L }, { TH_ALPHABET_IPA, "ʎ", TH_PH_L },
  { TH_ALPHABET_IPA, "ɲ", TH_PH_N }, { TH_ALPHABET_IPA, "ɱ", TH_PH_M },
  { TH_ALPHABET_IPA, "c", TH_PH_K }, { TH_ALPHABET_IPA, "ɟ", TH_PH_G },
  { TH_ALPHABET_IPA, "x", TH_PH_K }, { TH_ALPHABET_IPA, "ɣ", TH_PH_G },
  { TH_ALPHABET_IPA, "ç", TH_PH_HH }, { TH_ALPHABET_IPA, "ɦ", TH_PH_HH },
  { TH_ALPHABET_IPA, "ʍ", TH_PH_W }, { TH_ALPHABET_IPA, "ɹ̩", TH_PH_ER },
  /* espeak-ng English mnemonics (phsource/ph_english*) */
  { TH_ALPHABET_ESPEAK, "i", TH_PH_IY }, { TH_ALPHABET_ESPEAK, "I2", TH_PH_IH },
  { TH_ALPHABET_ESPEAK, "I#", TH_PH_IH }, { TH_ALPHABET_ESPEAK, "e", TH_PH_EH },
  { TH_ALPHABET_ESPEAK, "E2", TH_PH_EH }, { TH_ALPHABET_ESPEAK, "a#", TH_PH_AH },
  { TH_ALPHABET_ESPEAK, "aa", TH_PH_AA }, { TH_ALPHABET_ESPEAK, "A@", TH_PH_AA },
  { TH_ALPHABET_ESPEAK, "A", TH_PH_AA }, { TH_ALPHABET_ESPEAK, "O", TH_PH_AO },
  { TH_ALPHABET_ESPEAK, "O@", TH_PH_AO }, { TH_ALPHABET_ESPEAK, "o@", TH_PH_AO },
  { TH_ALPHABET_ESPEAK, "@2", TH_PH_AX }, { TH_ALPHABET_ESPEAK, "@5", TH_PH_AX },
  { TH_ALPHABET_ESPEAK, "@L", TH_PH_L }, { TH_ALPHABET_ESPEAK, "@r", TH_PH_ER },
  { TH_ALPHABET_ESPEAK, "3", TH_PH_ER }, { TH_ALPHABET_ESPEAK, "3:r", TH_PH_ER },
  { TH_ALPHABET_ESPEAK, "u", TH_PH_UW }, { TH_ALPHABET_ESPEAK, "U@", TH_PH_UH },
  { TH_ALPHABET_ESPEAK, "@U", TH_PH_OW }, { TH_ALPHABET_ESPEAK, "i@", TH_PH_IH },
  { TH_ALPHABET_ESPEAK, "i@3", TH_PH_IH }, { TH_ALPHABET_ESPEAK, "e@", TH_PH_EH },
  { TH_ALPHABET_ESPEAK, "aI@", TH_PH_AY }, { TH_ALPHABET_ESPEAK, "aI3", TH_PH_AY },
  { TH_ALPHABET_ESPEAK, "aU@", TH_PH_AW }, { TH_ALPHABET_ESPEAK, "IR", TH_PH_ER },
  { TH_ALPHABET_ESPEAK, "VR", TH_PH_ER }, { TH_ALPHABET_ESPEAK, "r-", TH_PH_R },
  { TH_ALPHABET_ESPEAK, "l/", TH_PH_L }, { TH_ALPHABET_ESPEAK, "n-", TH_PH_N },
  { TH_ALPHABET_ESPEAK, "m-", TH_PH_M }, { TH_ALPHABET_ESPEAK, "t#", TH_PH_T },
  { TH_ALPHABET_ESPEAK, "d#", TH_PH_D }, { TH_ALPHABET_ESPEAK, "z#", TH_PH_Z },
  { TH_ALPHABET_ESPEAK, "?", TH_PH_T }, { TH_ALPHABET_ESPEAK, "x", TH_PH_K },
  { TH_ALPHABET_ESPEAK, "C", TH_PH_HH }, { TH_ALPHABET_ESPEAK, "W", TH_PH_W },
  /* espeak-ng's other languages (de fr es it pt nl pl ru cmn ja hi ar: the phoneme
   * tables of espeak-ng-data/phontab and what their pangrams speak). Each maps to
   * the English phoneme whose mouth shape is closest: rounded front vowels to the
   * rounded ones, every rhotic (taps, trills) to R, affricates to their sibilant,
   * emphatic and retroflex consonants to the plain ones, a diphthong with a glide
   * to its main vowel. */
  { TH_ALPHABET_ESPEAK, "o", TH_PH_OW }, { TH_ALPHABET_ESPEAK, "o:", TH_PH_OW },
  { TH_ALPHABET_ESPEAK, "o/", TH_PH_OW }, { TH_ALPHABET_ESPEAK, "o-", TH_PH_OW },
  { TH_ALPHABET_ESPEAK, "e:", TH_PH_EY }, { TH_ALPHABET_ESPEAK, "E:", TH_PH_EH },
  { TH_ALPHABET_ESPEAK, "I:", TH_PH_IY }, { TH_ALPHABET_ESPEAK, "a:", TH_PH_AA },
  { TH_ALPHABET_ESPEAK, "&:", TH_PH_AE }, { TH_ALPHABET_ESPEAK, "&", TH_PH_AH },
  { TH_ALPHABET_ESPEAK, "&/", TH_PH_AH }, { TH_ALPHABET_ESPEAK, "&U", TH_PH_AW },
  { TH_ALPHABET_ESPEAK, "y", TH_PH_UW }, { TH_ALPHABET_ESPEAK, "y:", TH_PH_UW },
  { TH_ALPHABET_ESPEAK, "y-", TH_PH_UW }, { TH_ALPHABET_ESPEAK, "Y", TH_PH_UH },
  { TH_ALPHABET_ESPEAK, "Y:", TH_PH_UH }, { TH_ALPHABET_ESPEAK, "8", TH_PH_UH },
  { TH_ALPHABET_ESPEAK, "u\"", TH_PH_UW }, { TH_ALPHABET_ESPEAK, "UR", TH_PH_UH },
  { TH_ALPHABET_ESPEAK, "iR", TH_PH_IH }, { TH_ALPHABET_ESPEAK, "EI", TH_PH_EY },
  { TH_ALPHABET_ESPEAK, "OY", TH_PH_OY }, { TH_ALPHABET_ESPEAK, "oI", TH_PH_OY },
  { TH_ALPHABET_ESPEAK, "eU", TH_PH_EH }, { TH_ALPHABET_ESPEAK, "EU", TH_PH_EH },
  { TH_ALPHABET_ESPEAK, "Wy", TH_PH_UH }, { TH_ALPHABET_ESPEAK, "VU", TH_PH_AW },
  { TH_ALPHABET_ESPEAK, "yU", TH_PH_UW }, { TH_ALPHABET_ESPEAK, "ja", TH_PH_AA },
  { TH_ALPHABET_ESPEAK, "ju", TH_PH_UW }, { TH_ALPHABET_ESPEAK, "ai", TH_PH_AY },
  { TH_ALPHABET_ESPEAK, "Au", TH_PH_AW }, { TH_ALPHABET_ESPEAK, "ei", TH_PH_EY },
  { TH_ALPHABET_ESPEAK, "i[", TH_PH_IH }, { TH_ALPHABET_ESPEAK, "i.", TH_PH_IY },
  { TH_ALPHABET_ESPEAK, "iA", TH_PH_AA }, { TH_ALPHABET_ESPEAK, "iAu", TH_PH_AW },
  { TH_ALPHABET_ESPEAK, "iE", TH_PH_EH }, { TH_ALPHABET_ESPEAK, "io", TH_PH_OW },
  { TH_ALPHABET_ESPEAK, "iou", TH_PH_OW }, { TH_ALPHABET_ESPEAK, "ong", TH_PH_OW },
  { TH_ALPHABET_ESPEAK, "uA", TH_PH_AA }, { TH_ALPHABET_ESPEAK, "ua", TH_PH_AA },
  { TH_ALPHABET_ESPEAK, "uai", TH_PH_AY }, { TH_ALPHABET_ESPEAK, "u@", TH_PH_AX },
  { TH_ALPHABET_ESPEAK, "uei", TH_PH_EY }, { TH_ALPHABET_ESPEAK, "uo", TH_PH_OW },
  { TH_ALPHABET_ESPEAK, "ou", TH_PH_OW }, { TH_ALPHABET_ESPEAK, "yu", TH_PH_UW },
  { TH_ALPHABET_ESPEAK, "y&", TH_PH_AH }, { TH_ALPHABET_ESPEAK, "yE", TH_PH_EH },
  { TH_ALPHABET_ESPEAK, "y@", TH_PH_AX }, { TH_ALPHABET_ESPEAK, "yi", TH_PH_IY },
  { TH_ALPHABET_ESPEAK, "a.", TH_PH_AA }, { TH_ALPHABET_ESPEAK, "u.", TH_PH_UW },
  { TH_ALPHABET_ESPEAK, "ts", TH_PH_S }, { TH_ALPHABET_ESPEAK, "tsh", TH_PH_S },
  { TH_ALPHABET_ESPEAK, "t_s", TH_PH_S }, { TH_ALPHABET_ESPEAK, "dz", TH_PH_Z },
  { TH_ALPHABET_ESPEAK, "ts;", TH_PH_CH }, { TH_ALPHABET_ESPEAK, "dz;", TH_PH_JH },
  { TH_ALPHABET_ESPEAK, "tS;h", TH_PH_CH }, { TH_ALPHABET_ESPEAK, "ts.", TH_PH_CH },
  { TH_ALPHABET_ESPEAK, "ts.h", TH_PH_CH }, { TH_ALPHABET_ESPEAK, "t_s\\", TH_PH_CH },
  { TH_ALPHABET_ESPEAK, "d_z\\", TH_PH_JH }, { TH_ALPHABET_ESPEAK, "s.", TH_PH_SH },
  { TH_ALPHABET_ESPEAK, "s\\", TH_PH_SH }, { TH_ALPHABET_ESPEAK, "ss", TH_PH_S },
  { TH_ALPHABET_ESPEAK, "s[", TH_PH_S }, { TH_ALPHABET_ESPEAK, "z[", TH_PH_Z },
  { TH_ALPHABET_ESPEAK, "t[", TH_PH_T }, { TH_ALPHABET_ESPEAK, "d[", TH_PH_D },
  { TH_ALPHABET_ESPEAK, "t.", TH_PH_T }, { TH_ALPHABET_ESPEAK, "d.", TH_PH_D },
  { TH_ALPHABET_ESPEAK, "n.", TH_PH_N }, { TH_ALPHABET_ESPEAK, "n_", TH_PH_N },
  { TH_ALPHABET_ESPEAK, "N\\", TH_PH_NG }, { TH_ALPHABET_ESPEAK, "ph", TH_PH_P },
  { TH_ALPHABET_ESPEAK, "th", TH_PH_T }, { TH_ALPHABET_ESPEAK, "kh", TH_PH_K },
  { TH_ALPHABET_ESPEAK, "c", TH_PH_K }, { TH_ALPHABET_ESPEAK, "q", TH_PH_K },
  { TH_ALPHABET_ESPEAK, "X", TH_PH_K }, { TH_ALPHABET_ESPEAK, "#X", TH_PH_K },
  { TH_ALPHABET_ESPEAK, "J", TH_PH_JH }, { TH_ALPHABET_ESPEAK, "pF", TH_PH_P },
  { TH_ALPHABET_ESPEAK, "p\\", TH_PH_F }, { TH_ALPHABET_ESPEAK, "B", TH_PH_B },
  { TH_ALPHABET_ESPEAK, "Q", TH_PH_G }, { TH_ALPHABET_ESPEAK, "gH", TH_PH_G },
  { TH_ALPHABET_ESPEAK, "dH", TH_PH_DH }, { TH_ALPHABET_ESPEAK, "H", TH_PH_HH },
  { TH_ALPHABET_ESPEAK, "j.", TH_PH_Y }, { TH_ALPHABET_ESPEAK, "_j", TH_PH_Y },
  { TH_ALPHABET_ESPEAK, "R", TH_PH_R }, { TH_ALPHABET_ESPEAK, "*", TH_PH_R },
  { TH_ALPHABET_ESPEAK, "**", TH_PH_R }, { TH_ALPHABET_ESPEAK, "r`", TH_PH_R },
  { TH_ALPHABET_ESPEAK, "r.", TH_PH_R }, { TH_ALPHABET_ESPEAK, "iU", TH_PH_IY },
  /* X-SAMPA as MaryTTS writes it */
  { TH_ALPHABET_SAMPA, "3`", TH_PH_ER }, { TH_ALPHABET_SAMPA, "@`", TH_PH_ER },
  { TH_ALPHABET_SAMPA, "3", TH_PH_ER }, { TH_ALPHABET_SAMPA, "oU", TH_PH_OW },
  { TH_ALPHABET_SAMPA, "eI", TH_PH_EY }, { TH_ALPHABET_SAMPA, "aI", TH_PH_AY },
  { TH_ALPHABET_SAMPA, "e", TH_PH_EH }, { TH_ALPHABET_SAMPA, "r\\", TH_PH_R },
  { TH_ALPHABET_SAMPA, "4", TH_PH_T }, { TH_ALPHABET_SAMPA, "?", TH_PH_T },
  { TH_ALPHABET_SAMPA, "l=", TH_PH_L }, { TH_ALPHABET_SAMPA, "n=", TH_PH_N },
  { TH_ALPHABET_SAMPA, "m=", TH_PH_M }, { TH_ALPHABET_SAMPA, "5", TH_PH_L },
  /* Amazon Polly visemes ("Viseme table" of the Polly developer guide) */
  { TH_ALPHABET_POLLY_VISEME, "p", TH_PH_P }, { TH_ALPHABET_POLLY_VISEME, "t", TH_PH_T },
  { TH_ALPHABET_POLLY_VISEME, "S", TH_PH_SH }, { TH_ALPHABET_POLLY_VISEME, "T", TH_PH_TH },
  { TH_ALPHABET_POLLY_VISEME, "f", TH_PH_F }, { TH_ALPHABET_POLLY_VISEME, "k", TH_PH_K },
  { TH_ALPHABET_POLLY_VISEME, "i", TH_PH_IY }, { TH_ALPHABET_POLLY_VISEME, "r", TH_PH_R },
  { TH_ALPHABET_POLLY_VISEME, "s", TH_PH_S }, { TH_ALPHABET_POLLY_VISEME, "u", TH_PH_UW },
  { TH_ALPHABET_POLLY_VISEME, "@", TH_PH_AX }, { TH_ALPHABET_POLLY_VISEME, "a", TH_PH_AE },
  { TH_ALPHABET_POLLY_VISEME, "e", TH_PH_EH }, { TH_ALPHABET_POLLY_VISEME, "E", TH_PH_ER },
  { TH_ALPHABET_POLLY_VISEME, "o", TH_PH_OW }, { TH_ALPHABET_POLLY_VISEME, "O", TH_PH_AO },
  /* Azure Speech viseme IDs (the en-US "Map phonemes to visemes" table): each ID
   * stands for its first phoneme there, 0 is silence */
  { TH_ALPHABET_AZURE_VISEME, "0", TH_PH_SIL }, { TH_ALPHABET_AZURE_VISEME, "1", TH_PH_AX },
  { TH_ALPHABET_AZURE_VISEME, "2", TH_PH_AA }, { TH_ALPHABET_AZURE_VISEME, "3", TH_PH_AO },
  { TH_ALPHABET_AZURE_VISEME, "4", TH_PH_EH }, { TH_ALPHABET_AZURE_VISEME, "5", TH_PH_ER },
  { TH_ALPHABET_AZURE_VISEME, "6", TH_PH_IY }, { TH_ALPHABET_AZURE_VISEME, "7", TH_PH_UW },
  { TH_ALPHABET_AZURE_VISEME, "8", TH_PH_OW }, { TH_ALPHABET_AZURE_VISEME, "9", TH_PH_AW },
  { TH_ALPHABET_AZURE_VISEME, "10", TH_PH_OY }, { TH_ALPHABET_AZURE_VISEME, "11", TH_PH_AY },
  { TH_ALPHABET_AZURE_VISEME, "12", TH_PH_HH }, { TH_ALPHABET_AZURE_VISEME, "13", TH_PH_R },
  { TH_ALPHABET_AZURE_VISEME, "14", TH_PH_L }, { TH_ALPHABET_AZURE_VISEME, "15", TH_PH_S },
  { TH_ALPHABET_AZURE_VISEME, "16", TH_PH_SH }, { TH_ALPHABET_AZURE_VISEME, "17", TH_PH_DH },
  { TH_ALPHABET_AZURE_VISEME, "18", TH_PH_F }, { TH_ALPHABET_AZURE_VISEME, "19", TH_PH_T },
  { TH_ALPHABET_AZURE_VISEME, "20", TH_PH_K }, { TH_ALPHABET_AZURE_VISEME, "21", TH_PH_P },
};

/* Pause and silence labels of all the tools we read, in any alphabet. */
static const char *const silence_symbols[] = {
  "_", "_:", "_!", "_|", "||", "|", "sil", "sp", "spn", "pau", "#", "h#",
  "<p:>", "<sil>", "<s>", "</s>", "SIL", "SP", "SPN", "PAU",
  /* espeak-ng's clause pauses between sentences */
  ";", "_;", "_;_", NULL,
};

typedef struct {
  GHashTable *by_alphabet[TH_N_ALPHABETS];
  float distance[TH_N_PHONEMES * TH_N_PHONEMES];
} Tables;

static void
tables_add (GHashTable *table, const char *symbol, ThPhoneme ph)
{
  /* the first entry wins: primary symbols are added before aliases */
  if (symbol && *symbol && !g_hash_table_contains (table, symbol))
    g_hash_table_insert (table, (gpointer) symbol, GINT_TO_POINTER (ph));
}

/* Weights of the articulatory features in M: what the eye notices first (the
 * opening and a lip closure) counts most. */
static const float feature_weights[6] = { 1.0f, 0.6f, 0.8f, 1.0f, 0.5f, 0.4f };

static float
articulation_distance (const ThArticulation *a, const ThArticulation *b)
{
  const float da[6] = {
    a->opening - b->opening, a->spreading - b->spreading, a->rounding - b->rounding,
    a->closure - b->closure, a->teeth - b->teeth, a->tongue - b->tongue,
  };
  float sum = 0.f, wsum = 0.f;
  for (int k = 0; k < 6; k++) {
    sum += feature_weights[k] * da[k] * da[k];
    wsum += feature_weights[k];
  }
  /* each difference is at most 1, so this lies in [0, 1] */
  return sqrtf (sum / wsum);
}

static Tables *
tables_get (void)
{
  static Tables *tables;

  if (g_once_init_enter (&tables)) {
    Tables *t = g_new0 (Tables, 1);
    for (int a = 0; a < TH_N_ALPHABETS; a++)
      t->by_alphabet[a] = g_hash_table_new (g_str_hash, g_str_equal);
    for (int p = 0; p < TH_N_PHONEMES; p++) {
      const PhonemeInfo *info = &phonemes[p];
      tables_add (t->by_alphabet[TH_ALPHABET_INTERNAL], info->name, p);
      if (p != TH_PH_SIL && p != TH_PH_OH)
        tables_add (t->by_alphabet[TH_ALPHABET_ARPABET], info->name, p);
      tables_add (t->by_alphabet[TH_ALPHABET_IPA], info->ipa, p);
      tables_add (t->by_alphabet[TH_ALPHABET_ESPEAK], info->espeak, p);
      tables_add (t->by_alphabet[TH_ALPHABET_SAMPA], info->sampa, p);
    }
    for (gsize i = 0; i < G_N_ELEMENTS (aliases); i++)
      tables_add (t->by_alphabet[aliases[i].alphabet], aliases[i].symbol, aliases[i].phoneme);
    for (int a = 0; a < TH_N_PHONEMES; a++)
      for (int b = 0; b < TH_N_PHONEMES; b++)
        t->distance[a * TH_N_PHONEMES + b] =
            a == b ? 0.f : articulation_distance (&phonemes[a].art, &phonemes[b].art);
    g_once_init_leave (&tables, t);
  }
  return tables;
}

const char *
th_phoneme_name (ThPhoneme ph)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES, "SIL");
  return phonemes[ph].name;
}

const char *
th_phoneme_ipa (ThPhoneme ph)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES, "");
  return phonemes[ph].ipa;
}

ThViseme
th_phoneme_viseme (ThPhoneme ph)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES, TH_VIS_SIL);
  return phonemes[ph].viseme;
}

gboolean
th_phoneme_is_vowel (ThPhoneme ph)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES, FALSE);
  return phonemes[ph].vowel;
}

const ThArticulation *
th_phoneme_articulation (ThPhoneme ph)
{
  g_return_val_if_fail (ph < TH_N_PHONEMES, &phonemes[TH_PH_SIL].art);
  return &phonemes[ph].art;
}

const char *
th_viseme_name (ThViseme vis)
{
  g_return_val_if_fail (vis < TH_N_VISEMES, "sil");
  return viseme_names[vis];
}

ThPhoneme
th_viseme_representative (ThViseme vis)
{
  g_return_val_if_fail (vis < TH_N_VISEMES, TH_PH_SIL);
  return viseme_representatives[vis];
}

const char *
th_alphabet_name (ThAlphabet alphabet)
{
  g_return_val_if_fail (alphabet < TH_N_ALPHABETS, "internal");
  return alphabet_names[alphabet];
}

gboolean
th_alphabet_from_name (const char *name, ThAlphabet *alphabet)
{
  g_return_val_if_fail (name != NULL, FALSE);
  for (int a = 0; a < TH_N_ALPHABETS; a++) {
    if (g_ascii_strcasecmp (name, alphabet_names[a]) == 0) {
      *alphabet = a;
      return TRUE;
    }
  }
  if (g_ascii_strcasecmp (name, "x-sampa") == 0 || g_ascii_strcasecmp (name, "mary") == 0) {
    *alphabet = TH_ALPHABET_SAMPA;
    return TRUE;
  }
  if (g_ascii_strcasecmp (name, "cmu") == 0 || g_ascii_strcasecmp (name, "htk") == 0) {
    *alphabet = TH_ALPHABET_ARPABET;
    return TRUE;
  }
  return FALSE;
}

static gboolean
is_silence (const char *s)
{
  if (*s == '\0')
    return TRUE;
  for (int i = 0; silence_symbols[i]; i++)
    if (strcmp (s, silence_symbols[i]) == 0)
      return TRUE;
  return FALSE;
}

/* IPA without stress, length, tie bars, modifier letters and combining marks. */
static char *
ipa_strip (const char *s)
{
  GString *out = g_string_new (NULL);
  for (const char *p = s; *p; p = g_utf8_next_char (p)) {
    gunichar c = g_utf8_get_char (p);
    GUnicodeType type = g_unichar_type (c);
    if (c == 0x02C8 || c == 0x02CC || c == 0x02D0 || c == 0x02D1 || c == '\'' || c == ','
        || c == ':' || c == '.')
      continue;
    if (type == G_UNICODE_NON_SPACING_MARK || type == G_UNICODE_ENCLOSING_MARK)
      continue;
    /* modifier letters: ʲ ʰ ʷ ˠ ˤ (but not the stress marks handled above) */
    if (type == G_UNICODE_MODIFIER_LETTER && c != 0x1D7B /* ᵻ is a letter here */)
      continue;
    g_string_append_unichar (out, c);
  }
  return g_string_free (out, FALSE);
}

/* ARPAbet: upper case, stress digits gone. */
static char *
arpabet_strip (const char *s)
{
  char *up = g_ascii_strup (s, -1);
  gsize len = strlen (up);
  while (len > 1 && g_ascii_isdigit (up[len - 1]))
    up[--len] = '\0';
  return up;
}

/* espeak: stress and syllable marks gone ('  ,  %  =  before or inside a name). */
static char *
espeak_strip (const char *s)
{
  GString *out = g_string_new (NULL);
  for (const char *p = s; *p; p++)
    if (*p != '\'' && *p != ',' && *p != '%' && *p != '=')
      g_string_append_c (out, *p);
  return g_string_free (out, FALSE);
}

static gboolean
lookup_in (ThAlphabet alphabet, const char *symbol, ThPhoneme *phoneme)
{
  Tables *t = tables_get ();
  g_autofree char *stripped = NULL;
  gpointer value;

  switch (alphabet) {
    case TH_ALPHABET_ARPABET:
      stripped = arpabet_strip (symbol);
      break;
    case TH_ALPHABET_IPA:
      stripped = ipa_strip (symbol);
      break;
    case TH_ALPHABET_ESPEAK:
      stripped = espeak_strip (symbol);
      break;
    case TH_ALPHABET_INTERNAL:
      stripped = g_ascii_strup (symbol, -1);
      break;
    default:
      stripped = g_strdup (symbol);
      break;
  }
  if (is_silence (stripped)) {
    *phoneme = TH_PH_SIL;
    return TRUE;
  }
  if (g_hash_table_lookup_extended (t->by_alphabet[alphabet], stripped, NULL, &value)) {
    *phoneme = GPOINTER_TO_INT (value);
    return TRUE;
  }
  /* espeak variants: a trailing digit or modifier names an allophone (I2, t#, l/) */
  if (alphabet == TH_ALPHABET_ESPEAK || alphabet == TH_ALPHABET_SAMPA) {
    gsize len = strlen (stripped);
    while (len > 1 && strchr ("0123456789#/-;~^", stripped[len - 1])) {
      stripped[--len] = '\0';
      if (g_hash_table_lookup_extended (t->by_alphabet[alphabet], stripped, NULL, &value)) {
        *phoneme = GPOINTER_TO_INT (value);
        return TRUE;
      }
    }
  }
  return FALSE;
}

/* The longest symbol of any alphabet with stress marks and modifiers is about 12 bytes. */
#define MAX_SYMBOL_BYTES 32

gboolean
th_phoneme_lookup (ThAlphabet alphabet, const char *symbol, ThPhoneme *phoneme,
                   GError **error)
{
  static const ThAlphabet auto_order[] = {
    TH_ALPHABET_IPA, TH_ALPHABET_ARPABET, TH_ALPHABET_ESPEAK, TH_ALPHABET_SAMPA,
    TH_ALPHABET_INTERNAL,
  };
  g_autofree char *trimmed = NULL;

  g_return_val_if_fail (alphabet < TH_N_ALPHABETS, FALSE);
  g_return_val_if_fail (phoneme != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (symbol == NULL || !g_utf8_validate (symbol, -1, NULL)) {
    g_set_error_literal (error, TH_PHONEME_ERROR, TH_PHONEME_ERROR_INVALID,
                         "Phoneme symbol is missing or not valid UTF-8");
    return FALSE;
  }
  trimmed = g_strstrip (g_strdup (symbol));
  /* no phoneme is longer; a longer label (100k digits in a hostile file) is unknown
   * at once instead of being stripped and rehashed one trailing digit at a time */
  if (strlen (trimmed) > MAX_SYMBOL_BYTES) {
    const char *cut = g_utf8_offset_to_pointer (trimmed, MIN (12, g_utf8_strlen (trimmed, -1)));
    g_set_error (error, TH_PHONEME_ERROR, TH_PHONEME_ERROR_UNKNOWN,
                 "Phoneme symbol \"%.*s...\" of %" G_GSIZE_FORMAT " bytes is longer than any "
                 "phoneme (%d bytes at most)", (int) (cut - trimmed), trimmed, strlen (trimmed),
                 MAX_SYMBOL_BYTES);
    return FALSE;
  }

  if (alphabet == TH_ALPHABET_AUTO) {
    for (gsize i = 0; i < G_N_ELEMENTS (auto_order); i++)
      if (lookup_in (auto_order[i], trimmed, phoneme))
        return TRUE;
  } else if (lookup_in (alphabet, trimmed, phoneme)) {
    return TRUE;
  }
  g_set_error (error, TH_PHONEME_ERROR, TH_PHONEME_ERROR_UNKNOWN,
               "Unknown %s phoneme symbol \"%s\"", th_alphabet_name (alphabet), trimmed);
  return FALSE;
}

ThPhoneme
th_phoneme_lookup_fallback (ThAlphabet alphabet, const char *symbol, gboolean *known)
{
  ThPhoneme ph;
  gboolean ok = th_phoneme_lookup (alphabet, symbol, &ph, NULL);
  if (known)
    *known = ok;
  return ok ? ph : TH_PH_AX;
}

float
th_phoneme_distance (ThPhoneme a, ThPhoneme b)
{
  g_return_val_if_fail (a < TH_N_PHONEMES && b < TH_N_PHONEMES, 1.f);
  return tables_get ()->distance[a * TH_N_PHONEMES + b];
}

const float *
th_phoneme_distance_matrix (void)
{
  return tables_get ()->distance;
}
