/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-build-db: the analysis. Turns a directory of recordings of one speaker into
 * a speaker database (paper section 2.1).
 *
 *   th-build-db RECORDINGS_DIR -o speaker.thdb [--held-out N | --held-out-list FILE]
 *               [--mouth-roi X,Y,W,H] [--mouth-size WxH] [--window W[xH]]
 *               [--smooth-placements SIGMA] [--jobs 2] [--background ID]
 *               [--shape-model FILE] [--no-landmarks]
 *
 * A recordings directory (DESIGN.md, "Recordings"): ID.<video> or video/ID.<video>
 * (any container GStreamer reads, with audio), transcripts.tsv (id<TAB>text) and
 * optionally align/ID.<ext>: phoneme timings (TextGrid, HTK .lab, JSON) are taken
 * as they are, word timings (GRID .align) are refined to phonemes inside the word
 * boundaries by th-align; without them the transcript is aligned to the audio.
 * Synthetic recordings (th-record-synthetic) carry truth/ID.json: its first
 * frame's mouth box is the mouth hint, and the truth measures the analysis
 * (placement error, opening correlation; never copied into the database).
 *
 * Per clip: phonemes per video frame; the face and mouth in the first frame (dlib
 * landmarks, th-landmarks.h; the Haar cascade with --no-landmarks); head motion
 * against the reference frame (ECC on the face above the mouth); a normalized
 * mouth image per frame at the recording's scale with its placement; the lip
 * geometry from the landmarks. Over all clips: PCA texture parameters (>= 90% of
 * the variance), feature weights k_d, the background track from the most typical
 * of the long silent runs with the mouth closed, then the database. Clips run on --jobs
 * threads and are merged in order; a clip that fails is reported by name and the
 * others go on. docs/analysis.md has the details.
 *
 * The steps are lib/th-analysis-build.h's (plain C); this tool reads the options,
 * hands in GStreamer's decoders (th-analysis-media.c), prints the progress line
 * and the report (th-build-db-report.c) and writes the file.
 *
 * GRID clips: M. Cooke, J. Barker, S. Cunningham, X. Shao, "An audio-visual corpus
 * for speech perception and automatic speech recognition", J. Acoust. Soc. Am.
 * 120(5), 2006, pp. 2421-2424, CC BY 4.0.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include <gst/gst.h>

#include "th-analysis-build.h"
#include "th-analysis-media.h"
#include "th-atomic-file.h"
#include "th-build-db-report.h"
#include "th-landmarks.h"
#include "th-media-audio.h"

/* ---- options ---------------------------------------------------------------- */

static gboolean
parse_roi (const char *s, ThRect *r)
{
  return s != NULL && sscanf (s, "%f,%f,%f,%f", &r->x, &r->y, &r->w, &r->h) == 4 &&
         r->w >= 4 && r->h >= 2 && r->x >= 0 && r->y >= 0;
}

static gboolean
parse_size (const char *s, guint *w, guint *h)
{
  return s != NULL && sscanf (s, "%ux%u", w, h) == 2 && *w >= 16 && *h >= 16 && *w <= 512 &&
         *h <= 512;
}

/* --window W or WxH: mouth widths, W in 1..4, H in 0.5..W. */
static gboolean
parse_window (const char *s, float *width, double *aspect)
{
  char *end;
  double w = g_ascii_strtod (s, &end), h = 0.75 * w;
  if (end == s)
    return FALSE;
  if (*end == 'x') {
    const char *hs = end + 1;
    h = g_ascii_strtod (hs, &end);
    if (end == hs)
      return FALSE;
  }
  if (*end != '\0' || !(w >= 1 && w <= 4) || !(h >= 0.5 && h <= w))
    return FALSE;
  *width = (float) w;
  *aspect = h / w;
  return TRUE;
}

static gboolean
parse_motion (const char *s, ThMotionModel *model)
{
  if (strcmp (s, "affine") == 0)
    *model = TH_MOTION_AFFINE;
  else if (strcmp (s, "euclidean") == 0)
    *model = TH_MOTION_EUCLIDEAN;
  else if (strcmp (s, "translation") == 0)
    *model = TH_MOTION_TRANSLATION;
  else
    return FALSE;
  return TRUE;
}

/* The ids listed in a file (one per line; '#' lines and blank lines skipped), or
 * in a comma-separated list, as a set. */
static GHashTable *
read_id_file (const char *path, GError **error)
{
  g_autoptr (GHashTable) set = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
  g_autofree char *data = NULL;
  g_auto (GStrv) lines = NULL;

  if (!g_file_get_contents (path, &data, NULL, error))
    return NULL;
  lines = g_strsplit (data, "\n", -1);
  for (guint i = 0; lines[i]; i++) {
    g_strstrip (lines[i]);
    if (lines[i][0] != '\0' && lines[i][0] != '#')
      g_hash_table_add (set, g_strdup (lines[i]));
  }
  return g_steal_pointer (&set);
}

static GHashTable *
split_ids (const char *list)
{
  GHashTable *set = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
  g_auto (GStrv) parts = g_strsplit (list, ",", -1);

  for (guint i = 0; parts[i]; i++)
    if (*g_strstrip (parts[i]))
      g_hash_table_add (set, g_strdup (parts[i]));
  return set;
}

/* ---- progress ------------------------------------------------------------------ */

typedef struct {
  gint64 t_start;
  guint last_done;
  double last_print;
  gboolean quiet;
} Progress;

/* a line when a clip is done, else every 5 s */
static void
on_progress (const ThAnalysisBuild *b, guint n_done, guint frames_done, gpointer user_data)
{
  Progress *p = user_data;
  double s = (g_get_monotonic_time () - p->t_start) / 1e6;

  if (n_done == p->last_done && s < p->last_print + 5)
    return;
  p->last_done = n_done;
  p->last_print = s;
  if (!p->quiet)
    fprintf (stderr, "\r[%u/%u clips] %u frames, %.0f frames/s, %.0f s   ", n_done, b->n_clips,
             frames_done, s > 0 ? frames_done / s : 0, s);
}

/* ---- main ------------------------------------------------------------------- */

/* Writes each merged clip's phoneme alignment as DIR/ID.TextGrid and names the
 * clips that failed. */
static void
report_failures_write_alignments (const ThAnalysisBuild *b, const char *dir)
{
  for (guint i = 0; i < b->n_clips; i++) {
    const ThAnalysisClip *c = &b->clips[i];
    if (!c->ok) {
      g_printerr ("th-build-db: %s failed: %s\n", c->id, c->error);
      continue;
    }
    if (dir != NULL && c->timing != NULL) {
      g_autofree char *p = g_strdup_printf ("%s/%s.TextGrid", dir, c->id);
      GError *err = NULL;
      if (!th_timing_write_file (c->timing, p, "textgrid", &err)) {
        g_printerr ("th-build-db: %s\n", err->message);
        g_error_free (err);
      }
    }
  }
}

/* Writes the database atomically and opens it again: its size and load time. */
static gboolean
write_database (ThAnalysisBuild *b, guint jobs, const char *out, ThBuildDbFigures *f,
                GError **error)
{
  g_autoptr (ThDbWriter) writer = th_analysis_build_new_writer (b);
  ThDb *db;
  gint64 t1 = g_get_monotonic_time (), t_load;
  gboolean ok;

  ok = th_analysis_build_fill_writer (b, writer, jobs, error);
  /* SIGINT/SIGTERM while writing leave neither the output nor its temporary */
  th_atomic_file_cleanup_on_signals ();
  ok = ok && th_db_writer_write (writer, out, error);
  f->write_s = (g_get_monotonic_time () - t1) / 1e6;
  if (!ok)
    return FALSE;
  t_load = g_get_monotonic_time ();
  db = th_db_open (out, error);
  if (db == NULL) {
    g_prefix_error (error, "the written database does not open: ");
    return FALSE;
  }
  f->load_ms = (g_get_monotonic_time () - t_load) / 1e3;
  f->size_bytes = th_db_file_size (db);
  f->output = out;
  th_db_unref (db);
  return TRUE;
}

int
main (int argc, char **argv)
{
  g_autofree char *out = NULL, *held_list = NULL, *roi_s = NULL, *size_s = NULL;
  g_autofree char *window_s = NULL;
  g_autofree char *background = NULL, *motion_s = NULL, *write_align = NULL;
  g_autofree char *shape_model = NULL;
  gboolean no_landmarks = FALSE;
  g_autoptr (ThLandmarker) main_lm = NULL;
  int held_n = 0, jobs = 2, max_clips = 0, texture_factor = 2;
  double variance = 0.9, smoothing = TH_ANALYSIS_DEFAULT_SMOOTHING;
  gboolean quiet = FALSE;
  GOptionEntry entries[] = {
    { "output", 'o', 0, G_OPTION_ARG_FILENAME, &out, "database to write", "FILE" },
    { "held-out", 0, 0, G_OPTION_ARG_INT, &held_n,
      "hold out N clips (evenly spread) for training", "N" },
    { "held-out-list", 0, 0, G_OPTION_ARG_FILENAME, &held_list,
      "hold out the clip ids listed in FILE (one per line)", "FILE" },
    { "mouth-roi", 0, 0, G_OPTION_ARG_STRING, &roi_s,
      "the mouth (lips) box in the reference frame instead of face finding", "X,Y,W,H" },
    { "mouth-size", 0, 0, G_OPTION_ARG_STRING, &size_s,
      "normalized mouth image size (default: the recording's scale, the window "
      "1.6 mouth widths mapped 1:1)", "WxH" },
    { "window", 0, 0, G_OPTION_ARG_STRING, &window_s,
      "the normalized window (what the compositor pastes) in mouth widths, width or "
      "width x height (default 1.6x1.2)", "W[xH]" },
    { "smooth-placements", 0, 0, G_OPTION_ARG_DOUBLE, &smoothing,
      "smooth each clip's placements over time by a Gaussian of this many frames before "
      "the mouths are cut out (default 2; 0: not; docs/realism.md has the figures)", "SIGMA" },
    { "jobs", 'j', 0, G_OPTION_ARG_INT, &jobs, "clips analysed at once (default 2)", "N" },
    { "background", 0, 0, G_OPTION_ARG_STRING, &background,
      "clip(s) whose frames become the background track (comma-separated; default the "
      "most typical (lips over cheeks sharpness) of the long silent runs with the mouth closed)", "ID[,ID...]" },
    { "shape-model", 0, 0, G_OPTION_ARG_FILENAME, &shape_model,
      "dlib 68-point shape predictor (default $TH_DLIB_SHAPE_MODEL or Debian "
      "libdlib-data's)", "FILE" },
    { "no-landmarks", 0, 0, G_OPTION_ARG_NONE, &no_landmarks,
      "measure the lips on the mouth image (darkness threshold) instead of landmarks", NULL },
    { "motion", 0, 0, G_OPTION_ARG_STRING, &motion_s,
      "head motion model: euclidean (default), affine, translation", "MODEL" },
    { "variance", 0, 0, G_OPTION_ARG_DOUBLE, &variance,
      "fraction of the texture variance the PCA keeps (default 0.9)", "F" },
    { "texture-factor", 0, 0, G_OPTION_ARG_INT, &texture_factor,
      "the PCA's texture vector: mouth luma box-filtered by this factor (default 2)", "N" },
    { "max-clips", 0, 0, G_OPTION_ARG_INT, &max_clips, "analyse the first N clips only", "N" },
    { "write-alignments", 0, 0, G_OPTION_ARG_FILENAME, &write_align,
      "write each clip's phoneme alignment as DIR/ID.TextGrid", "DIR" },
    { "quiet", 'q', 0, G_OPTION_ARG_NONE, &quiet, "no progress line", NULL },
    { NULL }
  };
  g_autoptr (GOptionContext) ctx =
      g_option_context_new ("RECORDINGS_DIR - build a speaker database from recordings");
  g_autoptr (GError) error = NULL;
  g_autoptr (GHashTable) held = NULL, bg = NULL;
  g_autoptr (ThRecordings) recs = NULL;
  g_autoptr (ThAnalysisBuild) b = NULL;
  g_autoptr (GPtrArray) failures = g_ptr_array_new_with_free_func (g_free);
  ThAnalysisOptions opts;
  ThBuildDbFigures fig = { 0 };
  gboolean ok;
  Progress progress = { g_get_monotonic_time (), G_MAXUINT, 0, FALSE };
  gint64 t1;
  int status = 0;

  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 2;
  }
  if (argc != 2 || out == NULL) {
    g_printerr ("usage: th-build-db RECORDINGS_DIR -o speaker.thdb [options] (--help)\n");
    return 2;
  }
  th_analysis_options_init (&opts);
  if (window_s != NULL && !parse_window (window_s, &opts.track.window_scale,
                                         &opts.window_aspect)) {
    g_printerr ("th-build-db: --window wants W or WxH in mouth widths (W 1..4, H 0.5..W), "
                "not %s\n", window_s);
    return 2;
  }
  if (size_s != NULL && !parse_size (size_s, &opts.track.mouth_width,
                                     &opts.track.mouth_height)) {
    g_printerr ("th-build-db: --mouth-size wants WxH in 16..512, not %s\n", size_s);
    return 2;
  }
  if (roi_s != NULL && !parse_roi (roi_s, &opts.roi)) {
    g_printerr ("th-build-db: --mouth-roi wants X,Y,W,H (pixels), not %s\n", roi_s);
    return 2;
  }
  opts.have_roi = roi_s != NULL;
  opts.size_given = size_s != NULL;
  opts.background_given = background != NULL;
  if (!no_landmarks) {
    /* loaded once here (100 MB), so a missing model stops at once; the workers'
     * landmarkers share it */
    main_lm = th_landmarker_new (shape_model, &error);
    if (main_lm == NULL) {
      g_printerr ("th-build-db: %s (or --no-landmarks)\n", error->message);
      return 1;
    }
    opts.shape_model = shape_model ? shape_model : th_landmarks_default_model ();
  }
  if (motion_s != NULL && !parse_motion (motion_s, &opts.track.model)) {
    g_printerr ("th-build-db: --motion is affine, euclidean or translation\n");
    return 2;
  }
  if (jobs < 1 || jobs > 64 || held_n < 0 || !(variance > 0 && variance <= 1) ||
      texture_factor < 1 || texture_factor > 8) {
    g_printerr ("th-build-db: --jobs 1..64, --held-out >= 0, --variance in (0, 1], "
                "--texture-factor 1..8\n");
    return 2;
  }
  opts.texture_factor = (guint) texture_factor;
  opts.variance = variance;
  if (!(smoothing >= 0 && smoothing <= 25)) {
    g_printerr ("th-build-db: --smooth-placements wants 0..25 frames, not %g\n", smoothing);
    return 2;
  }
  opts.placement_smoothing = (float) smoothing;
  if (!th_media_audio_init (&error)) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  if (write_align != NULL && g_mkdir_with_parents (write_align, 0755) != 0) {
    g_printerr ("th-build-db: cannot create %s: %s\n", write_align, g_strerror (errno));
    return 1;
  }

  recs = th_recordings_open (argv[1], &error);
  if (recs == NULL) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  if (recs->transcripts_error != NULL)
    g_printerr ("th-build-db: %s (every clip will fail: transcript missing)\n",
                recs->transcripts_error);
  if (max_clips > 0 && recs->items->len > (guint) max_clips)
    g_ptr_array_set_size (recs->items, max_clips);
  if (recs->items->len == 0) {
    g_printerr ("th-build-db: no recordings in %s\n", argv[1]);
    return 1;
  }
  if (held_list != NULL && (held = read_id_file (held_list, &error)) == NULL) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  if (background != NULL)
    bg = split_ids (background);

  b = th_analysis_build_new (&opts, th_analysis_media_gstreamer (), NULL, recs);
  for (guint i = 0; i < b->n_clips; i++) {
    ThAnalysisClip *c = &b->clips[i];
    c->held_out = held != NULL && g_hash_table_contains (held, c->id);
    c->background = bg != NULL && g_hash_table_contains (bg, c->id);
  }

  /* the reference frame, then every clip on JOBS threads */
  if (!th_analysis_build_find_reference (b, main_lm, failures, &error)) {
    for (guint i = 0; i < failures->len; i++)
      g_printerr ("th-build-db: %s\n", (char *) failures->pdata[i]);
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  for (guint i = 0; i < failures->len; i++)
    g_printerr ("th-build-db: %s\n", (char *) failures->pdata[i]);
  g_print ("reference: %s frame 0, face %.0f,%.0f %.0fx%.0f, mouth %.1f,%.1f %.1fx%.1f (%s)\n",
           b->clips[b->ref_index].id, b->ref_face.x, b->ref_face.y, b->ref_face.w,
           b->ref_face.h, b->ref_mouth.x, b->ref_mouth.y, b->ref_mouth.w, b->ref_mouth.h,
           b->ref_how);
  progress.quiet = quiet;
  ok = th_analysis_build_run (b, (guint) jobs, on_progress, &progress, &error);
  if (!quiet)
    fprintf (stderr, "\n");
  if (!ok) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  fig.analysis_s = (g_get_monotonic_time () - progress.t_start) / 1e6;
  fig.jobs = (guint) jobs;

  /* merged in order; --held-out N: N of the clips that worked, evenly spread */
  th_analysis_build_merge (b, held_list == NULL ? (guint) held_n : 0);
  report_failures_write_alignments (b, write_align);
  if (b->n_ok == 0 || !b->clips[b->ref_index].ok) {
    g_printerr ("th-build-db: %s\n", b->n_ok == 0 ? "no clip could be analysed"
                                                  : "the reference clip failed");
    return 1;
  }

  t1 = g_get_monotonic_time ();
  if (!th_analysis_build_features (b, (guint) jobs, &error)) {
    g_printerr ("th-build-db: %s\n", error->message);
    return 1;
  }
  fig.pca_s = (g_get_monotonic_time () - t1) / 1e6;
  if (!write_database (b, (guint) jobs, out, &fig, &error)) {
    g_printerr ("th-build-db: %s\n", error->message);
    g_clear_error (&error);
    status = 1;
  }
  fig.wall_s = (g_get_monotonic_time () - progress.t_start) / 1e6;
  th_build_db_report (b, &fig);
  return status;
}
