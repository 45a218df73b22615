/* th-avcheck: the acceptance checks of a talking-head video, measured on the output
 * file alone.
 *
 *   th-avcheck out.mp4
 *   th-avcheck out.mp4 --text "Hello, my name is Bob." [--voice V --rate R]
 *   th-avcheck out.mp4 --database speaker.thdb --json
 *
 * (a) Durations. The video's duration is its number of decoded frames times the
 *     frame duration of its caps; the audio's the number of decoded samples over
 *     the rate (16 kHz mono after decoding). Passes when they differ by at most
 *     one frame duration.
 *
 * (b) A/V offset. A mouth-opening signal of the video, one value per frame (the
 *     normalized mouth image of each frame measured with th_mouth_geometry_measure,
 *     in mouth-image pixels), is cross-correlated (th_ncc, Pearson) with the audio
 *     energy envelope, the log RMS of the audio samples of each frame's interval
 *     [k T, (k+1) T) (T the frame duration, floored at -60 dB under the loudest
 *     frame), for lags of -N .. N frames (--max-lag, default 10). The lag of the
 *     maximum is the offset:
 *
 *         offset > 0: the VIDEO LAGS the audio (the mouth moves after the sound),
 *         offset < 0: the video leads the audio (the mouth moves before the sound).
 *
 *     Passes when |offset| <= 1 frame. The fractional offset (parabola through the
 *     peak and its neighbours) and the correlation at the peak are reported too.
 *
 *     The normalized mouth image of each frame comes from one of two sources
 *     (--mouth-source):
 *       track     OpenCV: the face and mouth are found in the first frame (Haar
 *                 cascade, th_mouth_find_face), that frame is the reference, and
 *                 every frame is registered to it (ECC, th_mouth_tracker_process),
 *                 as the analysis (th-build-db) does on recordings. Needs nothing
 *                 but the file.
 *       database  the documented fallback when --database is given: each output
 *                 frame is matched to the database background frame it was made
 *                 from (least absolute difference of 4x-subsampled luma outside the
 *                 mouth), and the mouth image is cut out at that background
 *                 frame's stored placement: exactly where mouthcompositor pasted
 *                 the unit.
 *       auto      (default) track; database when the face is not found and
 *                 --database is given.
 *
 * (c) Closed mouth on /p b m/ (with --text). The text is synthesized again with
 *     th_tts_synthesize, exactly as phonemesrc does (same espeak-ng voice built
 *     from --language and --voice, --rate, --pitch; deterministic), giving the
 *     phoneme timing of what the file says. The frames of a bilabial segment are
 *     those whose start time k T lies in it: the frames unitselect targets at the
 *     phoneme (th_timing_sample_frames samples at the frame start). The first and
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
 * Prints a table (or one JSON object with --json). Exit status: 0 when every check
 * passes, 1 when one fails, 2 on bad arguments or an unreadable file.
 */
#include <glib.h>
#include <json-glib/json-glib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "th-db.h"
#include "th-media-audio.h"
#include "th-media-video.h"
#include "th-metrics.h"
#include "th-mouth-features.h"
#include "th-mouth-track.h"
#include "th-timing.h"
#include "th-tts.h"

#define AUDIO_RATE 16000
#define ENVELOPE_FLOOR_DB -60.0
#define BG_STEP 4   /* background matching on every 4th pixel in x and y */

typedef enum { SOURCE_AUTO, SOURCE_TRACK, SOURCE_DATABASE } MouthSource;

typedef struct {
  /* options */
  MouthSource source;
  ThDb *db;
  /* state */
  gboolean started;
  gboolean use_db;          /* the database source is in use */
  guint width, height;
  guint mouth_w, mouth_h;
  ThMouthReference *ref;
  ThMouthTracker *tracker;
  guint lost;               /* frames where ECC did not converge */
  GError *face_error;       /* why the face was not found (auto fell back) */
  /* database matching: subsampled luma of each background frame, the mask */
  guint n_bg, sw, sh;
  guint8 *bg_luma;          /* n_bg * sw * sh */
  guint8 *mask;             /* sw * sh: 1 = compare */
  guint8 *frame_luma;
  guint8 *bg_rgb;
  GArray *bg_indices;
  /* output */
  guint8 *mouth;
  GArray *opening;          /* float per frame */
} VideoRun;

static guint8
luma (const guint8 *p)
{
  return (guint8) ((77 * p[0] + 150 * p[1] + 29 * p[2]) >> 8);
}

static void
subsample_luma (const guint8 *rgb, guint width, guint sw, guint sh, guint8 *out)
{
  for (guint y = 0; y < sh; y++)
    for (guint x = 0; x < sw; x++)
      out[y * sw + x] = luma (rgb + ((gsize) (y * BG_STEP) * width + x * BG_STEP) * 3);
}

/* The background frames of the database, subsampled, and the mask that leaves out
 * every frame's mouth window (enlarged by half its size). */
static gboolean
prepare_database (VideoRun *r, GError **error)
{
  guint bw, bh;
  th_db_background_size (r->db, &bw, &bh);
  r->n_bg = th_db_n_background_frames (r->db);
  if (r->n_bg == 0) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "the database has no background frames");
    return FALSE;
  }
  if (bw != r->width || bh != r->height) {
    g_set_error (error, G_IO_ERROR, G_IO_ERROR_INVALID_DATA,
                 "the database's background is %ux%u, the video %ux%u", bw, bh, r->width,
                 r->height);
    return FALSE;
  }
  r->sw = bw / BG_STEP;
  r->sh = bh / BG_STEP;
  r->bg_luma = g_malloc ((gsize) r->n_bg * r->sw * r->sh);
  r->mask = g_malloc ((gsize) r->sw * r->sh);
  memset (r->mask, 1, (gsize) r->sw * r->sh);
  r->frame_luma = g_malloc ((gsize) r->sw * r->sh);
  r->bg_rgb = g_malloc ((gsize) bw * bh * 3);
  for (guint i = 0; i < r->n_bg; i++) {
    float p[6], x0 = G_MAXFLOAT, y0 = G_MAXFLOAT, x1 = -G_MAXFLOAT, y1 = -G_MAXFLOAT;
    if (!th_db_background_frame (r->db, i, r->bg_rgb, p, error))
      return FALSE;
    subsample_luma (r->bg_rgb, bw, r->sw, r->sh, r->bg_luma + (gsize) i * r->sw * r->sh);
    for (int c = 0; c < 4; c++) {
      float u = (c & 1) ? r->mouth_w : 0, v = (c & 2) ? r->mouth_h : 0, px, py;
      th_affine_apply (p, u, v, &px, &py);
      x0 = MIN (x0, px); x1 = MAX (x1, px); y0 = MIN (y0, py); y1 = MAX (y1, py);
    }
    {
      float mx = 0.5f * (x1 - x0), my = 0.5f * (y1 - y0);
      int sx0 = (int) floorf ((x0 - mx) / BG_STEP), sx1 = (int) ceilf ((x1 + mx) / BG_STEP);
      int sy0 = (int) floorf ((y0 - my) / BG_STEP), sy1 = (int) ceilf ((y1 + my) / BG_STEP);
      for (int y = MAX (sy0, 0); y < MIN (sy1, (int) r->sh); y++)
        for (int x = MAX (sx0, 0); x < MIN (sx1, (int) r->sw); x++)
          r->mask[y * r->sw + x] = 0;
    }
  }
  return TRUE;
}

static guint
match_background (VideoRun *r, const guint8 *rgb)
{
  guint best = 0;
  guint64 best_sad = G_MAXUINT64;
  gsize n = (gsize) r->sw * r->sh;
  subsample_luma (rgb, r->width, r->sw, r->sh, r->frame_luma);
  for (guint i = 0; i < r->n_bg; i++) {
    const guint8 *b = r->bg_luma + i * n;
    guint64 sad = 0;
    for (gsize j = 0; j < n; j++)
      sad += r->mask[j] ? (guint64) ABS ((int) b[j] - (int) r->frame_luma[j]) : 0;
    if (sad < best_sad) {
      best_sad = sad;
      best = i;
    }
  }
  return best;
}

static gboolean
start_tracking (VideoRun *r, const guint8 *rgb, GError **error)
{
  ThMouthTrackParams params;
  ThRect face, mouth;

  if (!th_mouth_find_face (rgb, r->width, r->height, NULL, &face, &mouth, error))
    return FALSE;
  th_mouth_track_params_init (&params);
  params.mouth_width = r->mouth_w;
  params.mouth_height = r->mouth_h;
  r->ref = th_mouth_reference_new (&params, rgb, r->width, r->height, &face, &mouth, error);
  if (r->ref == NULL)
    return FALSE;
  r->tracker = th_mouth_tracker_new (r->ref);
  th_mouth_tracker_start (r->tracker, NULL);
  return TRUE;
}

static gboolean
on_frame (const ThMediaVideoInfo *info, guint index, const guint8 *rgb, gpointer user_data,
          GError **error)
{
  VideoRun *r = user_data;
  ThMouthGeometry g;
  float placement[6];

  if (!r->started) {
    r->started = TRUE;
    r->width = info->width;
    r->height = info->height;
    if (r->source != SOURCE_DATABASE) {
      GError *err = NULL;
      if (!start_tracking (r, rgb, &err)) {
        if (r->source == SOURCE_TRACK || r->db == NULL) {
          g_propagate_prefixed_error (error, err, "mouth tracking: ");
          return FALSE;
        }
        r->face_error = err;
        r->use_db = TRUE;
      }
    } else {
      r->use_db = TRUE;
    }
    if (r->use_db && !prepare_database (r, error))
      return FALSE;
  }

  if (r->use_db) {
    guint i = match_background (r, rgb);
    g_array_append_val (r->bg_indices, i);
    th_db_background_placement (r->db, i, placement);
    if (!th_mouth_extract (rgb, r->width, r->height, placement, r->mouth_w, r->mouth_h,
                           r->mouth, error))
      return FALSE;
  } else {
    GError *err = NULL;
    if (!th_mouth_tracker_process (r->tracker, rgb, r->width, r->height, NULL, placement,
                                   r->mouth, NULL, &err)) {
      if (err->domain == TH_MOUTH_TRACK_ERROR && err->code == TH_MOUTH_TRACK_ERROR_LOST) {
        r->lost++;
        g_clear_error (&err);
      } else {
        g_propagate_error (error, err);
        return FALSE;
      }
    }
  }
  th_mouth_geometry_measure (r->mouth, r->mouth_w, r->mouth_h, NULL, &g);
  g_array_append_val (r->opening, g.opening);
  (void) index;
  return TRUE;
}

static void
video_run_clear (VideoRun *r)
{
  if (r->tracker)
    th_mouth_tracker_free (r->tracker);
  if (r->ref)
    th_mouth_reference_unref (r->ref);
  g_clear_error (&r->face_error);
  g_free (r->bg_luma);
  g_free (r->mask);
  g_free (r->frame_luma);
  g_free (r->bg_rgb);
  g_free (r->mouth);
  if (r->opening)
    g_array_unref (r->opening);
  if (r->bg_indices)
    g_array_unref (r->bg_indices);
}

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
    /* the frames whose start time lies in [start, start + duration) */
    for (guint k = 0; k < n_frames; k++) {
      gint64 t = th_frame_time (k, fps_n, fps_d);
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

int
main (int argc, char **argv)
{
  g_autofree char *text = NULL, *voice = NULL, *language = NULL, *database = NULL;
  g_autofree char *source_s = NULL, *dump = NULL;
  gboolean json = FALSE, all_frames = FALSE;
  int rate = 175, pitch = 50, max_lag = 10;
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
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("OUT.mp4 - acceptance checks of a "
                                                         "talking-head video");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = NULL;
  g_autoptr (ThTiming) timing = NULL;
  VideoRun r = { 0 };
  ThMediaVideoInfo info = { 0 };
  guint n_frames = 0;
  g_autofree float *samples = NULL, *env = NULL;
  gsize n_samples = 0;
  double video_s, audio_s, frame_s, diff_frames, peak = 0.0, frac_offset = 0.0;
  double curve[2 * 64 + 1];
  int lag = 0, n_lags;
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
      !(min_closed >= 0 && min_closed <= 1) || rate < 1 || pitch < 0 || pitch > 99) {
    g_printerr ("th-avcheck: --max-lag 1..64, --closed-fraction in (0, 1), --min-closed in "
                "[0, 1], --pitch 0..99\n");
    return 2;
  }
  r.source = SOURCE_AUTO;
  if (source_s != NULL) {
    if (g_str_equal (source_s, "track"))
      r.source = SOURCE_TRACK;
    else if (g_str_equal (source_s, "database"))
      r.source = SOURCE_DATABASE;
    else if (!g_str_equal (source_s, "auto")) {
      g_printerr ("th-avcheck: --mouth-source is auto, track or database\n");
      return 2;
    }
  }
  if (r.source == SOURCE_DATABASE && database == NULL) {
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
  if (!th_media_audio_init (&error)) {
    g_printerr ("th-avcheck: %s\n", error->message);
    return 2;
  }
  r.mouth_w = 64;
  r.mouth_h = 48;
  if (database != NULL) {
    db = th_db_open (database, &error);
    if (db == NULL) {
      g_printerr ("th-avcheck: %s\n", error->message);
      return 2;
    }
    th_db_mouth_size (db, &r.mouth_w, &r.mouth_h);
    r.db = db;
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

  /* (a) the video: frames, and the mouth opening of each */
  r.opening = g_array_new (FALSE, FALSE, sizeof (float));
  r.bg_indices = g_array_new (FALSE, FALSE, sizeof (guint));
  r.mouth = g_malloc ((gsize) r.mouth_w * r.mouth_h * 3);
  if (!th_media_video_foreach (argv[1], on_frame, &r, &info, &n_frames, &error)) {
    g_printerr ("th-avcheck: %s: %s\n", argv[1], error->message);
    video_run_clear (&r);
    return 2;
  }
  if (!th_media_audio_decode_float (argv[1], AUDIO_RATE, &samples, &n_samples, &error)) {
    g_printerr ("th-avcheck: %s: %s\n", argv[1], error->message);
    video_run_clear (&r);
    return 2;
  }
  if (info.fps_n <= 0 || info.fps_d <= 0) {
    g_printerr ("th-avcheck: %s: the video has no frame rate\n", argv[1]);
    video_run_clear (&r);
    return 2;
  }
  frame_s = (double) info.fps_d / info.fps_n;
  video_s = n_frames * frame_s;
  audio_s = (double) n_samples / AUDIO_RATE;
  diff_frames = (audio_s - video_s) / frame_s;
  /* half a sample of rounding: a difference of exactly one frame passes */
  dur_ok = fabs (diff_frames) <= 1.0 + 1e-6;

  /* (b) the audio envelope on the frame grid: log RMS of each frame's samples */
  env = g_new0 (float, n_frames);
  {
    double top = -INFINITY;
    for (guint k = 0; k < n_frames; k++) {
      gsize a = (gsize) llround ((double) k * frame_s * AUDIO_RATE);
      gsize b = (gsize) llround ((double) (k + 1) * frame_s * AUDIO_RATE);
      double sum = 0.0;
      b = MIN (b, n_samples);
      for (gsize i = a; i < b; i++)
        sum += (double) samples[i] * samples[i];
      env[k] = b > a ? (float) (10.0 * log10 (sum / (b - a) + 1e-12)) : -120.f;
      top = MAX (top, env[k]);
    }
    for (guint k = 0; k < n_frames; k++)
      env[k] = (float) MAX (env[k], top + ENVELOPE_FLOOR_DB);
  }
  {
    const float *op = (const float *) r.opening->data;
    n_lags = MIN (max_lag, (int) n_frames / 2);
    peak = th_ncc (env, op, n_frames, (guint) max_lag, &lag);
    /* the whole curve: the correlation of env[i] and op[i + l] */
    for (int l = -n_lags; l <= n_lags; l++) {
      guint off_a = l < 0 ? (guint) -l : 0, off_b = l > 0 ? (guint) l : 0;
      curve[l + n_lags] = th_ncc (env + off_a, op + off_b, n_frames - (guint) abs (l), 0, NULL);
    }
    frac_offset = lag;
    if (lag > -n_lags && lag < n_lags) {
      double ym = curve[lag - 1 + n_lags], y0 = curve[lag + n_lags], yp = curve[lag + 1 + n_lags];
      double den = ym - 2 * y0 + yp;
      if (den < 0)
        frac_offset = lag + 0.5 * (ym - yp) / den;
    }
  }
  off_ok = n_frames >= 4 && abs (lag) <= 1 && peak > 0.0;

  /* (c) closed mouth on /p b m/ */
  if (n_frames > 0) {
    const float *op = (const float *) r.opening->data;
    lo = quantile (op, n_frames, 0.0);
    hi = quantile (op, n_frames, 0.98);
    threshold = closed_px >= 0 ? (float) closed_px : lo + (float) closed_fraction * (hi - lo);
  }
  bil.lo = lo;
  bil.hi = hi;
  if (timing != NULL) {
    if (!check_bilabials (timing, (const float *) r.opening->data, n_frames, info.fps_n,
                          info.fps_d, threshold, all_frames, &bil))
      bil_ok = FALSE;   /* a text without /p b m/ cannot pass this check */
    else
      bil_ok = bil.share + 1e-9 >= min_closed;
  }
  all_ok = dur_ok && off_ok && bil_ok;
  status = all_ok ? 0 : 1;

  if (dump != NULL) {
    GString *csv = g_string_new ("frame,time_s,opening,envelope_db,background,phoneme\n");
    g_autofree guint8 *ph = timing ? th_timing_sample_frames (timing, info.fps_n, info.fps_d,
                                                             n_frames) : NULL;
    for (guint k = 0; k < n_frames; k++)
      g_string_append_printf (csv, "%u,%.3f,%.2f,%.2f,%d,%s\n", k, k * frame_s,
                              g_array_index (r.opening, float, k), env[k],
                              r.use_db ? (int) g_array_index (r.bg_indices, guint, k) : -1,
                              ph ? th_phoneme_name (ph[k]) : "");
    if (!g_file_set_contents (dump, csv->str, (gssize) csv->len, &error)) {
      g_printerr ("th-avcheck: %s\n", error->message);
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
    json_builder_add_int_value (b, info.width);
    json_builder_set_member_name (b, "height");
    json_builder_add_int_value (b, info.height);
    json_builder_set_member_name (b, "fps");
    json_builder_add_double_value (b, (double) info.fps_n / info.fps_d);
    json_builder_set_member_name (b, "video_frames");
    json_builder_add_int_value (b, n_frames);
    json_builder_set_member_name (b, "video_s");
    json_builder_add_double_value (b, video_s);
    json_builder_set_member_name (b, "audio_s");
    json_builder_add_double_value (b, audio_s);
    json_builder_set_member_name (b, "duration_diff_frames");
    json_builder_add_double_value (b, diff_frames);
    json_builder_set_member_name (b, "duration_ok");
    json_builder_add_boolean_value (b, dur_ok);
    json_builder_set_member_name (b, "mouth_source");
    json_builder_add_string_value (b, r.use_db ? "database" : "track");
    json_builder_set_member_name (b, "tracking_lost_frames");
    json_builder_add_int_value (b, r.lost);
    json_builder_set_member_name (b, "offset_frames");
    json_builder_add_int_value (b, lag);
    json_builder_set_member_name (b, "offset_frames_fractional");
    json_builder_add_double_value (b, frac_offset);
    json_builder_set_member_name (b, "offset_ms");
    json_builder_add_double_value (b, frac_offset * frame_s * 1000.0);
    json_builder_set_member_name (b, "offset_sign");
    json_builder_add_string_value (b, "positive: the video lags the audio");
    json_builder_set_member_name (b, "offset_correlation");
    json_builder_add_double_value (b, peak);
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
    printf ("%s: %ux%u, %d/%d fps, %u frames\n", argv[1], info.width, info.height, info.fps_n,
            info.fps_d, n_frames);
    printf ("  mouth images      %s%s%s, %ux%u", r.use_db ? "database placement" : "tracked (Haar + ECC)",
            r.face_error ? " (no face found: " : "", r.face_error ? r.face_error->message : "",
            r.mouth_w, r.mouth_h);
    if (r.face_error)
      printf (")");
    if (!r.use_db)
      printf (", %u frames not converged", r.lost);
    printf ("\n\n");
    printf ("  %-28s %-38s %-18s %s\n", "check", "measured", "acceptance", "result");
    printf ("  %-28s video %.3f s, audio %.3f s, %+.2f fr %-1s %-18s %s\n", "durations",
            video_s, audio_s, diff_frames, "", "|diff| <= 1 frame", pass_str (dur_ok));
    {
      g_autofree char *m = g_strdup_printf ("%+d frames (%+.2f, %+.0f ms), r=%.2f", lag,
                                            frac_offset, frac_offset * frame_s * 1000.0, peak);
      printf ("  %-28s %-38s %-18s %s\n", "A/V offset (+ = video late)", m, "|offset| <= 1 fr",
              pass_str (off_ok));
    }
    if (timing != NULL) {
      g_autofree char *m = g_strdup_printf ("%u/%u = %.1f%% (%u segments)", bil.closed,
                                            bil.frames, 100.0 * bil.share, bil.segments);
      g_autofree char *a = g_strdup_printf (">= %.0f%%", 100.0 * min_closed);
      printf ("  %-28s %-38s %-18s %s\n", "closed mouth on /p b m/", m, a, pass_str (bil_ok));
      printf ("\n  closed: opening <= %.2f px (%s; clip opening lo %.2f, hi %.2f px)\n",
              threshold, closed_px >= 0 ? "--closed-px" : "lo + 15% of (hi - lo)", lo, hi);
      printf ("  /p b m/ frames: start time in the segment, %s; all frames: %u/%u closed\n",
              all_frames ? "first and last included" :
              "first and last of segments of >= 3 frames left out", bil.all_closed,
              bil.all_frames);
      if (bil.open_frames->len > 0) {
        printf ("  open /p b m/ frames:");
        for (guint i = 0; i < bil.open_frames->len; i++) {
          guint k = g_array_index (bil.open_frames, guint, i);
          printf (" %u (%.1f px)", k, g_array_index (r.opening, float, k));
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
  video_run_clear (&r);
  return status;
}
