/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-avcheck: the acceptance checks of a talking-head video, measured on the output
 * file alone.
 *
 *   th-avcheck out.mp4
 *   th-avcheck out.mp4 --text "Hello, my name is Bob." [--voice V --rate R]
 *   th-avcheck out.mp4 --database speaker.thdb --reference RECORDINGS/ --json
 *
 * (a) Durations. The video's duration is its number of decoded frames times the
 *     frame duration of its caps; the audio's the number of decoded samples over
 *     the rate (16 kHz mono after decoding). Passes when they differ by at most
 *     one frame duration.
 *
 * (b) A/V offset. The mouth opening of each frame (th-avcheck-mouth.h: tracked, or
 *     cut out at the database's placement) is cross-correlated with the audio's
 *     amplitude envelope at lags in steps of 1 ms over +-N frames (--max-lag,
 *     default 10), as th-av-offset.h describes. The lag of the peak is the offset:
 *
 *         offset > 0: the VIDEO LAGS the audio (the mouth moves after the sound),
 *         offset < 0: the video leads the audio (the mouth moves before the sound).
 *
 *     A mouth and its sound are not one signal delayed, so the estimate has a lag
 *     of its own even on in-sync recordings of the speaker (about +1 frame on the
 *     synthetic speaker). --reference names such recordings (files, or folders of
 *     them; the first --max-references, default 40): their pooled correlation
 *     curve gives the speaker's own lag, and the offset is then read against it.
 *     Passes when |offset - reference lag| <= 1 frame (|offset| <= 1 frame without
 *     references) and the correlation at the peak is positive. --shift-audio MS
 *     delays the decoded audio first: the estimate must follow a known shift.
 *
 * (c) Closed mouth on /p b m/ (with --text). The text is synthesized again with
 *     th_tts_synthesize, exactly as phonemesrc does (same espeak-ng voice built
 *     from --language and --voice, --rate, --pitch; deterministic), giving the
 *     phoneme timing of what the file says. The frames of a bilabial segment are
 *     those whose middle (k + 1/2) T lies in it: a frame is shown over its whole
 *     interval, and a camera, or the synthetic speaker, records the mouth at its
 *     middle; the database's labels and unitselect's targets are taken there too
 *     (th_timing_sample_frames). The first and
 *     the last frame of each segment are left out when the segment has three or
 *     more frames (--all-frames keeps them): a frame whose 40 ms straddle the
 *     closing or the opening movement shows the lips half way, in any rendering
 *     and in real speech, and the interior frames are those where the closure
 *     itself must show. A frame shows a closed mouth when its opening is at most
 *     the threshold: lo + 0.15 (hi - lo) of the clip's own openings (lo the
 *     minimum, hi the 98th percentile, so one mistracked frame cannot stretch the
 *     range; --closed-fraction), or an absolute number of mouth-image pixels with
 *     --closed-px. Passes when at least 90% of the frames are closed (--min-closed).
 *
 * --plot PNG draws the correlation curves (the file's, and the references' when
 * given) against the lag. Prints a table (or one JSON object with --json). Exit
 * status: 0 when every check passes, 1 when one fails, 2 on bad arguments or an
 * unreadable file.
 */
#include <glib.h>
#include <glib/gstdio.h>
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "th-av-offset.h"
#include "th-avcheck-mouth.h"
#include "th-coarticulation.h"
#include "th-db.h"
#include "th-media-audio.h"
#include "th-plot.h"
#include "th-timing.h"
#include "th-tts.h"

#define AUDIO_RATE 16000

static int
compare_float (gconstpointer a, gconstpointer b)
{
  float x = *(const float *) a, y = *(const float *) b;
  return (x > y) - (x < y);
}

/* The Q-quantile (0..1) of N values (nearest rank). */
static float
quantile (const float *v, guint n, double q)
{
  g_autofree float *s = g_memdup2 (v, n * sizeof (float));
  guint i;
  qsort (s, n, sizeof (float), compare_float);
  i = (guint) lround (q * (n - 1));
  return s[MIN (i, n - 1)];
}

/* The voice phonemesrc speaks with: LANGUAGE+VOICE, VOICE when it holds a '+',
 * LANGUAGE alone without VOICE (gstphonemesrc.c, voice_name_locked). */
static char *
espeak_voice (const char *language, const char *voice)
{
  if (language == NULL || *language == '\0')
    language = "en";
  if (voice == NULL || *voice == '\0')
    return g_strdup (language);
  if (strchr (voice, '+'))
    return g_strdup (voice);
  return g_strconcat (language, "+", voice, NULL);
}

typedef struct {
  guint segments;        /* bilabial segments */
  guint frames;          /* frames counted */
  guint closed;          /* of them closed */
  guint all_frames;      /* frames of the segments with their first and last */
  guint all_closed;
  float threshold;       /* opening at or below which a mouth is closed, px */
  float lo, hi;
  double share;          /* closed / frames */
  GArray *open_frames;   /* indices of the counted frames that were open */
} Bilabial;

static gboolean
is_bilabial (ThPhoneme p)
{
  return p == TH_PH_P || p == TH_PH_B || p == TH_PH_M;
}

static gboolean
check_bilabials (const ThTiming *timing, const float *opening, guint n_frames, int fps_n,
                 int fps_d, float threshold, gboolean keep_edges, Bilabial *out)
{
  out->open_frames = g_array_new (FALSE, FALSE, sizeof (guint));
  for (guint s = 0; s < th_timing_n_segments (timing); s++) {
    const ThSegment *seg = th_timing_segment (timing, s);
    guint first = G_MAXUINT, last = 0;
    if (!is_bilabial (seg->phoneme))
      continue;
    out->segments++;
    /* the frames whose middle lies in [start, start + duration): a frame is shown
     * over its whole interval, and what a camera (or the synthetic speaker,
     * th_coarticulate_frame_time) records in it is the mouth at its middle */
    for (guint k = 0; k < n_frames; k++) {
      gint64 t = th_coarticulate_frame_time (k, fps_n, fps_d);
      if (t >= seg->start + seg->duration)
        break;
      if (t >= seg->start) {
        first = MIN (first, k);
        last = k;
      }
    }
    if (first == G_MAXUINT)
      continue;
    for (guint k = first; k <= last; k++) {
      gboolean closed = opening[k] <= threshold;
      gboolean edge = last - first + 1 >= 3 && (k == first || k == last);
      out->all_frames++;
      out->all_closed += closed;
      if (edge && !keep_edges)
        continue;
      out->frames++;
      out->closed += closed;
      if (!closed)
        g_array_append_val (out->open_frames, k);
    }
  }
  out->threshold = threshold;
  out->share = out->frames ? (double) out->closed / out->frames : 0.0;
  return out->frames > 0;
}

static const char *
pass_str (gboolean ok)
{
  return ok ? "PASS" : "FAIL";
}

/* Decodes PATH's audio; *START_S: where its first sample lies on the video's
 * clock (0 when either stream has no timestamps). */
static gboolean
decode_audio (const char *path, const ThMouthSignal *signal, float **samples, gsize *n_samples,
              double *start_s, GError **error)
{
  gint64 first = -1;
  if (!th_media_audio_decode_timed (path, AUDIO_RATE, TH_MEDIA_AUDIO_F32, (gpointer *) samples,
                                    n_samples, &first, error))
    return FALSE;
  *start_s = first >= 0 && signal->info.first_time >= 0
                 ? (double) (first - signal->info.first_time) / 1e9 : 0.0;
  return TRUE;
}

/* The offset of one in-sync recording: its tracked mouth against its audio. (The
 * video decoder refuses a stream without a fixed frame rate.) */
static gboolean
measure_reference (const char *path, guint mouth_w, guint mouth_h,
                   const ThAvOffsetParams *params, ThAvOffset *offset, GError **error)
{
  ThMouthSignal signal;
  g_autofree float *samples = NULL;
  gsize n_samples = 0;
  double start_s;
  gboolean ok;

  if (!th_mouth_signal_measure (path, TH_MOUTH_SOURCE_TRACK, NULL, mouth_w, mouth_h, &signal,
                                error))
    return FALSE;
  ok = decode_audio (path, &signal, &samples, &n_samples, &start_s, error) &&
       th_av_offset_estimate (signal.opening, signal.n_frames, signal.info.fps_n,
                              signal.info.fps_d, samples, n_samples, AUDIO_RATE, start_s, params,
                              offset, error);
  th_mouth_signal_clear (&signal);
  return ok;
}

static int
sort_paths (gconstpointer a, gconstpointer b)
{
  return g_strcmp0 (*(char *const *) a, *(char *const *) b);
}

static gboolean
is_media_file (const char *name)
{
  static const char *ext[] = { ".mkv", ".mpg", ".mp4", ".webm", ".mov", ".avi", NULL };
  for (int i = 0; ext[i]; i++)
    if (g_str_has_suffix (name, ext[i]))
      return TRUE;
  return FALSE;
}

/* The files named by PATHS: files as given, folders as their media files, sorted. */
static GPtrArray *
reference_files (char **paths, guint max_files, GError **error)
{
  GPtrArray *files = g_ptr_array_new_with_free_func (g_free);
  for (guint i = 0; paths && paths[i] && files->len < max_files; i++) {
    if (g_file_test (paths[i], G_FILE_TEST_IS_DIR)) {
      g_autoptr (GDir) dir = g_dir_open (paths[i], 0, error);
      g_autoptr (GPtrArray) names = g_ptr_array_new_with_free_func (g_free);
      const char *name;
      if (dir == NULL) {
        g_ptr_array_unref (files);
        return NULL;
      }
      while ((name = g_dir_read_name (dir)) != NULL)
        if (is_media_file (name))
          g_ptr_array_add (names, g_build_filename (paths[i], name, NULL));
      g_ptr_array_sort (names, sort_paths);
      for (guint j = 0; j < names->len && files->len < max_files; j++)
        g_ptr_array_add (files, g_strdup (g_ptr_array_index (names, j)));
    } else if (g_file_test (paths[i], G_FILE_TEST_IS_REGULAR)) {
      g_ptr_array_add (files, g_strdup (paths[i]));
    } else {
      g_set_error (error, G_FILE_ERROR, G_FILE_ERROR_NOENT, "--reference %s: no such file",
                   paths[i]);
      g_ptr_array_unref (files);
      return NULL;
    }
  }
  return files;
}

/* The speaker's own lag: the pooled curve of in-sync recordings. A recording that
 * cannot be measured (no face, too short) is reported and left out. */
static gboolean
measure_references (GPtrArray *files, guint mouth_w, guint mouth_h,
                    const ThAvOffsetParams *params, ThAvOffset *pooled, GError **error)
{
  gboolean tty = isatty (fileno (stderr));
  for (guint i = 0; i < files->len; i++) {
    const char *path = g_ptr_array_index (files, i);
    ThAvOffset offset = { 0 };
    g_autoptr (GError) err = NULL;
    gboolean pooled_ok = TRUE;
    if (tty)
      fprintf (stderr, "\rreferences: %u/%u", i + 1, files->len);
    if (!measure_reference (path, mouth_w, mouth_h, params, &offset, &err))
      fprintf (stderr, "%sth-avcheck: reference %s left out: %s\n", tty ? "\n" : "", path,
               err->message);
    else
      pooled_ok = th_av_offset_pool (pooled, &offset, error);
    th_av_offset_clear (&offset);
    if (!pooled_ok)
      return FALSE;
  }
  if (tty && files->len)
    fprintf (stderr, "\n");
  if (pooled->n_clips == 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "none of the %u reference recordings could be measured", files->len);
    return FALSE;
  }
  return TRUE;
}

/* The correlation curves against the lag in frames: the file's red, the
 * references' black, each peak marked. */
static gboolean
plot_curves (const char *path, const ThAvOffset *clip, const ThAvOffset *ref, const char *name,
             GError **error)
{
  static const guint8 red[3] = { 200, 30, 30 }, black[3] = { 0, 0, 0 }, grey[3] = { 170, 170, 170 };
  g_autoptr (ThCanvas) c = th_canvas_new (640, 400);
  g_autofree double *x = g_new (double, clip->n_lags);
  g_autofree char *title = g_strdup_printf ("A-V OFFSET %s", name);
  ThPlotArea a = { 70, 40, 620, 340, 0, 0, 1e9, -1e9 };
  int px0, py0, px1, py1;

  a.xmin = clip->first_lag_s / clip->frame_s;
  a.xmax = (clip->first_lag_s + (clip->n_lags - 1) * clip->step_s) / clip->frame_s;
  for (guint i = 0; i < clip->n_lags; i++) {
    x[i] = (clip->first_lag_s + i * clip->step_s) / clip->frame_s;
    a.ymin = MIN (a.ymin, clip->curve[i]);
    a.ymax = MAX (a.ymax, clip->curve[i]);
    if (ref && ref->curve) {
      a.ymin = MIN (a.ymin, ref->curve[i]);
      a.ymax = MAX (a.ymax, ref->curve[i]);
    }
  }
  th_plot_area_pad (&a, 0.05);
  a.xmin = clip->first_lag_s / clip->frame_s;
  a.xmax = -a.xmin;
  th_plot_axes (c, &a, "LAG FRAMES  + VIDEO LATE", "CORRELATION", title);
  th_plot_map (&a, 0, a.ymin, &px0, &py0);
  th_plot_map (&a, 0, a.ymax, &px1, &py1);
  th_canvas_line (c, px0, py0, px1, py1, grey);
  if (ref && ref->curve) {
    th_plot_polyline (c, &a, x, ref->curve, ref->n_lags, black);
    th_plot_point (c, &a, ref->offset_s / ref->frame_s, ref->peak, 3, black);
    th_canvas_text (c, 80, 360, 2, "BLACK  REFERENCE RECORDINGS", black);
  }
  th_plot_polyline (c, &a, x, clip->curve, clip->n_lags, red);
  th_plot_point (c, &a, clip->offset_s / clip->frame_s, clip->peak, 3, red);
  th_canvas_text (c, 80, 376, 2, "RED  THIS FILE", red);
  return th_canvas_write_png (c, path, error);
}

int
main (int argc, char **argv)
{
  g_autofree char *text = NULL, *voice = NULL, *language = NULL, *database = NULL;
  g_autofree char *source_s = NULL, *dump = NULL, *plot = NULL;
  g_auto (GStrv) references = NULL;
  gboolean json = FALSE, all_frames = FALSE;
  int rate = 175, pitch = 50, max_lag = 10, max_references = 40;
  double shift_audio_ms = 0.0, smooth_s = -1.0, detrend_s = -1.0;
  double closed_fraction = 0.15, closed_px = -1.0, min_closed = 0.9;
  GOptionEntry entries[] = {
    { "text", 't', 0, G_OPTION_ARG_STRING, &text,
      "The text the video says: checks the closed mouth on /p b m/", "TEXT" },
    { "language", 0, 0, G_OPTION_ARG_STRING, &language,
      "espeak-ng language as given to th-say/phonemesrc (default en)", "LANG" },
    { "voice", 0, 0, G_OPTION_ARG_STRING, &voice,
      "espeak-ng voice variant as given to th-say --voice (m3, f2, or en-us+f2)", "V" },
    { "rate", 0, 0, G_OPTION_ARG_INT, &rate, "Speaking rate as given to th-say (175)", "WPM" },
    { "pitch", 0, 0, G_OPTION_ARG_INT, &pitch, "Pitch as phonemesrc's (50)", "0-99" },
    { "database", 'd', 0, G_OPTION_ARG_FILENAME, &database,
      "The speaker database the video was made with (mouth size, placement fallback)", "DB" },
    { "mouth-source", 0, 0, G_OPTION_ARG_STRING, &source_s,
      "Where the mouth images come from: auto (default), track, database", "SRC" },
    { "max-lag", 0, 0, G_OPTION_ARG_INT, &max_lag, "Offsets searched, +-frames (10)", "N" },
    { "reference", 'r', 0, G_OPTION_ARG_FILENAME_ARRAY, &references,
      "In-sync recordings of the speaker (files or folders; repeatable): the offset is read "
      "against their own lag", "PATH" },
    { "max-references", 0, 0, G_OPTION_ARG_INT, &max_references,
      "Recordings used of --reference at most (40)", "N" },
    { "smooth", 0, 0, G_OPTION_ARG_DOUBLE, &smooth_s,
      "Moving average over both signals before correlating, seconds (0.12; 0: off)", "S" },
    { "detrend", 0, 0, G_OPTION_ARG_DOUBLE, &detrend_s,
      "Subtract a moving average of S seconds from both signals (default off)", "S" },
    { "shift-audio", 0, 0, G_OPTION_ARG_DOUBLE, &shift_audio_ms,
      "Delay the decoded audio by MS before measuring (negative: advance): checks that the "
      "offset estimate follows a known shift", "MS" },
    { "closed-fraction", 0, 0, G_OPTION_ARG_DOUBLE, &closed_fraction,
      "Closed: opening <= lo + F (hi - lo) of the clip (0.15)", "F" },
    { "closed-px", 0, 0, G_OPTION_ARG_DOUBLE, &closed_px,
      "Closed: opening <= PX mouth-image pixels (instead of --closed-fraction)", "PX" },
    { "min-closed", 0, 0, G_OPTION_ARG_DOUBLE, &min_closed,
      "Share of /p b m/ frames that must be closed (0.9)", "S" },
    { "all-frames", 0, 0, G_OPTION_ARG_NONE, &all_frames,
      "Count the first and last frame of each /p b m/ segment too", NULL },
    { "json", 0, 0, G_OPTION_ARG_NONE, &json, "One JSON object on stdout", NULL },
    { "dump", 0, 0, G_OPTION_ARG_FILENAME, &dump,
      "Write the per-frame signals (frame, opening, envelope, phoneme) as CSV", "FILE" },
    { "plot", 0, 0, G_OPTION_ARG_FILENAME, &plot,
      "Draw the correlation against the lag (and the references') into a PNG", "PNG" },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("OUT.mp4 - acceptance checks of a "
                                                         "talking-head video");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = NULL;
  g_autoptr (ThTiming) timing = NULL;
  g_autoptr (GPtrArray) ref_files = NULL;
  ThMouthSource source = TH_MOUTH_SOURCE_AUTO;
  ThMouthSignal sig = { 0 };
  ThAvOffsetParams params;
  ThAvOffset offset = { 0 }, ref = { 0 }, model = { 0 };
  guint mouth_w = 64, mouth_h = 48, n_frames;
  g_autofree float *samples = NULL;
  gsize n_samples = 0;
  double video_s, audio_s, frame_s, diff_frames, frac_offset, rel_offset, audio_start_s = 0.0;
  double curve[2 * 64 + 1];
  int lag, n_lags;
  gboolean dur_ok, off_ok, bil_ok = TRUE, all_ok;
  Bilabial bil = { 0 };
  float lo = 0, hi = 0, threshold = 0;
  int status;

  g_option_context_add_main_entries (ctx, entries, NULL);
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("th-avcheck: %s\n", error->message);
    return 2;
  }
  if (argc != 2) {
    g_printerr ("usage: th-avcheck OUT.mp4 [--text TEXT] [--database DB] [--json] (--help)\n");
    return 2;
  }
  if (max_lag < 1 || max_lag > 64 || !(closed_fraction > 0 && closed_fraction < 1) ||
      !(min_closed >= 0 && min_closed <= 1) || rate < 1 || pitch < 0 || pitch > 99 ||
      max_references < 1 || fabs (shift_audio_ms) > 10000) {
    g_printerr ("th-avcheck: --max-lag 1..64, --closed-fraction in (0, 1), --min-closed in "
                "[0, 1], --pitch 0..99, --max-references >= 1, |--shift-audio| <= 10000\n");
    return 2;
  }
  if (source_s != NULL) {
    if (g_str_equal (source_s, "track"))
      source = TH_MOUTH_SOURCE_TRACK;
    else if (g_str_equal (source_s, "database"))
      source = TH_MOUTH_SOURCE_DATABASE;
    else if (!g_str_equal (source_s, "auto")) {
      g_printerr ("th-avcheck: --mouth-source is auto, track or database\n");
      return 2;
    }
  }
  if (source == TH_MOUTH_SOURCE_DATABASE && database == NULL) {
    g_printerr ("th-avcheck: --mouth-source=database needs --database\n");
    return 2;
  }
  if (text != NULL && *g_strstrip (text) == '\0') {
    g_printerr ("th-avcheck: --text is empty\n");
    return 2;
  }
  if (!g_file_test (argv[1], G_FILE_TEST_IS_REGULAR)) {
    g_printerr ("th-avcheck: %s: no such file\n", argv[1]);
    return 2;
  }
  if (references != NULL &&
      (ref_files = reference_files (references, (guint) max_references, &error)) == NULL) {
    g_printerr ("th-avcheck: %s\n", error->message);
    return 2;
  }
  if (!th_media_audio_init (&error)) {
    g_printerr ("th-avcheck: %s\n", error->message);
    return 2;
  }
  if (database != NULL) {
    db = th_db_open (database, &error);
    if (db == NULL) {
      g_printerr ("th-avcheck: %s\n", error->message);
      return 2;
    }
    th_db_mouth_size (db, &mouth_w, &mouth_h);
  }
  if (text != NULL) {
    ThTtsOptions opts = TH_TTS_OPTIONS_INIT;
    g_autofree char *v = espeak_voice (language, voice);
    g_autofree gint16 *speech = NULL;
    gsize n_speech = 0;
    opts.voice = v;
    opts.rate = rate;
    opts.pitch = pitch;
    if (!th_tts_synthesize (&opts, text, &speech, &n_speech, &timing, &error)) {
      g_printerr ("th-avcheck: cannot synthesize the text again: %s\n", error->message);
      return 2;
    }
  }

  /* (a) and (b): the mouth opening of each frame, the audio, the offset */
  th_av_offset_params_init (&params);
  if (!th_mouth_signal_measure (argv[1], source, db, mouth_w, mouth_h, &sig, &error) ||
      !decode_audio (argv[1], &sig, &samples, &n_samples, &audio_start_s, &error)) {
    g_printerr ("th-avcheck: %s: %s\n", argv[1], error->message);
    th_mouth_signal_clear (&sig);
    return 2;
  }
  n_frames = sig.n_frames;
  frame_s = (double) sig.info.fps_d / sig.info.fps_n;
  video_s = n_frames * frame_s;
  audio_s = (double) n_samples / AUDIO_RATE;
  diff_frames = (audio_s - video_s) / frame_s;
  /* half a sample of rounding: a difference of exactly one frame passes */
  dur_ok = fabs (diff_frames) <= 1.0 + 1e-6;

  params.max_lag_s = max_lag * frame_s;
  if (smooth_s >= 0)
    params.smooth_s = smooth_s;
  if (detrend_s >= 0)
    params.detrend_s = detrend_s;
  {
    g_autoptr (GError) err = NULL;
    if (!th_av_offset_estimate (sig.opening, n_frames, sig.info.fps_n, sig.info.fps_d, samples,
                                n_samples, AUDIO_RATE, audio_start_s + shift_audio_ms / 1000.0,
                                &params, &offset, &err)) {
      g_printerr ("th-avcheck: %s: %s\n", argv[1], err->message);
      offset.peak = 0.0;
    }
  }
  if (timing != NULL) {
    /* the text's phonemes through the synthetic speaker's articulation, once a
     * millisecond: the opening a speaker in sync with this audio would show. Fed as
     * a 1 kHz "signal" to the same estimator (the RMS of a smooth positive signal
     * over a frame is its mean), it gives a second, phoneme-based offset. */
    guint64 n_ms = (guint64) ceil (video_s * 1000.0) + 1;
    g_autofree ThArticulators *art = th_coarticulate_frames (timing, 1000, 1, n_ms);
    g_autofree float *predicted = g_new (float, n_ms);
    g_autoptr (GError) err = NULL;
    for (guint64 i = 0; i < n_ms; i++)
      predicted[i] = art[i].v[TH_ART_LIP_OPEN] + 0.5f * art[i].v[TH_ART_JAW];
    if (!th_av_offset_estimate (sig.opening, n_frames, sig.info.fps_n, sig.info.fps_d, predicted,
                                n_ms, 1000, audio_start_s + shift_audio_ms / 1000.0, &params, &model,
                                &err))
      g_printerr ("th-avcheck: the phoneme-based offset: %s\n", err->message);
  }
  if (ref_files != NULL && !measure_references (ref_files, mouth_w, mouth_h, &params, &ref, &error)) {
    g_printerr ("th-avcheck: %s\n", error->message);
    th_av_offset_clear (&offset);
    th_mouth_signal_clear (&sig);
    return 2;
  }
  if (ref.curve != NULL && fabs (ref.frame_s - frame_s) > 1e-9) {
    g_printerr ("th-avcheck: the references are at %.3f fps, the file at %.3f\n",
                1.0 / ref.frame_s, 1.0 / frame_s);
    th_av_offset_clear (&ref);
    th_av_offset_clear (&offset);
    th_mouth_signal_clear (&sig);
    return 2;
  }
  frac_offset = offset.offset_s / frame_s;
  lag = (int) lround (frac_offset);
  rel_offset = frac_offset - (ref.curve ? ref.offset_s / frame_s : 0.0);
  off_ok = offset.curve != NULL && offset.peak > 0.0 && fabs (rel_offset) <= 1.0 + 1e-9;
  n_lags = MIN (max_lag, (int) n_frames / 2);
  for (int l = -n_lags; l <= n_lags; l++) {
    long i = offset.curve ? lround ((l * frame_s - offset.first_lag_s) / offset.step_s) : -1;
    curve[l + n_lags] = i >= 0 && i < (long) offset.n_lags ? offset.curve[i] : 0.0;
  }
  /* (c) closed mouth on /p b m/ */
  if (n_frames > 0) {
    lo = quantile (sig.opening, n_frames, 0.0);
    hi = quantile (sig.opening, n_frames, 0.98);
    threshold = closed_px >= 0 ? (float) closed_px : lo + (float) closed_fraction * (hi - lo);
  }
  bil.lo = lo;
  bil.hi = hi;
  if (timing != NULL) {
    if (!check_bilabials (timing, sig.opening, n_frames, sig.info.fps_n, sig.info.fps_d,
                          threshold, all_frames, &bil))
      bil_ok = FALSE;   /* a text without /p b m/ cannot pass this check */
    else
      bil_ok = bil.share + 1e-9 >= min_closed;
  }
  all_ok = dur_ok && off_ok && bil_ok;
  status = all_ok ? 0 : 1;

  if (plot != NULL && offset.curve != NULL) {
    g_autofree char *name = g_path_get_basename (argv[1]);
    if (!plot_curves (plot, &offset, &ref, name, &error)) {
      g_printerr ("th-avcheck: %s\n", error->message);
      g_clear_error (&error);
      status = 2;
    }
  }
  if (dump != NULL) {
    GString *csv = g_string_new ("frame,time_s,opening,envelope_db,background,phoneme\n");
    g_autofree guint8 *ph = timing ? th_timing_sample_frames (timing, sig.info.fps_n,
                                                             sig.info.fps_d, n_frames) : NULL;
    for (guint k = 0; k < n_frames; k++) {
      /* the RMS envelope of the frame's interval, in dB */
      double t0 = k * frame_s - audio_start_s - shift_audio_ms / 1000.0, t1 = t0 + frame_s;
      gsize a = t0 <= 0 ? 0 : MIN (n_samples, (gsize) llround (t0 * AUDIO_RATE));
      gsize b = t1 <= 0 ? 0 : MIN (n_samples, (gsize) llround (t1 * AUDIO_RATE));
      double sum = 0.0;
      for (gsize i = a; i < b; i++)
        sum += (double) samples[i] * samples[i];
      g_string_append_printf (csv, "%u,%.3f,%.2f,%.2f,%d,%s\n", k, k * frame_s, sig.opening[k],
                              b > a ? 10.0 * log10 (sum / (b - a) + 1e-12) : -120.0,
                              sig.background ? (int) sig.background[k] : -1,
                              ph ? th_phoneme_name (ph[k]) : "");
    }
    if (!g_file_set_contents (dump, csv->str, (gssize) csv->len, &error)) {
      g_printerr ("th-avcheck: %s\n", error->message);
      g_clear_error (&error);
      status = 2;
    }
    g_string_free (csv, TRUE);
  }

  if (json) {
    g_autoptr (JsonBuilder) b = json_builder_new ();
    g_autoptr (JsonGenerator) gen = json_generator_new ();
    g_autoptr (JsonNode) root = NULL;
    g_autofree char *out = NULL;
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "file");
    json_builder_add_string_value (b, argv[1]);
    json_builder_set_member_name (b, "width");
    json_builder_add_int_value (b, sig.info.width);
    json_builder_set_member_name (b, "height");
    json_builder_add_int_value (b, sig.info.height);
    json_builder_set_member_name (b, "fps");
    json_builder_add_double_value (b, (double) sig.info.fps_n / sig.info.fps_d);
    json_builder_set_member_name (b, "video_frames");
    json_builder_add_int_value (b, n_frames);
    json_builder_set_member_name (b, "video_s");
    json_builder_add_double_value (b, video_s);
    json_builder_set_member_name (b, "audio_s");
    json_builder_add_double_value (b, audio_s);
    json_builder_set_member_name (b, "audio_start_ms");
    json_builder_add_double_value (b, audio_start_s * 1000.0);
    json_builder_set_member_name (b, "duration_diff_frames");
    json_builder_add_double_value (b, diff_frames);
    json_builder_set_member_name (b, "duration_ok");
    json_builder_add_boolean_value (b, dur_ok);
    json_builder_set_member_name (b, "mouth_source");
    json_builder_add_string_value (b, sig.used_database ? "database" : "track");
    json_builder_set_member_name (b, "tracking_lost_frames");
    json_builder_add_int_value (b, sig.lost);
    json_builder_set_member_name (b, "offset_frames");
    json_builder_add_int_value (b, lag);
    json_builder_set_member_name (b, "offset_frames_fractional");
    json_builder_add_double_value (b, frac_offset);
    json_builder_set_member_name (b, "offset_ms");
    json_builder_add_double_value (b, frac_offset * frame_s * 1000.0);
    json_builder_set_member_name (b, "offset_sign");
    json_builder_add_string_value (b, "positive: the video lags the audio");
    json_builder_set_member_name (b, "offset_correlation");
    json_builder_add_double_value (b, offset.peak);
    json_builder_set_member_name (b, "offset_second_peak");
    json_builder_add_double_value (b, offset.second);
    json_builder_set_member_name (b, "reference_clips");
    json_builder_add_int_value (b, ref.n_clips);
    if (ref.curve != NULL) {
      json_builder_set_member_name (b, "reference_offset_frames");
      json_builder_add_double_value (b, ref.offset_s / frame_s);
      json_builder_set_member_name (b, "reference_correlation");
      json_builder_add_double_value (b, ref.peak);
    }
    json_builder_set_member_name (b, "offset_vs_reference_frames");
    json_builder_add_double_value (b, rel_offset);
    if (model.curve != NULL) {
      json_builder_set_member_name (b, "phoneme_offset_frames");
      json_builder_add_double_value (b, model.offset_s / frame_s);
      json_builder_set_member_name (b, "phoneme_offset_correlation");
      json_builder_add_double_value (b, model.peak);
    }
    json_builder_set_member_name (b, "offset_ok");
    json_builder_add_boolean_value (b, off_ok);
    json_builder_set_member_name (b, "correlation_by_lag");
    json_builder_begin_array (b);
    for (int l = -n_lags; l <= n_lags; l++)
      json_builder_add_double_value (b, curve[l + n_lags]);
    json_builder_end_array (b);
    json_builder_set_member_name (b, "opening_lo_px");
    json_builder_add_double_value (b, lo);
    json_builder_set_member_name (b, "opening_hi_px");
    json_builder_add_double_value (b, hi);
    json_builder_set_member_name (b, "closed_threshold_px");
    json_builder_add_double_value (b, threshold);
    if (timing != NULL) {
      json_builder_set_member_name (b, "bilabial_segments");
      json_builder_add_int_value (b, bil.segments);
      json_builder_set_member_name (b, "bilabial_frames");
      json_builder_add_int_value (b, bil.frames);
      json_builder_set_member_name (b, "bilabial_closed");
      json_builder_add_int_value (b, bil.closed);
      json_builder_set_member_name (b, "bilabial_closed_share");
      json_builder_add_double_value (b, bil.share);
      json_builder_set_member_name (b, "bilabial_closed_share_all_frames");
      json_builder_add_double_value (b, bil.all_frames ? (double) bil.all_closed / bil.all_frames : 0);
      json_builder_set_member_name (b, "bilabial_ok");
      json_builder_add_boolean_value (b, bil_ok);
    }
    json_builder_set_member_name (b, "pass");
    json_builder_add_boolean_value (b, all_ok);
    json_builder_end_object (b);
    root = json_builder_get_root (b);
    json_generator_set_root (gen, root);
    json_generator_set_pretty (gen, TRUE);
    out = json_generator_to_data (gen, NULL);
    printf ("%s\n", out);
  } else {
    printf ("%s: %ux%u, %d/%d fps, %u frames\n", argv[1], sig.info.width, sig.info.height,
            sig.info.fps_n, sig.info.fps_d, n_frames);
    printf ("  mouth images      %s%s%s, %ux%u",
            sig.used_database ? "database placement" : "tracked (Haar + ECC)",
            sig.face_error ? " (no face found: " : "", sig.face_error ? sig.face_error : "",
            mouth_w, mouth_h);
    if (sig.face_error)
      printf (")");
    if (!sig.used_database)
      printf (", %u frames not converged", sig.lost);
    printf ("\n\n");
    printf ("  %-28s %-38s %-18s %s\n", "check", "measured", "acceptance", "result");
    printf ("  %-28s video %.3f s, audio %.3f s, %+.2f fr %-1s %-18s %s\n", "durations",
            video_s, audio_s, diff_frames, "", "|diff| <= 1 frame", pass_str (dur_ok));
    {
      g_autofree char *m = g_strdup_printf ("%+.2f frames (%+.0f ms), r=%.2f", frac_offset,
                                            frac_offset * frame_s * 1000.0, offset.peak);
      printf ("  %-28s %-38s %-18s %s\n", "A/V offset (+ = video late)", m,
              ref.curve ? "" : "|offset| <= 1 fr", ref.curve ? "" : pass_str (off_ok));
      if (ref.curve) {
        g_autofree char *rm = g_strdup_printf ("%+.2f frames (%u clips, r=%.2f)",
                                               ref.offset_s / frame_s, ref.n_clips, ref.peak);
        g_autofree char *om = g_strdup_printf ("%+.2f frames", rel_offset);
        printf ("  %-28s %-38s\n", "  the recordings' own lag", rm);
        printf ("  %-28s %-38s %-18s %s\n", "  offset against them", om, "|offset| <= 1 fr",
                pass_str (off_ok));
      }
      if (model.curve) {
        g_autofree char *pm = g_strdup_printf ("%+.2f frames (%+.0f ms), r=%.2f",
                                               model.offset_s / frame_s, model.offset_s * 1000.0,
                                               model.peak);
        printf ("  %-28s %-38s %s\n", "  against the text's phonemes", pm, "(diagnostic)");
      }
    }
    if (timing != NULL) {
      g_autofree char *m = g_strdup_printf ("%u/%u = %.1f%% (%u segments)", bil.closed,
                                            bil.frames, 100.0 * bil.share, bil.segments);
      g_autofree char *a = g_strdup_printf (">= %.0f%%", 100.0 * min_closed);
      printf ("  %-28s %-38s %-18s %s\n", "closed mouth on /p b m/", m, a, pass_str (bil_ok));
      printf ("\n  closed: opening <= %.2f px (%s; clip opening lo %.2f, hi %.2f px)\n",
              threshold, closed_px >= 0 ? "--closed-px" : "lo + 15% of (hi - lo)", lo, hi);
      printf ("  /p b m/ frames: middle in the segment, %s; all frames: %u/%u closed\n",
              all_frames ? "first and last included" :
              "first and last of segments of >= 3 frames left out", bil.all_closed,
              bil.all_frames);
      if (bil.open_frames->len > 0) {
        printf ("  open /p b m/ frames:");
        for (guint i = 0; i < bil.open_frames->len; i++) {
          guint k = g_array_index (bil.open_frames, guint, i);
          printf (" %u (%.1f px)", k, sig.opening[k]);
        }
        printf ("\n");
      }
    }
    printf ("\n  correlation by lag (video shifted by the lag against the audio):\n  ");
    for (int l = -n_lags; l <= n_lags; l++)
      printf (" %+d:%.2f", l, curve[l + n_lags]);
    printf ("\n\n%s\n", all_ok ? "all checks pass" : "a check fails");
  }
  if (bil.open_frames)
    g_array_unref (bil.open_frames);
  th_av_offset_clear (&offset);
  th_av_offset_clear (&ref);
  th_av_offset_clear (&model);
  th_mouth_signal_clear (&sig);
  return status;
}
