/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of th-analysis-build (the analysis run of th-build-db) without GStreamer:
 * the synthetic speaker's takes are rendered into memory and handed in through
 * ThAnalysisMedia. A recordings folder of empty files names the clips: two takes
 * at 25 frames/s, one at 30 (dropped at the merge), one without a face (no
 * reference, then a failed clip) and one whose audio does not decode. The run
 * ends in a database that opens with every unit and a background track. */
#include <math.h>
#include <string.h>

#include <glib/gstdio.h>

#include "th-analysis-build.h"
#include "th-check.h"
#include "th-head-render.h"
#include "th-landmarks.h"
#include "th-synth-take.h"

#define W 480
#define H 360

typedef struct {
  ThSynthTake *take;
  guint8 *rgb;           /* n_frames x W x H x 3 */
} Take;

typedef struct {
  Take takes[2];
  guint audio_calls, frame_calls;  /* atomic */
} Media;

static Media media;

/* the clip's id from the path DIR/ID.mkv */
static char *
clip_id (const char *path)
{
  char *base = g_path_get_basename (path);
  char *dot = strrchr (base, '.');
  if (dot != NULL)
    *dot = '\0';
  return base;
}

/* which take a clip shows: s2 and s3 the second (s3 at another frame rate) */
static const Take *
take_of (const char *id)
{
  return &media.takes[strcmp (id, "s2") == 0 || strcmp (id, "s3") == 0];
}

static gboolean
decode_audio (gpointer data, const char *path, guint rate, float **samples, gsize *n,
              GError **error)
{
  g_autofree char *id = clip_id (path);
  const ThSynthTake *t = take_of (id)->take;
  double step = (double) th_tts_sample_rate () / rate;

  g_atomic_int_inc (&media.audio_calls);
  if (strcmp (id, "zmute") == 0) {
    g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_NOENT, "%s has no audio stream", path);
    return FALSE;
  }
  *n = (gsize) (t->n_samples / step);
  *samples = g_new (float, *n);
  for (gsize i = 0; i < *n; i++)
    (*samples)[i] = t->samples[(gsize) (i * step)] / 32768.f;
  return TRUE;
}

static gboolean
foreach_frame (gpointer data, const char *path, ThAnalysisFrameFunc func, gpointer user_data,
               ThAnalysisFrameInfo *info, guint *n_frames, GError **error)
{
  g_autofree char *id = clip_id (path);
  const Take *t = take_of (id);
  ThAnalysisFrameInfo fi = { W, H, 25, 1 };
  g_autofree guint8 *grey = NULL;
  guint n = (guint) t->take->n_frames;

  g_atomic_int_inc (&media.frame_calls);
  if (strcmp (id, "s3") == 0)
    fi.fps_n = 30;
  if (strcmp (id, "ablank") == 0)
    grey = g_malloc0 ((gsize) W * H * 3);
  for (guint i = 0; i < n; i++) {
    const guint8 *rgb = grey ? grey : t->rgb + (gsize) i * W * H * 3;
    if (!func (&fi, i, rgb, user_data, error))
      return FALSE;
  }
  if (info != NULL)
    *info = fi;
  if (n_frames != NULL)
    *n_frames = n;
  return TRUE;
}

static void
render_take (Take *out, const char *text, guint64 seed)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThHeadRenderer) r = th_head_renderer_new (W, H, &error);
  g_autofree guint8 *bgra = g_malloc ((gsize) W * H * 4);
  ThTtsOptions tts;

  ck_assert_msg (r != NULL, "%s", error ? error->message : "");
  th_synth_voice_for (seed, 0, NULL, &tts);
  out->take = th_synth_take_new (text, &tts, 25, 1, seed, &error);
  ck_assert_msg (out->take != NULL, "%s", error ? error->message : "");
  out->rgb = g_malloc ((gsize) out->take->n_frames * W * H * 3);
  for (guint i = 0; i < out->take->n_frames; i++) {
    ThFaceState st;
    ThHeadPose pose;
    ThRenderTruth truth;
    guint8 *rgb = out->rgb + (gsize) i * W * H * 3;
    th_synth_take_frame (out->take, i, &st, &pose);
    th_head_renderer_draw (r, &st, &pose, bgra, &truth);
    for (guint k = 0; k < W * H; k++) {
      rgb[3 * k] = bgra[4 * k + 2];
      rgb[3 * k + 1] = bgra[4 * k + 1];
      rgb[3 * k + 2] = bgra[4 * k];
    }
  }
}

/* DIR/ID.mkv (empty: the media above decode them), transcripts.tsv and the true
 * phonemes as align/ID.TextGrid, so no clip needs the aligner */
static char *
make_recordings (void)
{
  static const char *const ids[] = { "ablank", "s1", "s2", "s3", "zmute" };
  g_autoptr (GError) error = NULL;
  char *dir = g_dir_make_tmp ("test-analysis-build-XXXXXX", &error);
  g_autofree char *align = g_build_filename (dir, "align", NULL);
  GString *tsv = g_string_new ("id\ttext\n");

  ck_assert_msg (dir != NULL, "%s", error ? error->message : "");
  ck_assert_int_eq (g_mkdir (align, 0755), 0);
  for (guint i = 0; i < G_N_ELEMENTS (ids); i++) {
    g_autofree char *media_path = g_strdup_printf ("%s/%s.mkv", dir, ids[i]);
    g_autofree char *tg = g_strdup_printf ("%s/%s.TextGrid", align, ids[i]);
    const ThSynthTake *t = take_of (ids[i])->take;
    ck_assert (g_file_set_contents (media_path, "", 0, NULL));
    ck_assert_msg (th_timing_write_file (t->timing, tg, "textgrid", &error), "%s",
                   error ? error->message : "");
    g_string_append_printf (tsv, "%s\t%s\n", ids[i], t->text);
  }
  {
    g_autofree char *p = g_build_filename (dir, "transcripts.tsv", NULL);
    ck_assert (g_file_set_contents (p, tsv->str, -1, NULL));
  }
  g_string_free (tsv, TRUE);
  return dir;
}

static void
remove_tree (const char *dir)
{
  g_autoptr (GDir) d = g_dir_open (dir, 0, NULL);
  const char *name;
  while (d != NULL && (name = g_dir_read_name (d)) != NULL) {
    g_autofree char *p = g_build_filename (dir, name, NULL);
    if (g_file_test (p, G_FILE_TEST_IS_DIR))
      remove_tree (p);
    else
      g_unlink (p);
  }
  g_rmdir (dir);
}

START_TEST (test_run)
{
  static const ThAnalysisMedia callbacks = { decode_audio, foreach_frame };
  g_autoptr (GError) error = NULL;
  g_autoptr (ThLandmarker) lm = th_landmarker_new (NULL, &error);
  g_autoptr (ThRecordings) recs = NULL;
  g_autoptr (ThAnalysisBuild) b = NULL;
  g_autoptr (GPtrArray) failures = g_ptr_array_new_with_free_func (g_free);
  g_autoptr (ThDbWriter) writer = NULL;
  g_autofree char *dir = NULL, *db_path = NULL;
  ThAnalysisOptions opts;
  ThDb *db;
  guint n_speech = 0;

  ck_assert_msg (lm != NULL, "%s", error ? error->message : "");
  render_take (&media.takes[0], "Bob may pop.", 1);
  render_take (&media.takes[1], "Papa will laugh.", 1);
  dir = make_recordings ();
  recs = th_recordings_open (dir, &error);
  ck_assert_msg (recs != NULL && recs->items->len == 5, "%s", error ? error->message : "");

  th_analysis_options_init (&opts);
  opts.shape_model = th_landmarks_default_model ();
  b = th_analysis_build_new (&opts, &callbacks, NULL, recs);

  /* the face-less clip is no reference: the next clip is, by the landmarks */
  ck_assert_msg (th_analysis_build_find_reference (b, lm, failures, &error), "%s",
                 error ? error->message : "");
  ck_assert_uint_eq (failures->len, 1);
  ck_assert_msg (g_str_has_prefix (failures->pdata[0], "no reference in ablank: "), "%s",
                 (char *) failures->pdata[0]);
  ck_assert_uint_eq (b->ref_index, 1);
  ck_assert_str_eq (b->ref_how, "landmarks");
  ck_assert (b->clips[1].background);
  /* the recording's scale: the 1.6-mouth-width window about 1:1 */
  ck_assert_uint_eq (b->mouth_w % 8, 0);
  ck_assert_uint_eq (b->mouth_h, 4 * (guint) lround (0.75 * b->mouth_w / 4));
  ck_assert_float_eq_tol (b->mouth_w, 1.6 * b->ref_mouth.w, 8);

  ck_assert_msg (th_analysis_build_run (b, 2, NULL, NULL, &error), "%s", error ? error->message : "");
  ck_assert (!b->clips[0].ok);
  for (guint i = 1; i <= 3; i++)
    ck_assert_msg (b->clips[i].ok, "%s: %s", b->clips[i].id, b->clips[i].error);
  ck_assert (!b->clips[4].ok);
  ck_assert_msg (g_str_has_prefix (b->clips[4].error, "no audio: "), "%s", b->clips[4].error);
  ck_assert_msg (strstr (b->clips[4].error, "zmute.mkv has no audio stream") != NULL, "%s",
                 b->clips[4].error);
  for (guint i = 1; i <= 2; i++) {
    const ThAnalysisClip *c = &b->clips[i];
    const ThSynthTake *t = media.takes[i - 1].take;
    ck_assert_uint_eq (c->n_frames, t->n_frames);
    ck_assert_uint_le (c->lost, 2);
    /* the given phonemes, as they are */
    for (guint f = 0; f < c->n_frames; f++)
      n_speech += c->phonemes[f] != TH_PH_SIL;
    ck_assert (c->mouths != NULL && c->geometry != NULL && c->placements != NULL);
  }
  ck_assert_uint_gt (n_speech, 20);
  ck_assert_uint_ge (g_atomic_int_get (&media.audio_calls), 5);

  /* s3 (30 frames/s) drops at the merge; one of the two left is held out */
  th_analysis_build_merge (b, 1);
  ck_assert (!b->clips[3].ok);
  ck_assert_str_eq (b->clips[3].error, "frame rate 30/1, not the reference's 25/1");
  ck_assert_uint_eq (b->n_ok, 2);
  ck_assert_uint_eq (b->n_units, b->clips[1].n_frames + b->clips[2].n_frames);
  ck_assert_uint_eq (b->clips[1].held_out + b->clips[2].held_out, 1);
  ck_assert (b->clips[1].held_out != b->clips[2].held_out);

  /* every clip held out leaves no unit to weigh k_d on: a clear error */
  th_analysis_build_merge (b, 2);
  ck_assert (b->clips[1].held_out && b->clips[2].held_out);
  ck_assert (!th_analysis_build_features (b, 2, &error));
  ck_assert_msg (g_error_matches (error, TH_UNITS_ERROR, TH_UNITS_ERROR_EMPTY) &&
                 strcmp (error->message, "every clip is held out") == 0, "%s", error->message);
  g_clear_error (&error);
  th_analysis_build_merge (b, 1);

  ck_assert_msg (th_analysis_build_features (b, 2, &error), "%s", error ? error->message : "");
  ck_assert_uint_ge (b->pca->n_components, 1);
  ck_assert_uint_eq (b->dim, b->pca->n_components + 4);
  for (int g = 0; g < 3; g++)
    ck_assert_msg (isfinite (b->k[g]) && b->k[g] > 0, "k[%d] = %g", g, b->k[g]);

  writer = th_analysis_build_new_writer (b);
  ck_assert_msg (th_analysis_build_fill_writer (b, writer, 2, &error), "%s",
                 error ? error->message : "");
  /* the rest run where one is long enough, else the reference clip's frames */
  ck_assert_uint_eq (b->n_background, b->use_rest ? b->rest.n : b->clips[1].n_frames);
  if (b->use_rest)
    ck_assert_uint_ge (b->rest.n, TH_ANALYSIS_MIN_REST_FRAMES);
  db_path = g_build_filename (dir, "speaker.thdb", NULL);
  ck_assert_msg (th_db_writer_write (writer, db_path, &error), "%s", error->message);
  db = th_db_open (db_path, &error);
  ck_assert_msg (db != NULL, "%s", error ? error->message : "");
  ck_assert_uint_eq (th_db_n_units (db), b->n_units);
  ck_assert_uint_eq (th_db_n_sequences (db), 2);
  ck_assert_uint_eq (th_db_n_background_frames (db), b->n_background);
  /* the background frames' face outlines, from the landmarks: known, and on the
   * mouth's row (the middle of the mouth image) the face is wider than the lips
   * and holds the mouth's centre */
  {
    guint mw, mh, known = 0;
    th_db_mouth_size (db, &mw, &mh);
    for (guint i = 0; i < th_db_n_background_frames (db); i++) {
      ThOutline o;
      float l, r;
      if (!th_db_background_outline (db, i, &o))
        continue;
      known++;
      ck_assert (th_outline_at (&o, mh, 0.5f * mh, &l, &r));
      ck_assert_msg (l < 0.5f * mw && r > 0.5f * mw && r - l > mw / 1.6f,
                     "frame %u: face %.1f .. %.1f across a mouth image %u wide", i, l, r, mw);
    }
    ck_assert_uint_ge (known, th_db_n_background_frames (db) / 2);
    known = 0;
    for (guint u = 0; u < th_db_n_units (db); u++) {
      ThOutline o;
      float l, r;
      if (!th_db_unit_outline (db, u, &o))
        continue;
      known++;
      ck_assert (th_outline_at (&o, mh, 0.5f * mh, &l, &r));
      ck_assert_msg (l < 0.5f * mw && r > 0.5f * mw, "unit %u: face %.1f .. %.1f", u, l, r);
    }
    ck_assert_uint_ge (known, th_db_n_units (db) / 2);
  }
  ck_assert_uint_eq (th_db_dim (db), b->dim);
  th_db_unref (db);

  remove_tree (dir);
  for (guint i = 0; i < 2; i++) {
    th_synth_take_free (media.takes[i].take);
    g_free (media.takes[i].rgb);
  }
}
END_TEST

/* th-build-db's defaults, and the mouth image at the recording's scale */
START_TEST (test_options)
{
  ThAnalysisOptions opts;

  th_analysis_options_init (&opts);
  ck_assert_uint_eq (opts.texture_factor, 2);
  ck_assert_float_eq (opts.variance, 0.9);
  ck_assert_float_eq (opts.window_aspect, 0.75);
  ck_assert_ptr_null (opts.shape_model);
  {
    ThMouthTrackParams p = opts.track;
    ThRect mouth = { 100, 200, 40, 14 };
    th_analysis_mouth_size (&mouth, 0.75, &p);
    /* 1.6 x 40 = 64 wide, 3/4 of it high */
    ck_assert_uint_eq (p.mouth_width, 64);
    ck_assert_uint_eq (p.mouth_height, 48);
    mouth.w = 400;
    th_analysis_mouth_size (&mouth, 0.75, &p);
    ck_assert_uint_eq (p.mouth_width, 256);
  }
}
END_TEST

static Suite *
analysis_build_suite (void)
{
  Suite *s = suite_create ("analysis-build");
  TCase *tc = tcase_create ("general");
  tcase_set_timeout (tc, 600);
  tcase_add_test (tc, test_run);
  tcase_add_test (tc, test_options);
  suite_add_tcase (s, tc);
  return s;
}

TH_CHECK_MAIN (analysis_build_suite)
