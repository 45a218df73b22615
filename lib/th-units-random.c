/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-units-random.c: random speech-like unit tables. */
#include "th-units-random.h"
#include "th-trajectory.h"

static const guint random_groups[] = { 16, 4, 4 };
#define RANDOM_DIM 24

/* A toy "language": after each phoneme one of five fixed successors (vowels and
 * consonants mostly alternate), with pauses now and then. Tables and targets
 * share it, so that targets find recorded contexts as real sentences do. */
#define SUCCESSORS 5
typedef struct {
  guint8 next[TH_N_PHONEMES][SUCCESSORS];
} Language;

static const Language *
language_get (void)
{
  static Language *language;

  if (g_once_init_enter (&language)) {
    Language *l = g_new (Language, 1);
    GRand *rand = g_rand_new_with_seed (20061);
    for (int p = 0; p < TH_N_PHONEMES; p++) {
      for (int i = 0; i < SUCCESSORS; i++) {
        ThPhoneme q;
        gboolean want_vowel = p == TH_PH_SIL || !th_phoneme_is_vowel (p) ? i < 4 : i >= 4;
        do
          q = g_rand_int_range (rand, 1, TH_N_PHONEMES);
        while (th_phoneme_is_vowel (q) != want_vowel);
        l->next[p][i] = q;
      }
    }
    g_rand_free (rand);
    g_once_init_leave (&language, l);
  }
  return language;
}

static ThPhoneme
random_phoneme (GRand *rand, ThPhoneme prev)
{
  if (prev != TH_PH_SIL && g_rand_int_range (rand, 0, 8) == 0)
    return TH_PH_SIL;
  return language_get ()->next[prev][g_rand_int_range (rand, 0, SUCCESSORS)];
}

/* The predictor over two "geometry" and three "texture" dimensions, as a speaker
 * database has it (opening, width, leading texture parameters). */
static void
attach_trajectory (ThUnitTable *table)
{
  static const guint dims[] = { 16, 17, 0, 1, 2 };
  const guint np = G_N_ELEMENTS (dims), n = th_unit_table_size (table);
  g_autofree float *params = g_new (float, (gsize) n * np);
  g_autoptr (ThTrajectory) traj = NULL;

  for (guint u = 0; u < n; u++)
    for (guint k = 0; k < np; k++)
      params[(gsize) u * np + k] = th_unit_table_features (table, u)[dims[k]];
  traj = th_trajectory_new (table, np, params, NULL);
  th_unit_table_set_trajectory (table, traj);
}

ThUnitTable *
th_unit_table_new_random (guint n_units, guint32 seed)
{
  ThUnitTable *table = th_unit_table_new (G_N_ELEMENTS (random_groups), random_groups);
  GRand *rand = g_rand_new_with_seed (seed);
  float viseme_mean[TH_N_VISEMES][RANDOM_DIM], drift[RANDOM_DIM], x[RANDOM_DIM];
  guint32 sequence = 0, frame = 0, seq_len = 0;
  guint run = 0;
  ThPhoneme ph = TH_PH_SIL;

  for (int v = 0; v < TH_N_VISEMES; v++)
    for (int d = 0; d < RANDOM_DIM; d++)
      viseme_mean[v][d] = g_rand_double_range (rand, -1.0, 1.0);
  for (guint u = 0; u < n_units; u++) {
    if (frame == seq_len) {
      sequence += u > 0;
      frame = 0;
      seq_len = g_rand_int_range (rand, 50, 101);
      for (int d = 0; d < RANDOM_DIM; d++)
        drift[d] = 0.f;
      ph = TH_PH_SIL;
      run = 3;
    }
    if (run == 0) {
      ph = random_phoneme (rand, ph);
      run = g_rand_int_range (rand, 2, 7);
    }
    run--;
    for (int d = 0; d < RANDOM_DIM; d++) {
      drift[d] = 0.9f * drift[d] + (float) g_rand_double_range (rand, -0.05, 0.05);
      x[d] = viseme_mean[th_phoneme_viseme (ph)][d] + drift[d]
             + (float) g_rand_double_range (rand, -0.1, 0.1);
    }
    th_unit_table_add (table, sequence, frame++, ph, x, NULL);
  }
  g_rand_free (rand);
  if (!th_unit_table_finish (table, NULL)) {
    th_unit_table_unref (table);
    return NULL;
  }
  attach_trajectory (table);
  return table;
}

guint8 *
th_random_targets (guint n_frames, guint32 seed)
{
  GRand *rand = g_rand_new_with_seed (seed ^ 0x9e3779b9u);
  guint8 *targets = g_new (guint8, MAX (n_frames, 1));
  guint run = 0;
  ThPhoneme ph = TH_PH_SIL;

  for (guint i = 0; i < n_frames; i++) {
    if (run == 0) {
      ph = random_phoneme (rand, ph);
      run = g_rand_int_range (rand, 2, 7);
    }
    run--;
    targets[i] = ph;
  }
  g_rand_free (rand);
  return targets;
}
