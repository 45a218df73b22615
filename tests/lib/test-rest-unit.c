/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th_db_rest_unit: the closed, typical silence frame away from speech,
 * never a held-out unit, fallbacks without silence, random databases. */
#include <glib/gstdio.h>
#include <math.h>
#include <string.h>

#include "th-check.h"
#include "th-rest-unit.h"
#include "th-units.h"
#include "th-viterbi.h"

#define MW 8
#define MH 6

typedef struct {
  ThPhoneme phoneme;
  float opening, width, f0, f1;
} Frame;

/* Writes sequences of frames (N_SEQ of them, N frames each; the last one held
 * out when HELD_LAST) into a temporary file and opens it. */
static ThDb *
db_of (const Frame *const *seqs, const guint *n, guint n_seq, gboolean held_last)
{
  static const guint groups[] = { 2 };
  g_autoptr (ThDbWriter) writer = th_db_writer_new (25, 1, MW, MH, 1, groups);
  g_autofree char *path = NULL;
  guint8 rgb[MW * MH * 3];
  GError *error = NULL;
  ThDb *db;
  int fd;

  for (guint s = 0; s < n_seq; s++) {
    g_autofree char *name = g_strdup_printf ("seq%u", s);
    guint seq = th_db_writer_add_sequence (writer, name, held_last && s == n_seq - 1);
    for (guint f = 0; f < n[s]; f++) {
      const Frame *fr = &seqs[s][f];
      const float x[2] = { fr->f0, fr->f1 };
      const float geometry[TH_DB_N_GEOMETRY] = { fr->opening, fr->width, 0.f, 0.f };
      memset (rgb, (guint8) (s * 40 + f), sizeof (rgb));
      ck_assert_msg (th_db_writer_add_unit (writer, seq, f, fr->phoneme, x, geometry, rgb,
                                            &error), "%s", error ? error->message : "");
    }
  }
  fd = g_file_open_tmp ("rest-unit-XXXXXX.thdb", &path, &error);
  ck_assert_int_ge (fd, 0);
  g_close (fd, NULL);
  ck_assert_msg (th_db_writer_write (writer, path, &error), "%s", error ? error->message : "");
  db = th_db_open (path, &error);
  ck_assert_msg (db != NULL, "%s", error ? error->message : "");
  g_unlink (path);
  return db;
}

#define S(o, w, a, b) { TH_PH_SIL, o, w, a, b }
#define A(o, w) { TH_PH_AA, o, w, 3.f, 3.f }

/* A speaker of 20 frames: silence runs at both ends of a short word. */
static const Frame quiet_speaker[20] = {
  S (0.1f, 29, 1.2f, 1.1f), S (0.1f, 29, 1.2f, 1.1f),
  S (4.0f, 30, 2, 2), S (0.5f, 30, 1.0f, 1.0f), S (0.6f, 30, 2, 2), S (0.4f, 22, 5.f, 5.f),
  S (3.0f, 30, 2, 2), S (0.5f, 29, 1.2f, 1.1f), S (5.0f, 30, 2, 2), S (0.7f, 30, 2, 2),
  S (0.1f, 29, 1.2f, 1.1f), S (0.1f, 29, 1.2f, 1.1f),
  A (8, 35), A (9, 36), A (8, 35), A (7, 34),
  S (0.1f, 29, 1.2f, 1.1f), S (0.1f, 29, 1.2f, 1.1f), S (0.1f, 29, 1.2f, 1.1f),
  S (0.1f, 29, 1.2f, 1.1f),
};

/* quiet_speaker: only frames 2 .. 9 have two silence frames either
 * side. Of those the closed ones (opening <= lower quartile 0.5) are 3, 5, 7,
 * and 7 has the median width and features. The very closed silence frames next
 * to speech (0, 1, 10, 11, 16 .. 19) and the held-out sequence are never taken. */
START_TEST (test_choice)
{
  static Frame held[10];
  const Frame *seqs[2] = { quiet_speaker, held };
  const guint n[2] = { 20, 10 };
  ThDb *db;

  for (guint f = 0; f < 10; f++)
    held[f] = (Frame) S (0.f, 29, 1.2f, 1.1f);
  db = db_of (seqs, n, 2, TRUE);
  ck_assert_uint_eq (th_db_n_selectable_units (db), 20);
  ck_assert_uint_eq (th_db_rest_unit (db), 7);
  /* the same again */
  ck_assert_uint_eq (th_db_rest_unit (db), 7);
  th_db_unref (db);
}
END_TEST

/* The rest run: the longest run of quiet frames whose lips stay closed (at most
 * the median opening of the quiet frames, 0.1 here): frames 3 .. 7; played
 * forth and back. Without a run of TH_REST_RUN_MIN frames: the rest unit alone. */
START_TEST (test_rest_run)
{
  static const float open[10] = { 0.5f, 0.1f, 0.1f, 0.1f, 0.1f, 0.1f, 0.9f, 0.1f, 0.8f, 0.7f };
  static const guint order[10] = { 3, 4, 5, 6, 7, 6, 5, 4, 3, 4 };
  static Frame seq0[18];
  const Frame *seqs[1] = { seq0 };
  const guint n[1] = { 18 };
  guint first = 99, len;
  ThDb *db;

  for (guint f = 0; f < 14; f++)
    seq0[f] = (Frame) S (0.1f, 30, 1, 1);
  for (guint f = 0; f < 10; f++)
    seq0[2 + f].opening = open[f];
  for (guint f = 14; f < 18; f++)
    seq0[f] = (Frame) A (8, 35);
  db = db_of (seqs, n, 1, FALSE);
  len = th_db_rest_run (db, &first);
  ck_assert_uint_eq (first, 3);
  ck_assert_uint_eq (len, 5);
  for (guint k = 0; k < 10; k++)
    ck_assert_uint_eq (th_rest_run_unit (first, len, k), order[k]);
  ck_assert_uint_eq (th_rest_run_unit (first, len, 8 + 1000000 * 8ull), 3);
  ck_assert_uint_eq (th_rest_run_unit (7, 1, 12345), 7);
  th_db_unref (db);

  /* break the run: 3 frames are not enough */
  seq0[2 + 4].opening = 0.9f;
  db = db_of (seqs, n, 1, FALSE);
  len = th_db_rest_run (db, &first);
  ck_assert_uint_eq (len, 1);
  ck_assert_uint_eq (first, th_db_rest_unit (db));
  th_db_unref (db);
}
END_TEST

/* The mouths at rest (th_db_mouth_flags) of quiet_speaker: quiet frames
 * 2 .. 9 closed at most their median opening 0.65 (3, 4, 5, 7) and of a typical
 * width (30, within 2 x max (MAD 0, 5% of 30) = 3: not 5's 22). A long silence
 * searched on the database's table shows only those, although the recorded run
 * 2 .. 9 (open frames 2, 6, 8 among them) would cost no skip at all. */
START_TEST (test_rest_units)
{
  static const guint8 want[20] = { [3] = 1, [4] = 1, [7] = 1 };
  const Frame *seqs[1] = { quiet_speaker };
  const guint n[1] = { 20 };
  guint8 rest[20], targets[30];
  ThCostParams params;
  ThDb *db = db_of (seqs, n, 1, FALSE);
  g_autoptr (ThUnitTable) table = NULL;
  g_autoptr (ThPath) path = NULL;
  GError *error = NULL;

  th_db_mouth_flags (db, rest);
  for (guint u = 0; u < 20; u++)
    ck_assert_msg ((rest[u] & TH_UNIT_AT_REST) == want[u], "unit %u: flags %u", u, rest[u]);
  table = th_db_unit_table (db);
  ck_assert_ptr_nonnull (th_unit_table_mouth_flags (table));
  memset (targets, TH_PH_SIL, sizeof targets);
  th_cost_params_init (&params);
  th_cost_params_resolve (&params, table);
  for (guint r = 0; r < 2; r++) {
    guint k = r == 0 ? 0 : 2; /* unpruned; pruned to 2 (non-rest continuations dropped) */
    g_clear_pointer (&path, th_path_free);
    path = th_viterbi_search (table, &params, targets, 30, k, &error);
    ck_assert_msg (path != NULL, "%s", error ? error->message : "");
    for (guint i = 0; i < 30; i++)
      ck_assert_msg (want[path->units[i]], "K %u frame %u: unit %u is not at rest", k, i,
                     path->units[i]);
  }
  th_db_unref (db);
}
END_TEST

/* A /b/ shows closed lips: of the recorded /b/ frames (openings 6, 0.2, 5, 0.3)
 * the closed ones (at most the 5th percentile plus a fifth of the range to the
 * 95th: 0.1 + 0.2 x (9 - 0.1) = 1.88 here) are what the search takes, although the
 * open ones continue the recorded run before them. */
START_TEST (test_closed_bilabials)
{
  static Frame seq0[24];
  static const guint8 want_closed[24] = { [13] = 1, [15] = 1 };
  const Frame *seqs[1] = { seq0 };
  const guint n[1] = { 24 };
  guint8 flags[24], targets[8];
  ThCostParams params;
  ThDb *db;
  g_autoptr (ThUnitTable) table = NULL;
  g_autoptr (ThPath) path = NULL;
  GError *error = NULL;

  for (guint f = 0; f < 24; f++)
    seq0[f] = (Frame) S (0.1f, 30, 1, 1);
  for (guint f = 6; f < 12; f++)
    seq0[f] = (Frame) A (9, 36);
  {
    static const float open[4] = { 6.f, 0.2f, 5.f, 0.3f };
    for (guint f = 12; f < 16; f++)
      seq0[f] = (Frame) { TH_PH_B, open[f - 12], 30, 2.f, 2.f };
  }
  db = db_of (seqs, n, 1, FALSE);
  th_db_mouth_flags (db, flags);
  for (guint u = 6; u < 16; u++)
    ck_assert_msg (!!(flags[u] & TH_UNIT_CLOSED) == want_closed[u], "unit %u: flags %u", u,
                   flags[u]);
  table = th_db_unit_table (db);
  th_cost_params_init (&params);
  th_cost_params_resolve (&params, table);
  /* AA AA AA B B B AA AA */
  memset (targets, TH_PH_AA, sizeof targets);
  memset (targets + 3, TH_PH_B, 3);
  path = th_viterbi_search (table, &params, targets, 8, 0, &error);
  ck_assert_msg (path != NULL, "%s", error ? error->message : "");
  for (guint i = 3; i < 6; i++)
    ck_assert_msg (want_closed[path->units[i]], "frame %u: unit %u is not closed", i,
                   path->units[i]);
  th_db_unref (db);
}
END_TEST

/* No frame has silence on both sides: all silence frames compete. */
START_TEST (test_no_quiet_silence)
{
  static const Frame seq0[8] = {
    S (2.0f, 30, 1, 1), A (8, 35), S (0.3f, 28, 1, 1), A (8, 35),
    S (0.2f, 29, 1, 1), A (8, 35), S (3.0f, 31, 1, 1), A (8, 35),
  };
  const Frame *seqs[1] = { seq0 };
  const guint n[1] = { 8 };
  ThDb *db = db_of (seqs, n, 1, FALSE);

  /* closed: opening <= the lower quartile of 0.2, 0.3, 2, 3: unit 4 */
  ck_assert_uint_eq (th_db_rest_unit (db), 4);
  th_db_unref (db);
}
END_TEST

/* No silence at all: the most closed, typical unit of all. */
START_TEST (test_no_silence)
{
  static const Frame seq0[5] = { A (8, 35), A (1, 30), A (9, 36), A (7, 34), A (6, 33) };
  const Frame *seqs[1] = { seq0 };
  const guint n[1] = { 5 };
  ThDb *db = db_of (seqs, n, 1, FALSE);

  /* closed: openings 1 and 6 (units 1, 4), as typical as each other: the first */
  ck_assert_uint_eq (th_db_rest_unit (db), 1);
  th_db_unref (db);
}
END_TEST

/* Random databases: a silence unit, more closed than most silence, selectable,
 * the same for the same seed. */
START_TEST (test_random)
{
  for (guint32 seed = 1; seed <= 3; seed++) {
    ThDbRandomOptions options;
    g_autoptr (ThDbWriter) writer = NULL;
    g_autofree char *path = NULL;
    g_autofree float *open = NULL;
    GError *error = NULL;
    ThDb *db, *again;
    ThDbUnit unit;
    float geometry[TH_DB_N_GEOMETRY], rest_opening;
    guint rest, n_sil = 0, n_below = 0;
    int fd = g_file_open_tmp ("rest-unit-XXXXXX.thdb", &path, &error);

    ck_assert_int_ge (fd, 0);
    g_close (fd, NULL);
    th_db_random_options_init (&options, 400, seed);
    writer = th_db_writer_new_random (&options);
    ck_assert (th_db_writer_write (writer, path, &error));
    db = th_db_open (path, &error);
    again = th_db_open (path, &error);
    ck_assert (db && again);
    rest = th_db_rest_unit (db);
    ck_assert_uint_eq (rest, th_db_rest_unit (again));
    ck_assert_uint_lt (rest, th_db_n_selectable_units (db));
    th_db_get_unit (db, rest, &unit);
    ck_assert_int_eq (unit.phoneme, TH_PH_SIL);
    th_db_unit_geometry (db, rest, geometry);
    rest_opening = geometry[TH_DB_GEOMETRY_OPENING];
    for (guint u = 0; u < th_db_n_selectable_units (db); u++) {
      th_db_get_unit (db, u, &unit);
      if (unit.phoneme != TH_PH_SIL)
        continue;
      th_db_unit_geometry (db, u, geometry);
      n_sil++;
      n_below += geometry[TH_DB_GEOMETRY_OPENING] < rest_opening;
    }
    /* in the lower quartile of the silence units' opening */
    ck_assert_msg (n_sil > 10 && n_below * 4 <= n_sil, "seed %u: %u of %u silence units closer",
                   seed, n_below, n_sil);
    th_db_unref (db);
    th_db_unref (again);
    g_unlink (path);
  }
}
END_TEST

static Suite *
rest_unit_suite (void)
{
  Suite *s = suite_create ("rest-unit");
  TCase *tc = tcase_create ("general");

  tcase_add_test (tc, test_choice);
  tcase_add_test (tc, test_rest_run);
  tcase_add_test (tc, test_rest_units);
  tcase_add_test (tc, test_closed_bilabials);
  tcase_add_test (tc, test_no_quiet_silence);
  tcase_add_test (tc, test_no_silence);
  tcase_add_test (tc, test_random);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (rest_unit_suite)
