/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-phoneme: mappings, visemes and the distance matrix M. */
#include <math.h>

#include "th-check.h"
#include "th-phoneme.h"

static ThPhoneme
lookup_ok (ThAlphabet alphabet, const char *symbol)
{
  GError *error = NULL;
  ThPhoneme ph = TH_N_PHONEMES;
  gboolean ok = th_phoneme_lookup (alphabet, symbol, &ph, &error);
  ck_assert_msg (ok, "%s \"%s\": %s", th_alphabet_name (alphabet), symbol,
                 error ? error->message : "?");
  ck_assert_ptr_null (error);
  return ph;
}

START_TEST (test_matrix_properties)
{
  for (int a = 0; a < TH_N_PHONEMES; a++) {
    ck_assert_float_eq (th_phoneme_distance (a, a), 0.f);
    for (int b = 0; b < TH_N_PHONEMES; b++) {
      float d = th_phoneme_distance (a, b);
      ck_assert (d >= 0.f && d <= 1.f);
      ck_assert_float_eq (d, th_phoneme_distance (b, a));
      /* a metric: the triangle inequality holds through every third phoneme */
      for (int c = 0; c < TH_N_PHONEMES; c++)
        ck_assert (d <= th_phoneme_distance (a, c) + th_phoneme_distance (c, b) + 1e-6f);
    }
  }
}
END_TEST

START_TEST (test_matrix_values)
{
  /* worked by hand from the articulation table: P (0, .35, .1, 1, 0, 0) against
   * AA (.9, .3, .1, 0, .2, .1), weights (1, .6, .8, 1, .5, .4), sum 4.3:
   * sqrt ((.81 + .6 * .0025 + 1 + .5 * .04 + .4 * .01) / 4.3) = 0.653350 */
  ck_assert_float_eq_tol (th_phoneme_distance (TH_PH_P, TH_PH_AA), 0.653350f, 1e-5f);
  /* SIL against P: sqrt ((.6 * .0025 + .04) / 4.3) = 0.098241 */
  ck_assert_float_eq_tol (th_phoneme_distance (TH_PH_SIL, TH_PH_P), 0.098241f, 1e-5f);
  /* b and p look the same; m nearly; a bilabial is far from an open vowel */
  ck_assert_float_eq (th_phoneme_distance (TH_PH_P, TH_PH_B), 0.f);
  ck_assert (th_phoneme_distance (TH_PH_P, TH_PH_M) < 0.05f);
  ck_assert (th_phoneme_distance (TH_PH_P, TH_PH_AA) > 0.5f);
  /* rounded vowels are nearer each other than to spread ones */
  ck_assert (th_phoneme_distance (TH_PH_UW, TH_PH_W) < th_phoneme_distance (TH_PH_UW, TH_PH_IY));
}
END_TEST

START_TEST (test_visemes)
{
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_P), TH_VIS_PBM);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_B), TH_VIS_PBM);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_M), TH_VIS_PBM);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_F), TH_VIS_FV);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_V), TH_VIS_FV);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_TH), TH_VIS_TH);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_DH), TH_VIS_TH);
  ck_assert_int_eq (th_phoneme_viseme (TH_PH_SIL), TH_VIS_SIL);
  /* every viseme has phonemes, and its representative belongs to it */
  for (int v = 0; v < TH_N_VISEMES; v++) {
    int members = 0;
    for (int p = 0; p < TH_N_PHONEMES; p++)
      members += th_phoneme_viseme (p) == (ThViseme) v;
    ck_assert_int_gt (members, 0);
    ck_assert_int_eq (th_phoneme_viseme (th_viseme_representative (v)), v);
    ck_assert_str_ne (th_viseme_name (v), "");
  }
}
END_TEST

START_TEST (test_espeak)
{
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "p"), TH_PH_P);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "aI"), TH_PH_AY);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "@"), TH_PH_AX);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "3:"), TH_PH_ER);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "'a"), TH_PH_AE);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "T"), TH_PH_TH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "D"), TH_PH_DH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "tS"), TH_PH_CH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "oU"), TH_PH_OW);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "_:"), TH_PH_SIL);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "I2"), TH_PH_IH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "l/"), TH_PH_L);
  /* an allophone suffix unknown to the table falls back to its base */
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ESPEAK, "n#"), TH_PH_N);
}
END_TEST

START_TEST (test_ipa)
{
  /* the phones of MFA's english_mfa model */
  static const char *const mfa[] = {
    "ɑ", "ɑː", "æ", "aj", "aw", "b", "bʲ", "c", "cʰ", "d", "dʒ", "dʲ", "d̪", "e", "ej", "f",
    "fʲ", "h", "i", "iː", "j", "k", "kʰ", "kʷ", "l", "m", "mʲ", "m̩", "n", "n̩", "o", "ow",
    "p", "pʰ", "s", "t", "tʃ", "tʰ", "tʲ", "tʷ", "t̪", "u", "uː", "v", "w", "z", "ç", "ð",
    "ŋ", "ɐ", "ɒ", "ɒː", "ɔ", "ɔj", "ə", "əw", "ɚ", "ɛ", "ɛː", "ɜ", "ɜː", "ɝ", "ɟ", "ɡ",
    "ɪ", "ɫ", "ɫ̩", "ɲ", "ɹ", "ɾ", "ʃ", "ʉ", "ʉː", "ʊ", "ʎ", "ʒ", "ʔ", "θ",
  };
  for (gsize i = 0; i < G_N_ELEMENTS (mfa); i++)
    lookup_ok (TH_ALPHABET_IPA, mfa[i]);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "tʲ"), TH_PH_T);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "ɫ"), TH_PH_L);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "aj"), TH_PH_AY);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "ɚ"), TH_PH_ER);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "iː"), TH_PH_IY);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "ˈæ"), TH_PH_AE);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "ð"), TH_PH_DH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, "oʊ"), TH_PH_OW);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, ""), TH_PH_SIL);
}
END_TEST

START_TEST (test_arpabet_sampa_polly)
{
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ARPABET, "AH0"), TH_PH_AH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ARPABET, "aa1"), TH_PH_AA);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ARPABET, "ER2"), TH_PH_ER);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ARPABET, "sil"), TH_PH_SIL);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ARPABET, "sp"), TH_PH_SIL);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_ARPABET, "HH"), TH_PH_HH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_SAMPA, "{"), TH_PH_AE);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_SAMPA, "r="), TH_PH_ER);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_SAMPA, "@U"), TH_PH_OW);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_SAMPA, "_"), TH_PH_SIL);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_POLLY_VISEME, "p"), TH_PH_P);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_POLLY_VISEME, "E"), TH_PH_ER);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_POLLY_VISEME, "sil"), TH_PH_SIL);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_INTERNAL, "oh"), TH_PH_OH);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_AUTO, "AY1"), TH_PH_AY);
  ck_assert_int_eq (lookup_ok (TH_ALPHABET_AUTO, "ʃ"), TH_PH_SH);
  /* every internal name maps back to itself */
  for (int p = 0; p < TH_N_PHONEMES; p++) {
    ck_assert_int_eq (lookup_ok (TH_ALPHABET_INTERNAL, th_phoneme_name (p)), p);
    ck_assert_int_eq (lookup_ok (TH_ALPHABET_IPA, th_phoneme_ipa (p)), p);
  }
}
END_TEST

START_TEST (test_unknown)
{
  GError *error = NULL;
  ThPhoneme ph = TH_PH_P;
  gboolean known = TRUE;

  ck_assert (!th_phoneme_lookup (TH_ALPHABET_ARPABET, "XYZ", &ph, &error));
  ck_assert_error_matches (error, TH_PHONEME_ERROR, TH_PHONEME_ERROR_UNKNOWN);
  g_clear_error (&error);
  ck_assert_int_eq (ph, TH_PH_P);
  ck_assert (!th_phoneme_lookup (TH_ALPHABET_IPA, "\xff\xfe", &ph, &error));
  ck_assert_error_matches (error, TH_PHONEME_ERROR, TH_PHONEME_ERROR_INVALID);
  g_clear_error (&error);
  ck_assert (!th_phoneme_lookup (TH_ALPHABET_AUTO, "QQQ", &ph, &error));
  g_clear_error (&error);
  ck_assert_int_eq (th_phoneme_lookup_fallback (TH_ALPHABET_IPA, "☃", &known), TH_PH_AX);
  ck_assert (!known);
  ck_assert_int_eq (th_phoneme_lookup_fallback (TH_ALPHABET_IPA, "m", &known), TH_PH_M);
  ck_assert (known);
}
END_TEST

START_TEST (test_alphabet_names)
{
  ThAlphabet a;
  for (int i = 0; i < TH_N_ALPHABETS; i++) {
    ck_assert (th_alphabet_from_name (th_alphabet_name (i), &a));
    ck_assert_int_eq (a, i);
  }
  ck_assert (th_alphabet_from_name ("X-SAMPA", &a));
  ck_assert_int_eq (a, TH_ALPHABET_SAMPA);
  ck_assert (!th_alphabet_from_name ("klingon", &a));
}
END_TEST

static Suite *
phoneme_suite (void)
{
  Suite *s = suite_create ("phoneme");
  TCase *tc = tcase_create ("general");
  tcase_add_test (tc, test_matrix_properties);
  tcase_add_test (tc, test_matrix_values);
  tcase_add_test (tc, test_visemes);
  tcase_add_test (tc, test_espeak);
  tcase_add_test (tc, test_ipa);
  tcase_add_test (tc, test_arpabet_sampa_polly);
  tcase_add_test (tc, test_unknown);
  tcase_add_test (tc, test_alphabet_names);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (phoneme_suite)
