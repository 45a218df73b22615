/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-db: the speaker database file round trip, the unit table it gives,
 * stored weights, held-out sequences, and damaged files (flipped bytes, truncation,
 * forged counts and offsets) that must give errors, never crashes. */
#include <glib/gstdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "th-check.h"
#include "th-db.h"
#include "th-db-format.h"
#include "th-db-image.h"
#include "th-units-open.h"
#include "th-units-random.h"

#define MW 32
#define MH 24
#define BW 40
#define BH 30
#define N_BG 3
#define N_SEQ 3
#define PER_SEQ 17 /* 51 units */

static const guint groups[] = { 5, 4, 2 };
#define DIM 11

/* What the test writer was given, in the order it was given. */
typedef struct {
  const char *name;
  gboolean held_out;
  guint32 frame[PER_SEQ];
  ThPhoneme phoneme[PER_SEQ];
  float x[PER_SEQ][DIM];
  float geometry[PER_SEQ][TH_DB_N_GEOMETRY];
  guint8 rgb[PER_SEQ][MW * MH * 3];
} InSeq;

typedef struct {
  InSeq seq[N_SEQ];
  guint8 bg[N_BG][BW * BH * 3];
  float placement[N_BG][6];
  float k[G_N_ELEMENTS (groups)];
} Input;

/* the held-out sequence in the middle: the file stores it last */
static const char *const seq_names[N_SEQ] = { "bbaf2n", "val01", "lgaz5a" };
static const guint file_order[N_SEQ] = { 0, 2, 1 }; /* file sequence -> input sequence */

static Input *
make_input (guint32 seed)
{
  Input *in = g_new0 (Input, 1);
  GRand *rand = g_rand_new_with_seed (seed);

  for (guint s = 0; s < N_SEQ; s++) {
    InSeq *seq = &in->seq[s];
    guint32 frame = g_rand_int_range (rand, 0, 3);
    seq->name = seq_names[s];
    seq->held_out = s == 1;
    for (guint u = 0; u < PER_SEQ; u++) {
      seq->frame[u] = frame;
      frame += g_rand_int_range (rand, 1, 3); /* gaps allowed */
      seq->phoneme[u] = g_rand_int_range (rand, 0, TH_N_PHONEMES);
      for (guint d = 0; d < DIM; d++)
        seq->x[u][d] = (float) g_rand_double_range (rand, -3, 3);
      for (guint g = 0; g < TH_DB_N_GEOMETRY; g++)
        seq->geometry[u][g] = (float) g_rand_double_range (rand, 0, 100);
      for (guint i = 0; i < sizeof seq->rgb[u]; i++) /* smooth pattern + noise */
        seq->rgb[u][i] = (guint8) (i * 7 / 5 + u * 3 + g_rand_int_range (rand, 0, 4));
    }
  }
  for (guint b = 0; b < N_BG; b++) {
    for (guint i = 0; i < sizeof in->bg[b]; i++)
      in->bg[b][i] = (guint8) (i / 3 + b + g_rand_int_range (rand, 0, 2));
    for (guint j = 0; j < 6; j++)
      in->placement[b][j] = (float) g_rand_double_range (rand, -10, 10);
  }
  for (guint g = 0; g < G_N_ELEMENTS (groups); g++)
    in->k[g] = 0.25f * (g + 1);
  g_rand_free (rand);
  return in;
}

static ThDbWriter *
make_writer (const Input *in, gboolean with_k)
{
  ThDbWriter *w = th_db_writer_new (25, 1, MW, MH, G_N_ELEMENTS (groups), groups);
  guint idx[N_SEQ];

  for (guint s = 0; s < N_SEQ; s++)
    idx[s] = th_db_writer_add_sequence (w, in->seq[s].name, in->seq[s].held_out);
  /* interleaved across sequences, as two analysis threads would */
  for (guint u = 0; u < PER_SEQ; u++)
    for (guint s = 0; s < N_SEQ; s++) {
      const InSeq *seq = &in->seq[s];
      g_autoptr (GError) error = NULL;
      ck_assert_msg (th_db_writer_add_unit (w, idx[s], seq->frame[u], seq->phoneme[u], seq->x[u],
                                            seq->geometry[u], seq->rgb[u], &error),
                     "%s", error ? error->message : "");
    }
  for (guint b = 0; b < N_BG; b++)
    ck_assert (th_db_writer_add_background_frame (w, BW, BH, in->bg[b], in->placement[b], NULL));
  th_db_writer_set_sequence_frames (w, idx[2], 1000); /* recorded frames beyond the units */
  if (with_k)
    th_db_writer_set_feature_weights (w, in->k);
  return w;
}

static char *dir;

static void
cleanup_tmp (void)
{
  GDir *d;
  const char *name;
  if (dir == NULL || (d = g_dir_open (dir, 0, NULL)) == NULL)
    return;
  while ((name = g_dir_read_name (d)) != NULL) {
    g_autofree char *path = g_build_filename (dir, name, NULL);
    g_unlink (path);
  }
  g_dir_close (d);
  g_rmdir (dir);
  g_clear_pointer (&dir, g_free);
}

static char *
tmp_path (const char *name)
{
  if (dir == NULL)
    dir = g_dir_make_tmp ("test-db-XXXXXX", NULL);
  ck_assert (dir != NULL);
  return g_build_filename (dir, name, NULL);
}

static char *
write_db (const Input *in, const char *name, gboolean with_k)
{
  g_autoptr (ThDbWriter) w = make_writer (in, with_k);
  g_autoptr (GError) error = NULL;
  char *path = tmp_path (name);
  ck_assert_msg (th_db_writer_write (w, path, &error), "%s", error ? error->message : "");
  return path;
}

static GBytes *
read_file (const char *path)
{
  char *data;
  gsize len;
  ck_assert (g_file_get_contents (path, &data, &len, NULL));
  return g_bytes_new_take (data, len);
}

START_TEST (test_round_trip)
{
  g_autofree Input *in = make_input (1);
  g_autofree char *path = write_db (in, "round.thdb", TRUE);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = th_db_open (path, &error);
  guint8 rgb[MW * MH * 3], bg[BW * BH * 3];
  float x[DIM], geometry[TH_DB_N_GEOMETRY], placement[6], k[3];
  guint n, d, w, h, unit = 0;

  ck_assert_msg (db != NULL, "%s", error ? error->message : "");
  ck_assert_msg (th_db_verify (db, &error), "%s", error ? error->message : "");
  ck_assert_uint_eq (th_db_version (db), 1);
  th_db_fps (db, &n, &d);
  ck_assert_uint_eq (n, 25);
  ck_assert_uint_eq (d, 1);
  th_db_mouth_size (db, &w, &h);
  ck_assert_uint_eq (w, MW);
  ck_assert_uint_eq (h, MH);
  ck_assert_uint_eq (th_db_n_units (db), N_SEQ * PER_SEQ);
  ck_assert_uint_eq (th_db_n_selectable_units (db), 2 * PER_SEQ);
  ck_assert_uint_eq (th_db_dim (db), DIM);
  ck_assert_uint_eq (th_db_n_groups (db), 3);
  for (guint g = 0; g < 3; g++)
    ck_assert_uint_eq (th_db_group_size (db, g), groups[g]);
  ck_assert_uint_eq (th_db_n_file_phonemes (db), TH_N_PHONEMES);
  ck_assert_str_eq (th_db_file_phoneme_name (db, TH_PH_AA), "AA");
  ck_assert_uint_eq (th_db_n_sequences (db), N_SEQ);
  ck_assert_uint_eq (th_db_n_tracks (db), TH_DB_N_GEOMETRY);
  ck_assert_str_eq (th_db_track_name (db, 0), "opening");
  ck_assert_int_eq (th_db_find_track (db, "teeth-area"), 3);
  ck_assert_int_eq (th_db_find_track (db, "nope"), -1);
  {
    g_autoptr (GBytes) file = read_file (path);
    ck_assert_uint_eq (th_db_file_size (db), g_bytes_get_size (file));
  }

  for (guint s = 0; s < N_SEQ; s++) {
    const InSeq *seq = &in->seq[file_order[s]];
    guint first, count;
    ck_assert_str_eq (th_db_sequence_name (db, s), seq->name);
    ck_assert_int_eq (th_db_sequence_held_out (db, s), seq->held_out);
    ck_assert_uint_eq (th_db_sequence_n_frames (db, s),
                       file_order[s] == 2 ? 1000 : seq->frame[PER_SEQ - 1] + 1);
    th_db_sequence_units (db, s, &first, &count);
    ck_assert_uint_eq (first, unit);
    ck_assert_uint_eq (count, PER_SEQ);
    for (guint u = 0; u < PER_SEQ; u++, unit++) {
      ThDbUnit du;
      th_db_get_unit (db, unit, &du);
      ck_assert_uint_eq (du.sequence, s);
      ck_assert_uint_eq (du.frame, seq->frame[u]);
      ck_assert_int_eq (du.phoneme, seq->phoneme[u]);
      ck_assert_int_eq (du.viseme, th_phoneme_viseme (seq->phoneme[u]));
      th_db_unit_features (db, unit, x);
      ck_assert_mem_eq (x, seq->x[u], sizeof x);
      th_db_unit_geometry (db, unit, geometry);
      ck_assert_mem_eq (geometry, seq->geometry[u], sizeof geometry);
      ck_assert_float_eq (th_db_track_value (db, 1, unit), seq->geometry[u][1]);
      ck_assert_msg (th_db_mouth_image (db, unit, rgb, &error), "%s", error ? error->message : "");
      ck_assert_mem_eq (rgb, seq->rgb[u], sizeof rgb);
      ck_assert_uint_gt (th_db_mouth_image_size (db, unit), 0);
    }
  }
  ck_assert_uint_eq (th_db_n_background_frames (db), N_BG);
  th_db_background_size (db, &w, &h);
  ck_assert_uint_eq (w, BW);
  ck_assert_uint_eq (h, BH);
  for (guint b = 0; b < N_BG; b++) {
    ck_assert (th_db_background_frame (db, b, bg, placement, &error));
    ck_assert_mem_eq (bg, in->bg[b], sizeof bg);
    ck_assert_mem_eq (placement, in->placement[b], sizeof placement);
  }
  th_db_feature_weights (db, k);
  ck_assert_mem_eq (k, in->k, sizeof k);
}
END_TEST

/* The table th_db_unit_table gives equals one built from the writer's input. */
START_TEST (test_unit_table)
{
  g_autofree Input *in = make_input (2);
  g_autofree char *path = write_db (in, "table.thdb", TRUE);
  g_autoptr (ThDb) db = th_db_open (path, NULL);
  g_autoptr (ThUnitTable) t = NULL, t2 = NULL, ref = th_unit_table_new (3, groups);
  guint file_seq = 0;

  ck_assert (db != NULL);
  for (guint s = 0; s < N_SEQ; s++) {
    const InSeq *seq = &in->seq[file_order[s]];
    if (seq->held_out)
      continue;
    for (guint u = 0; u < PER_SEQ; u++)
      ck_assert (th_unit_table_add (ref, file_seq, seq->frame[u], seq->phoneme[u], seq->x[u], NULL));
    file_seq++;
  }
  ck_assert (th_unit_table_finish (ref, NULL));
  t = th_db_unit_table (db);
  t2 = th_db_unit_table (db);
  ck_assert_ptr_eq (t, t2); /* built once */
  ck_assert_uint_eq (th_unit_table_size (t), th_unit_table_size (ref));
  ck_assert_uint_eq (th_unit_table_dim (t), DIM);
  ck_assert_uint_eq (th_unit_table_n_groups (t), 3);
  for (guint g = 0; g < 3; g++) {
    ck_assert_uint_eq (th_unit_table_group_offset (t, g), th_unit_table_group_offset (ref, g));
    ck_assert_uint_eq (th_unit_table_group_size (t, g), groups[g]);
  }
  for (guint u = 0; u < th_unit_table_size (ref); u++) {
    ck_assert_mem_eq (th_unit_table_unit (t, u), th_unit_table_unit (ref, u), sizeof (ThUnit));
    ck_assert_mem_eq (th_unit_table_features (t, u), th_unit_table_features (ref, u), DIM * sizeof (float));
    ck_assert_int_eq (th_unit_table_successor (t, u), th_unit_table_successor (ref, u));
  }
  for (guint v = 0; v < TH_N_VISEMES; v++) {
    guint n1, n2;
    const guint32 *a = th_unit_table_viseme_units (t, v, &n1), *b = th_unit_table_viseme_units (ref, v, &n2);
    ck_assert_uint_eq (n1, n2);
    if (n1 > 0)
      ck_assert_mem_eq (a, b, n1 * sizeof (guint32));
  }
}
END_TEST

START_TEST (test_weights)
{
  g_autofree Input *in = make_input (3);
  g_autofree char *path = write_db (in, "weights.thdb", FALSE);
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = th_db_open (path, NULL), db2 = NULL, db3 = NULL;
  g_autoptr (ThUnitTable) t = NULL;
  ThCostParams p, q, bad;
  float k[3], kd[3];

  ck_assert (db != NULL);
  /* no k given: the discrimination weights of the selectable units */
  t = th_db_unit_table (db);
  th_unit_table_discrimination_weights (t, kd);
  th_db_feature_weights (db, k);
  ck_assert_mem_eq (k, kd, sizeof k);
  /* no trained weights: defaults with the database's k */
  ck_assert (!th_db_get_weights (db, &p));
  ck_assert_uint_eq (p.n, TH_COST_DEFAULT_N);
  ck_assert_uint_eq (p.n_groups, 3);
  ck_assert_mem_eq (p.k, kd, sizeof kd);

  th_cost_params_init (&q);
  q.n = 3;
  q.beta1 = -0.7f;
  q.wtc = 4.5f;
  q.p = 9;
  q.n_groups = 3;
  q.k[0] = 1.f, q.k[1] = 2.f, q.k[2] = 0.5f;
  ck_assert_msg (th_db_store_weights (path, &q, &error), "%s", error ? error->message : "");
  db2 = th_db_open (path, &error);
  ck_assert_msg (db2 != NULL, "%s", error ? error->message : "");
  ck_assert (th_db_verify (db2, NULL));
  ck_assert (th_db_get_weights (db2, &p));
  ck_assert_mem_eq (&p, &q, sizeof p);
  /* the old mapping stays valid and unchanged */
  ck_assert (!th_db_get_weights (db, &p));
  ck_assert (th_db_verify (db, NULL));

  /* update again, with n_groups 0 (k derived from the table at search time) */
  q.n_groups = 0;
  memset (q.k, 0, sizeof q.k);
  q.wccg = 2.f;
  ck_assert (th_db_store_weights (path, &q, NULL));
  db3 = th_db_open (path, NULL);
  ck_assert (db3 != NULL && th_db_get_weights (db3, &p));
  ck_assert_mem_eq (&p, &q, sizeof p);

  /* invalid weights are refused and the file stays */
  bad = q;
  bad.p = 1000;
  ck_assert (!th_db_store_weights (path, &bad, &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  bad = q;
  bad.n_groups = 2;
  ck_assert (!th_db_store_weights (path, &bad, &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  g_clear_pointer (&db3, th_db_unref);
  db3 = th_db_open (path, NULL);
  ck_assert (db3 != NULL && th_db_get_weights (db3, &p));
  ck_assert_mem_eq (&p, &q, sizeof p);

  /* weights given to the writer */
  {
    g_autoptr (ThDbWriter) w = make_writer (in, TRUE);
    g_autofree char *path2 = tmp_path ("weights2.thdb");
    g_autoptr (ThDb) db4 = NULL;
    th_db_writer_set_weights (w, &q);
    ck_assert (th_db_writer_write (w, path2, NULL));
    db4 = th_db_open (path2, NULL);
    ck_assert (db4 != NULL && th_db_get_weights (db4, &p));
    ck_assert_mem_eq (&p, &q, sizeof p);
    th_db_writer_set_weights (w, &bad);
    ck_assert (!th_db_writer_write (w, path2, &error));
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  }
}
END_TEST

START_TEST (test_held_out)
{
  g_autofree Input *in = make_input (4);
  g_autofree char *path = write_db (in, "held.thdb", TRUE);
  g_autoptr (ThDb) db = th_db_open (path, NULL);
  g_autoptr (ThUnitTable) t = NULL;
  gint s;
  guint first, n;

  ck_assert (db != NULL);
  s = th_db_find_sequence (db, "val01");
  ck_assert_int_eq (s, 2); /* stored last */
  ck_assert (th_db_sequence_held_out (db, s));
  ck_assert (!th_db_sequence_held_out (db, th_db_find_sequence (db, "bbaf2n")));
  ck_assert (!th_db_sequence_held_out (db, th_db_find_sequence (db, "lgaz5a")));
  ck_assert_int_eq (th_db_find_sequence (db, "nope"), -1);
  th_db_sequence_units (db, s, &first, &n);
  ck_assert_uint_eq (first, th_db_n_selectable_units (db));
  ck_assert_uint_eq (first + n, th_db_n_units (db));
  t = th_db_unit_table (db);
  ck_assert_uint_eq (th_unit_table_size (t), th_db_n_selectable_units (db));
  for (guint u = 0; u < th_unit_table_size (t); u++)
    ck_assert_uint_ne (th_unit_table_unit (t, u)->sequence, (guint) s);

  /* only held-out sequences: nothing to write */
  {
    g_autoptr (ThDbWriter) w = th_db_writer_new (25, 1, MW, MH, 3, groups);
    g_autoptr (GError) error = NULL;
    g_autofree char *p2 = tmp_path ("none.thdb");
    guint q = th_db_writer_add_sequence (w, "x", TRUE);
    ck_assert (th_db_writer_add_unit (w, q, 0, TH_PH_AA, in->seq[0].x[0], in->seq[0].geometry[0],
                                      in->seq[0].rgb[0], NULL));
    ck_assert (!th_db_writer_write (w, p2, &error));
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
    ck_assert (!g_file_test (p2, G_FILE_TEST_EXISTS));
  }
}
END_TEST

START_TEST (test_writer_errors)
{
  g_autofree Input *in = make_input (5);
  g_autoptr (ThDbWriter) w = th_db_writer_new (25, 1, MW, MH, 3, groups);
  g_autoptr (GError) error = NULL;
  const InSeq *s = &in->seq[0];
  float nan_x[DIM];
  guint q = th_db_writer_add_sequence (w, "a", FALSE);

  ck_assert (th_db_writer_add_unit (w, q, 5, TH_PH_AA, s->x[0], s->geometry[0], s->rgb[0], NULL));
  ck_assert (!th_db_writer_add_unit (w, q, 5, TH_PH_AA, s->x[0], s->geometry[0], s->rgb[0], &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  ck_assert (!th_db_writer_add_unit (w, q + 1, 6, TH_PH_AA, s->x[0], s->geometry[0], s->rgb[0], &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  memcpy (nan_x, s->x[0], sizeof nan_x);
  nan_x[3] = NAN;
  ck_assert (!th_db_writer_add_unit (w, q, 7, TH_PH_AA, nan_x, s->geometry[0], s->rgb[0], &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  ck_assert (!th_db_writer_add_unit (w, q, 7, TH_N_PHONEMES, s->x[0], s->geometry[0], s->rgb[0], &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  ck_assert (th_db_writer_add_background_frame (w, BW, BH, in->bg[0], in->placement[0], NULL));
  ck_assert (!th_db_writer_add_background_frame (w, BW + 1, BH, in->bg[0], in->placement[0], &error));
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_INVALID);
  g_clear_error (&error);
  ck_assert_uint_eq (th_db_writer_n_units (w), 1);
  {
    g_autofree char *path = tmp_path ("no/such/dir.thdb");
    ck_assert (!th_db_writer_write (w, path, &error));
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_IO);
  }
}
END_TEST

typedef struct {
  ThDbWriter *w;
  const Input *in;
  guint seq_in, seq_w;
} ThreadJob;

static gpointer
add_thread (gpointer data)
{
  ThreadJob *job = data;
  const InSeq *seq = &job->in->seq[job->seq_in];
  for (guint u = 0; u < PER_SEQ; u++)
    if (!th_db_writer_add_unit (job->w, job->seq_w, seq->frame[u], seq->phoneme[u], seq->x[u],
                                seq->geometry[u], seq->rgb[u], NULL))
      return GINT_TO_POINTER (1);
  return NULL;
}

/* two threads adding the units of their own sequences at once */
START_TEST (test_threads)
{
  g_autofree Input *in = make_input (6);
  g_autoptr (ThDbWriter) w = th_db_writer_new (25, 1, MW, MH, 3, groups);
  g_autofree char *path = tmp_path ("threads.thdb");
  g_autoptr (ThDb) db = NULL;
  ThreadJob jobs[2];
  GThread *threads[2];
  guint8 rgb[MW * MH * 3];

  for (guint i = 0; i < 2; i++) {
    jobs[i] = (ThreadJob) { w, in, i * 2, th_db_writer_add_sequence (w, in->seq[i * 2].name, FALSE) };
    threads[i] = g_thread_new ("add", add_thread, &jobs[i]);
  }
  for (guint i = 0; i < 2; i++)
    ck_assert_ptr_null (g_thread_join (threads[i]));
  ck_assert (th_db_writer_write (w, path, NULL));
  db = th_db_open (path, NULL);
  ck_assert (db != NULL && th_db_verify (db, NULL));
  ck_assert_uint_eq (th_db_n_units (db), 2 * PER_SEQ);
  ck_assert (th_db_mouth_image (db, PER_SEQ + 4, rgb, NULL));
  ck_assert_mem_eq (rgb, in->seq[2].rgb[4], sizeof rgb);
}
END_TEST

/* Recomputes every checksum of a (forged) file in BUF. */
static void
refresh_checksums (guint8 *buf)
{
  guint n = th_db_get_u32 (buf + TH_DB_H_N_SECTIONS);
  for (guint i = 0; i < n; i++) {
    guint8 *e = buf + TH_DB_HEADER_SIZE + i * TH_DB_SECTION_ENTRY_SIZE;
    th_db_put_u32 (e + TH_DB_S_CRC, th_db_crc32 (0, buf + th_db_get_u64 (e + TH_DB_S_OFFSET),
                                                 th_db_get_u64 (e + TH_DB_S_SIZE)));
  }
  th_db_put_u32 (buf + TH_DB_H_TABLE_CRC,
                 th_db_crc32 (0, buf + TH_DB_HEADER_SIZE, n * TH_DB_SECTION_ENTRY_SIZE));
  th_db_put_u32 (buf + TH_DB_H_HEADER_CRC, th_db_crc32 (0, buf, TH_DB_H_HEADER_CRC));
}

static guint8 *
section (guint8 *buf, ThDbSectionType type, guint64 *size)
{
  guint n = th_db_get_u32 (buf + TH_DB_H_N_SECTIONS);
  for (guint i = 0; i < n; i++) {
    guint8 *e = buf + TH_DB_HEADER_SIZE + i * TH_DB_SECTION_ENTRY_SIZE;
    if (th_db_get_u32 (e + TH_DB_S_TYPE) == type) {
      if (size)
        *size = th_db_get_u64 (e + TH_DB_S_SIZE);
      return buf + th_db_get_u64 (e + TH_DB_S_OFFSET);
    }
  }
  ck_abort_msg ("no section %d", type);
  return NULL;
}

static guint8 *
section_entry (guint8 *buf, ThDbSectionType type)
{
  guint n = th_db_get_u32 (buf + TH_DB_H_N_SECTIONS);
  for (guint i = 0; i < n; i++) {
    guint8 *e = buf + TH_DB_HEADER_SIZE + i * TH_DB_SECTION_ENTRY_SIZE;
    if (th_db_get_u32 (e + TH_DB_S_TYPE) == type)
      return e;
  }
  return NULL;
}

/* Opens a copy of BUF[0..LEN) (an exact-size heap block, so that ASan sees any
 * read past it); the error of open, or else of verify, or NULL. */
static GError *
open_error (const guint8 *buf, gsize len)
{
  g_autoptr (GBytes) bytes = g_bytes_new (buf, len);
  g_autoptr (ThDb) db = NULL;
  GError *error = NULL;

  db = th_db_open_bytes (bytes, &error);
  if (db != NULL) {
    /* whatever opens must read back without harm */
    g_autoptr (ThUnitTable) t = th_db_unit_table (db);
    float geometry[TH_DB_N_GEOMETRY];
    ck_assert_uint_eq (th_unit_table_size (t), th_db_n_selectable_units (db));
    th_db_unit_geometry (db, th_db_n_units (db) - 1, geometry);
    th_db_verify (db, &error);
  }
  return error;
}

/* 1000 single-byte flips at seeded random places: every one is detected. */
START_TEST (test_flips)
{
  g_autofree Input *in = make_input (7);
  g_autofree char *path = write_db (in, "flip.thdb", TRUE);
  g_autoptr (GBytes) bytes = read_file (path);
  gsize len = g_bytes_get_size (bytes);
  g_autofree guint8 *buf = g_memdup2 (g_bytes_get_data (bytes, NULL), len);
  g_autofree char *bad_path = tmp_path ("flipped.thdb");
  GRand *rand = g_rand_new_with_seed (1234);
  guint by_code[TH_DB_ERROR_INVALID + 1] = { 0 };

  for (guint i = 0; i < 1000; i++) {
    gsize at = g_rand_int_range (rand, 0, len);
    guint8 mask = (guint8) g_rand_int_range (rand, 1, 256);
    GError *error;
    buf[at] ^= mask;
    error = open_error (buf, len);
    ck_assert_msg (error != NULL && error->domain == TH_DB_ERROR,
                   "flip of byte %" G_GSIZE_FORMAT " (mask %02x) not detected", at, mask);
    by_code[error->code]++;
    g_clear_error (&error);
    if (i % 50 == 0) { /* through the file path too */
      g_autoptr (ThDb) db = NULL;
      ck_assert (g_file_set_contents (bad_path, (const char *) buf, len, NULL));
      db = th_db_open (bad_path, &error);
      if (db != NULL)
        ck_assert (!th_db_verify (db, &error));
      ck_assert (error != NULL && error->domain == TH_DB_ERROR);
      ck_assert_msg (db != NULL || strstr (error->message, bad_path) != NULL, "%s", error->message);
      g_clear_error (&error);
    }
    buf[at] ^= mask;
  }
  g_rand_free (rand);
  /* most flips hit checksummed data */
  ck_assert_uint_gt (by_code[TH_DB_ERROR_CHECKSUM], 800);
  ck_assert (open_error (buf, len) == NULL);
}
END_TEST

START_TEST (test_truncation)
{
  g_autofree Input *in = make_input (8);
  g_autofree char *path = write_db (in, "trunc.thdb", TRUE);
  g_autoptr (GBytes) bytes = read_file (path);
  gsize len = g_bytes_get_size (bytes);
  const guint8 *data = g_bytes_get_data (bytes, NULL);
  g_autofree char *bad_path = tmp_path ("truncated.thdb");
  GRand *rand = g_rand_new_with_seed (4321);

  for (guint i = 0; i < 1000; i++) {
    gsize cut = i < 5 ? i : (gsize) g_rand_int_range (rand, 0, len);
    GError *error = open_error (data, cut);
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_TRUNCATED);
    g_clear_error (&error);
    if (i % 100 == 0) {
      g_autoptr (ThDb) db = NULL;
      ck_assert (g_file_set_contents (bad_path, (const char *) data, cut, NULL));
      db = th_db_open (bad_path, &error);
      ck_assert (db == NULL);
      ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_TRUNCATED);
      ck_assert (strstr (error->message, bad_path) != NULL);
      g_clear_error (&error);
    }
  }
  g_rand_free (rand);
  {
    GError *error = NULL;
    g_autofree char *missing = tmp_path ("missing.thdb");
    ck_assert (th_db_open (missing, &error) == NULL);
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_IO);
    g_error_free (error);
  }
}
END_TEST

/* Forged files whose checksums are right: the offsets and counts are checked. */
START_TEST (test_forged)
{
  g_autofree Input *in = make_input (9);
  g_autofree char *path = write_db (in, "forge.thdb", TRUE);
  g_autoptr (GBytes) bytes = read_file (path);
  gsize len = g_bytes_get_size (bytes);
  const guint8 *orig = g_bytes_get_data (bytes, NULL);
  g_autofree guint8 *buf = g_malloc (len + 16);
  GError *error;
  guint64 size;
  guint8 *p, *e;

#define RESET() memcpy (buf, orig, len)
#define EXPECT(code)                                  \
  do {                                                \
    error = open_error (buf, len);                    \
    ck_assert_error_matches (error, TH_DB_ERROR, code); \
    g_clear_error (&error);                           \
  } while (0)

  /* a huge unit count: refused by the section sizes, nothing allocated */
  RESET ();
  th_db_put_u32 (buf + TH_DB_H_N_UNITS, G_MAXUINT32);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* huge dimension and group sizes that overflow 32 bits */
  RESET ();
  th_db_put_u32 (buf + TH_DB_H_DIM, 0);
  th_db_put_u32 (buf + TH_DB_H_GROUP_SIZES, 0x80000000u);
  th_db_put_u32 (buf + TH_DB_H_GROUP_SIZES + 4, 0x80000000u);
  th_db_put_u32 (buf + TH_DB_H_GROUP_SIZES + 8, 0);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a huge section count */
  RESET ();
  th_db_put_u32 (buf + TH_DB_H_N_SECTIONS, G_MAXUINT32);
  th_db_put_u32 (buf + TH_DB_H_HEADER_CRC, th_db_crc32 (0, buf, TH_DB_H_HEADER_CRC));
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a section size that wraps offset + size around 2^64 */
  RESET ();
  e = section_entry (buf, TH_DB_SEC_UNITS);
  th_db_put_u64 (e + TH_DB_S_SIZE, G_MAXUINT64 - 7);
  th_db_put_u32 (buf + TH_DB_H_TABLE_CRC, th_db_crc32 (0, buf + TH_DB_HEADER_SIZE,
                 th_db_get_u32 (buf + TH_DB_H_N_SECTIONS) * TH_DB_SECTION_ENTRY_SIZE));
  th_db_put_u32 (buf + TH_DB_H_HEADER_CRC, th_db_crc32 (0, buf, TH_DB_H_HEADER_CRC));
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* overlapping sections */
  RESET ();
  e = section_entry (buf, TH_DB_SEC_VISEMES);
  th_db_put_u64 (e + TH_DB_S_OFFSET, th_db_get_u64 (e + TH_DB_S_OFFSET) - 8);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* an image index entry beyond the image data */
  RESET ();
  p = section (buf, TH_DB_SEC_IMAGE_INDEX, NULL);
  th_db_put_u32 (p + 5 * TH_DB_INDEX_SIZE + TH_DB_IX_SIZE, 1u << 30);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a string without its NUL: the last byte of the strings section */
  RESET ();
  p = section (buf, TH_DB_SEC_STRINGS, &size);
  p[size - 1] = 'x';
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a sequence name that is not UTF-8 */
  RESET ();
  p = section (buf, TH_DB_SEC_STRINGS, &size);
  p[size - 2] = 0xff;
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a phoneme out of range, a viseme not matching */
  RESET ();
  p = section (buf, TH_DB_SEC_UNITS, NULL);
  p[3 * TH_DB_UNIT_SIZE + TH_DB_UNIT_PHONEME] = 200;
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  RESET ();
  p[3 * TH_DB_UNIT_SIZE + TH_DB_UNIT_VISEME] ^= 1;
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* frames out of order */
  RESET ();
  th_db_put_u32 (p + 4 * TH_DB_UNIT_SIZE + TH_DB_UNIT_FRAME, th_db_get_u32 (p + 3 * TH_DB_UNIT_SIZE + TH_DB_UNIT_FRAME));
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a non-finite feature */
  RESET ();
  p = section (buf, TH_DB_SEC_FEATURES, NULL);
  th_db_put_f32 (p + 40, INFINITY);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* a held-out sequence before a selectable one */
  RESET ();
  p = section (buf, TH_DB_SEC_SEQUENCES, NULL);
  th_db_put_u32 (p + TH_DB_SEQ_FLAGS, TH_DB_SEQ_HELD_OUT);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_CORRUPT);
  /* bytes after the end */
  RESET ();
  buf[len] = 0;
  refresh_checksums (buf);
  error = open_error (buf, len + 1);
  ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT);
  g_clear_error (&error);
  /* not a database; another version */
  RESET ();
  buf[0] = 'X';
  EXPECT (TH_DB_ERROR_CORRUPT);
  RESET ();
  th_db_put_u32 (buf + TH_DB_H_VERSION, 2);
  refresh_checksums (buf);
  EXPECT (TH_DB_ERROR_VERSION);
  /* image bytes that are not a valid stream, with right checksums: decoding fails */
  RESET ();
  p = section (buf, TH_DB_SEC_IMAGE_DATA, NULL);
  {
    guint8 *ix = section (buf, TH_DB_SEC_IMAGE_INDEX, NULL);
    guint8 *img = p + th_db_get_u64 (ix + 2 * TH_DB_INDEX_SIZE);
    guint32 img_size = th_db_get_u32 (ix + 2 * TH_DB_INDEX_SIZE + TH_DB_IX_SIZE);
    g_autoptr (GBytes) b = NULL;
    g_autoptr (ThDb) db = NULL;
    guint8 rgb[MW * MH * 3];
    img[img_size / 2] ^= 0x55;
    th_db_put_u32 (ix + 2 * TH_DB_INDEX_SIZE + TH_DB_IX_CRC, th_db_crc32 (0, img, img_size));
    refresh_checksums (buf);
    b = g_bytes_new (buf, len);
    db = th_db_open_bytes (b, &error);
    ck_assert_ptr_nonnull (db);
    ck_assert (th_db_mouth_image (db, 1, rgb, NULL));
    ck_assert (!th_db_mouth_image (db, 2, rgb, &error));
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT);
    g_clear_error (&error);
    ck_assert (!th_db_verify (db, &error));
    ck_assert_error_matches (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT);
    g_clear_error (&error);
  }
  /* a phoneme this program does not know, of a known viseme: its representative */
  RESET ();
  ck_assert_int_ne (th_viseme_representative (TH_VIS_U), TH_PH_UH);
  {
    guint8 *ph = section (buf, TH_DB_SEC_PHONEMES, NULL);
    guint8 *strings = section (buf, TH_DB_SEC_STRINGS, NULL);
    char *name = (char *) strings + th_db_get_u32 (ph + TH_PH_UH * TH_DB_PHONEME_SIZE);
    g_autoptr (GBytes) b = NULL;
    g_autoptr (ThDb) db = NULL;
    guint unit = 0;
    ck_assert_str_eq (name, "UH");
    name[1] = 'Q'; /* "UQ", viseme u */
    refresh_checksums (buf);
    b = g_bytes_new (buf, len);
    db = th_db_open_bytes (b, &error);
    ck_assert_msg (db != NULL, "%s", error ? error->message : "");
    ck_assert_str_eq (th_db_file_phoneme_name (db, TH_PH_UH), "UQ");
    for (guint s = 0; s < N_SEQ; s++)
      for (guint u = 0; u < PER_SEQ; u++, unit++) {
        ThPhoneme want = in->seq[file_order[s]].phoneme[u];
        ThDbUnit du;
        th_db_get_unit (db, unit, &du);
        ck_assert_int_eq (du.phoneme, want == TH_PH_UH ? th_viseme_representative (TH_VIS_U) : want);
      }
  }
#undef RESET
#undef EXPECT
}
END_TEST

/* The background frames' face outlines: what the writer was given reads back, a
 * frame without one is unknown, and a section of the wrong size is corrupt. (A
 * file written before the section opens with every outline unknown: the section
 * is optional, TH_DB_SECTION_OPTIONAL.) */
START_TEST (test_background_outline)
{
  g_autofree Input *in = make_input (4);
  g_autoptr (ThDbWriter) w = make_writer (in, TRUE);
  g_autoptr (GError) error = NULL;
  g_autofree char *path = tmp_path ("outline.thdb");
  ThOutline set, got;

  th_outline_unknown (&set);
  set.chin_u = 31.5f;
  set.chin_v = 70.25f; /* below the window, as at the default window */
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++) {
    set.left[k] = -3.f + k;
    set.right[k] = 60.f - 2 * k;
  }
  set.left[7] = set.right[7] = 20.f; /* below the chin: no face */
  th_db_writer_set_background_outline (w, 1, &set);
  /* the unit of the first sequence at its second frame */
  th_db_writer_set_unit_outline (w, 0, in->seq[0].frame[1], &set);
  ck_assert_msg (th_db_writer_write (w, path, &error), "%s", error ? error->message : "");
  {
    g_autoptr (ThDb) db = th_db_open (path, &error);
    ck_assert_msg (db != NULL, "%s", error ? error->message : "");
    ck_assert (th_db_background_outline (db, 1, &got));
    ck_assert_mem_eq (&got, &set, sizeof got);
    ck_assert (!th_db_background_outline (db, 0, &got));
    ck_assert (!th_outline_known (&got));
    ck_assert (!th_db_background_outline (db, 2, &got));
    /* the units: that one (the first sequence is stored first unless held out) */
    {
      guint first, count, hits = 0;
      for (guint s = 0; s < N_SEQ; s++) {
        th_db_sequence_units (db, s, &first, &count);
        for (guint u = first; u < first + count; u++)
          if (th_db_unit_outline (db, u, &got)) {
            ThDbUnit du;
            th_db_get_unit (db, u, &du);
            ck_assert_str_eq (th_db_sequence_name (db, du.sequence), in->seq[0].name);
            ck_assert_uint_eq (du.frame, in->seq[0].frame[1]);
            ck_assert_mem_eq (&got, &set, sizeof got);
            hits++;
          }
      }
      ck_assert_uint_eq (hits, 1);
    }
  }
  {
    g_autoptr (GBytes) bytes = read_file (path);
    gsize len = g_bytes_get_size (bytes);
    g_autofree guint8 *buf = g_memdup2 (g_bytes_get_data (bytes, NULL), len);
    /* the unit outlines are the file's last section */
    guint8 *e = section_entry (buf, TH_DB_SEC_UNIT_OUTLINE);
    GError *err;
    /* one value short (the section is the last: its last 4 bytes become padding) */
    ck_assert_uint_eq (th_db_get_u64 (e + TH_DB_S_OFFSET) + th_db_get_u64 (e + TH_DB_S_SIZE), len);
    th_db_put_u64 (e + TH_DB_S_SIZE, th_db_get_u64 (e + TH_DB_S_SIZE) - 4);
    memset (buf + len - 4, 0, 4);
    refresh_checksums (buf);
    err = open_error (buf, len);
    ck_assert_error_matches (err, TH_DB_ERROR, TH_DB_ERROR_CORRUPT);
    ck_assert_msg (strstr (err->message, "outline") != NULL, "%s", err->message);
    g_clear_error (&err);
  }
  {
    /* a file written before the chin: records of the rows alone (64 bytes)
     * open, with the same rows and no chin */
    g_autoptr (GBytes) bytes = read_file (path);
    gsize len = g_bytes_get_size (bytes);
    g_autofree guint8 *buf = g_memdup2 (g_bytes_get_data (bytes, NULL), len);
    guint8 *e = section_entry (buf, TH_DB_SEC_UNIT_OUTLINE);
    guint64 off = th_db_get_u64 (e + TH_DB_S_OFFSET), size = th_db_get_u64 (e + TH_DB_S_SIZE);
    guint64 n = size / (4 * TH_OUTLINE_N_VALUES);
    g_autoptr (GBytes) old = NULL;
    g_autoptr (ThDb) db = NULL;
    guint hits = 0;
    for (guint64 i = 0; i < n; i++)
      memmove (buf + off + i * 4 * TH_OUTLINE_N_ROW_VALUES, buf + off + i * 4 * TH_OUTLINE_N_VALUES,
               4 * TH_OUTLINE_N_ROW_VALUES);
    ck_assert_uint_eq (off + size, len); /* the last section: the file ends sooner */
    th_db_put_u64 (e + TH_DB_S_SIZE, n * 4 * TH_OUTLINE_N_ROW_VALUES);
    len = off + n * 4 * TH_OUTLINE_N_ROW_VALUES;
    th_db_put_u64 (buf + TH_DB_H_FILE_SIZE, len);
    refresh_checksums (buf);
    old = g_bytes_new (buf, len);
    db = th_db_open_bytes (old, &error);
    ck_assert_msg (db != NULL, "%s", error ? error->message : "");
    for (guint u = 0; u < th_db_n_units (db); u++)
      if (th_db_unit_outline (db, u, &got)) {
        ck_assert_mem_eq (got.left, set.left, sizeof set.left);
        ck_assert_mem_eq (got.right, set.right, sizeof set.right);
        ck_assert (!th_outline_has_chin (&got));
        hits++;
      }
    ck_assert_uint_eq (hits, 1);
    /* the background's (72-byte records) keep theirs */
    ck_assert (th_db_background_outline (db, 1, &got));
    ck_assert_float_eq (got.chin_v, 70.25f);
  }
}
END_TEST

START_TEST (test_image_codec)
{
  static const guint sizes[][2] = { { 1, 1 }, { 2, 1 }, { 1, 3 }, { 7, 5 }, { 64, 48 } };
  GRand *rand = g_rand_new_with_seed (99);

  for (guint i = 0; i < G_N_ELEMENTS (sizes); i++) {
    guint w = sizes[i][0], h = sizes[i][1];
    gsize n = (gsize) w * h * 3;
    g_autofree guint8 *rgb = g_malloc (n), *out = g_malloc (n);
    g_autoptr (GBytes) blob = NULL;
    gsize size;
    const guint8 *data;
    for (gsize j = 0; j < n; j++)
      rgb[j] = (guint8) (i % 2 ? g_rand_int (rand) : j * 3 / 7);
    blob = th_db_image_compress (rgb, w, h, 6);
    data = g_bytes_get_data (blob, &size);
    ck_assert (th_db_image_decode (data, size, w, h, out, NULL));
    ck_assert_mem_eq (rgb, out, n);
    /* wrong size, short stream, trailing bytes */
    ck_assert (!th_db_image_decode (data, size, w + 1, h, out, NULL));
    ck_assert (!th_db_image_decode (data, size - 1, w, h, out, NULL));
    {
      g_autofree guint8 *longer = g_malloc (size + 1);
      memcpy (longer, data, size);
      longer[size] = 0;
      ck_assert (!th_db_image_decode (longer, size + 1, w, h, out, NULL));
    }
  }
  g_rand_free (rand);
}
END_TEST

/* PNG's filter of one row (type 0-4) as the PNG specification defines it,
 * the bytes of the pixel to the left and of the row above 0 where there are none. */
static void
png_filter_row (int type, const guint8 *row, const guint8 *prev, gsize n, guint8 *out)
{
  for (gsize i = 0; i < n; i++) {
    int a = i >= 3 ? row[i - 3] : 0, b = prev ? prev[i] : 0;
    int c = prev && i >= 3 ? prev[i - 3] : 0, p = a + b - c, pred = 0;
    int pa = abs (p - a), pb = abs (p - b), pc = abs (p - c);
    switch (type) {
      case 1: pred = a; break;
      case 2: pred = b; break;
      case 3: pred = (a + b) / 2; break;
      case 4: pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c; break;
      default: break;
    }
    out[i] = (guint8) (row[i] - pred);
  }
}

/* Rows filtered with every type by the definition (the first row too, where
 * the row above is all zeros), deflated: the decoder gives the image back. */
START_TEST (test_image_filters)
{
  static const guint sizes[][2] = { { 1, 6 }, { 2, 7 }, { 33, 11 }, { 640, 10 } };
  GRand *rand = g_rand_new_with_seed (5);

  for (guint s = 0; s < G_N_ELEMENTS (sizes); s++)
    for (int first = 0; first <= 4; first++) {
      guint w = sizes[s][0], h = sizes[s][1];
      gsize stride = (gsize) w * 3, flen = (gsize) h * (stride + 1);
      g_autofree guint8 *rgb = g_malloc (stride * h), *out = g_malloc (stride * h);
      g_autofree guint8 *filtered = g_malloc (flen), *z = NULL;
      uLongf zlen = compressBound (flen);
      for (gsize j = 0; j < stride * h; j++)
        /* smooth with noise: the predictors' three outcomes all occur */
        rgb[j] = (guint8) (j % stride / 3 * 2 + j / stride * 5 + g_rand_int_range (rand, 0, 24));
      for (guint y = 0; y < h; y++) {
        int type = (int) ((first + y) % 5);
        filtered[y * (stride + 1)] = (guint8) type;
        png_filter_row (type, rgb + y * stride, y ? rgb + (y - 1) * stride : NULL, stride,
                        filtered + y * (stride + 1) + 1);
      }
      z = g_malloc (zlen);
      ck_assert_int_eq (compress2 (z, &zlen, filtered, flen, 6), Z_OK);
      ck_assert (th_db_image_decode (z, zlen, w, h, out, NULL));
      ck_assert_msg (memcmp (rgb, out, stride * h) == 0, "%ux%u, first row type %d", w, h, first);
      /* a type beyond 4 is an error, not a guess */
      filtered[(h - 1) * (stride + 1)] = 5;
      zlen = compressBound (flen);
      ck_assert_int_eq (compress2 (z, &zlen, filtered, flen, 6), Z_OK);
      ck_assert (!th_db_image_decode (z, zlen, w, h, out, NULL));
    }
  g_rand_free (rand);
}
END_TEST

START_TEST (test_random_and_open)
{
  g_autofree char *path = tmp_path ("random.thdb");
  g_autofree char *bad = tmp_path ("bad.thdb");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThUnitTable) t = NULL;
  g_autoptr (ThDb) db = NULL;
  guint8 rgb[64 * 48 * 3];
  float g0[TH_DB_N_GEOMETRY], g1[TH_DB_N_GEOMETRY];

  ck_assert_msg (th_db_write_random (path, 400, 3, &error), "%s", error ? error->message : "");
  db = th_db_open (path, &error);
  ck_assert_msg (db != NULL, "%s", error ? error->message : "");
  ck_assert (th_db_verify (db, NULL));
  ck_assert_uint_eq (th_db_n_units (db), 400);
  ck_assert_uint_gt (th_db_n_background_frames (db), 0);
  ck_assert (th_db_mouth_image (db, 0, rgb, NULL));
  /* the drawing's geometry follows the articulation: an open vowel opens wider than
   * a bilabial closure */
  for (guint u = 0; u < th_db_n_units (db); u++) {
    ThDbUnit unit;
    float g[TH_DB_N_GEOMETRY];
    th_db_get_unit (db, u, &unit);
    th_db_unit_geometry (db, u, g);
    if (unit.phoneme == TH_PH_AA)
      memcpy (g0, g, sizeof g);
    if (unit.phoneme == TH_PH_M || unit.phoneme == TH_PH_P || unit.phoneme == TH_PH_B)
      memcpy (g1, g, sizeof g);
  }
  ck_assert_float_gt (g0[TH_DB_GEOMETRY_OPENING], g1[TH_DB_GEOMETRY_OPENING]);

  t = th_unit_table_open (path, &error);
  ck_assert_msg (t != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (th_unit_table_size (t), th_db_n_selectable_units (db));
  g_clear_pointer (&t, th_unit_table_unref);
  t = th_unit_table_open ("random:200:1", &error);
  ck_assert (t != NULL);
  ck_assert (g_file_set_contents (bad, "THDB nonsense", -1, NULL));
  ck_assert (th_unit_table_open (bad, &error) == NULL);
  ck_assert_error_matches (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN);
  ck_assert_msg (strstr (error->message, bad) != NULL && strstr (error->message, "runcated") != NULL,
                 "%s", error->message);
}
END_TEST

/* One parser of database names; a random database in memory has the units of the
 * random unit table, index for index. */
START_TEST (test_db_names)
{
  static const char *const bad[] = { "", "random:", "random:99", "random:10000001", "random:x",
                                     "random:200:-1", "random:200:1:2", NULL };
  g_autoptr (ThUnitTable) table = th_unit_table_new_random (300, 4);
  g_autoptr (ThUnitTable) from_db = NULL;
  g_autoptr (ThDb) db = NULL;
  g_autoptr (GError) error = NULL;
  ThDbName name;

  ck_assert (th_db_name_parse ("random:300:4", &name, NULL));
  ck_assert (name.random && name.n_units == 300 && name.seed == 4);
  ck_assert (th_db_name_parse ("random:300", &name, NULL) && name.seed == 1);
  ck_assert (th_db_name_parse ("speaker.thdb", &name, NULL) && !name.random);
  for (guint i = 0; bad[i]; i++) {
    ck_assert_msg (!th_db_name_parse (bad[i], &name, &error), "accepted \"%s\"", bad[i]);
    ck_assert_error_matches (error, TH_UNITS_ERROR, TH_UNITS_ERROR_OPEN);
    g_clear_error (&error);
  }
  /* too many units for images in memory: a clear error, nothing built */
  ck_assert (th_db_open_name ("random:200000", &error) == NULL);
  ck_assert_msg (strstr (error->message, "at most"), "%s", error->message);
  g_clear_error (&error);

  db = th_db_open_name ("random:300:4", &error);
  ck_assert_msg (db != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (th_db_n_selectable_units (db), 300);
  from_db = th_db_unit_table (db);
  ck_assert_uint_eq (th_unit_table_size (from_db), th_unit_table_size (table));
  for (guint u = 0; u < th_unit_table_size (table); u++) {
    ck_assert_int_eq (th_unit_table_unit (from_db, u)->phoneme, th_unit_table_unit (table, u)->phoneme);
    ck_assert_float_eq (th_unit_table_features (from_db, u)[0], th_unit_table_features (table, u)[0]);
  }
}
END_TEST

static Suite *
db_suite (void)
{
  Suite *s = suite_create ("db");
  TCase *tc = tcase_create ("db");
  tcase_add_checked_fixture (tc, NULL, cleanup_tmp);
  tcase_add_test (tc, test_round_trip);
  tcase_add_test (tc, test_background_outline);
  tcase_add_test (tc, test_unit_table);
  tcase_add_test (tc, test_weights);
  tcase_add_test (tc, test_held_out);
  tcase_add_test (tc, test_writer_errors);
  tcase_add_test (tc, test_threads);
  tcase_add_test (tc, test_flips);
  tcase_add_test (tc, test_truncation);
  tcase_add_test (tc, test_forged);
  tcase_add_test (tc, test_image_codec);
  tcase_add_test (tc, test_image_filters);
  tcase_add_test (tc, test_random_and_open);
  tcase_add_test (tc, test_db_names);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (db_suite)
