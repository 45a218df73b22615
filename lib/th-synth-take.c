/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-synth-take.c: from a sentence to everything a frame needs. */
#include "th-synth-take.h"

#include <math.h>
#include <string.h>

void
th_synth_voice_for (guint64 seed, guint index, const char *voice, ThTtsOptions *out)
{
  /* one speaker, read on different days: the voice stays, rate and pitch move */
  g_autoptr (GRand) rand = g_rand_new_with_seed_array (
      (const guint32[]) { (guint32) seed, (guint32) (seed >> 32), index, 0x5eed }, 4);
  out->voice = voice ? voice : "en-us+m3";
  out->rate = g_rand_int_range (rand, 150, 196);
  out->pitch = g_rand_int_range (rand, 34, 62);
  out->range = g_rand_int_range (rand, 35, 70);
}

static gint64
lead_ns (gsize samples)
{
  return ((gint64) samples * TH_SECOND + th_tts_sample_rate () / 2) / th_tts_sample_rate ();
}

/* TIMING later by LEAD samples of rest: a pause first, then the speech. */
static ThTiming *
shift_timing (const ThTiming *timing, gsize lead, GError **error)
{
  g_autoptr (ThTiming) t = th_timing_new (timing->kind, timing->alphabet);
  gint64 d = lead_ns (lead);

  t->sample_rate = timing->sample_rate;
  t->text = g_strdup (timing->text);
  if (!th_timing_append (t, 0, d, "_", TH_SEGMENT_PAUSE, error))
    return NULL;
  for (guint i = 0; i < th_timing_n_segments (timing); i++) {
    const ThSegment *s = th_timing_segment (timing, i);
    /* the tail of the lead-in and espeak's own lead-in are one pause */
    gint64 start = s->start + d, dur = s->duration;
    if (!th_timing_append (t, start, dur, s->symbol, s->flags, error))
      return NULL;
  }
  for (guint i = 0; i < timing->words->len; i++) {
    const ThSegment *w = &g_array_index (timing->words, ThSegment, i);
    if (!th_timing_append_word (t, w->start + d, w->duration, w->symbol, error))
      return NULL;
  }
  for (guint i = 0; i < timing->events->len; i++) {
    const ThTimingEvent *e = &g_array_index (timing->events, ThTimingEvent, i);
    th_timing_add_event (t, e->type, e->sample + (gint64) lead, e->text_position, e->id);
  }
  return g_steal_pointer (&t);
}

ThSynthTake *
th_synth_take_new (const char *text, const ThTtsOptions *tts, int fps_n, int fps_d,
                   guint64 seed, GError **error)
{
  g_autoptr (ThSynthTake) take = g_new0 (ThSynthTake, 1);
  gint16 *samples = NULL;
  g_autoptr (ThTiming) spoken = NULL;
  gsize n = 0, padded;
  gint64 end, total;

  g_return_val_if_fail (text != NULL && tts != NULL, NULL);
  g_return_val_if_fail (fps_n > 0 && fps_d > 0, NULL);

  take->text = g_strdup (text);
  take->voice = g_strdup (tts->voice);
  take->tts = *tts;
  take->tts.voice = take->voice;
  take->fps_n = fps_n;
  take->fps_d = fps_d;
  take->seed = seed;
  if (!th_tts_synthesize (&take->tts, text, &samples, &n, &spoken, error))
    return NULL;
  take->timing = shift_timing (spoken, TH_SYNTH_LEAD_SAMPLES, error);
  if (take->timing == NULL) {
    g_free (samples);
    return NULL;
  }

  /* a rest after the speech, then up to a whole frame: the video has exactly
   * as many frames as the audio lasts */
  end = (gint64) (n + TH_SYNTH_LEAD_SAMPLES) * TH_SECOND / th_tts_sample_rate ();
  take->n_frames = th_frame_count (end + TH_SYNTH_TAIL, fps_n, fps_d);
  total = th_frame_time (take->n_frames, fps_n, fps_d);
  padded = (gsize) ((total * th_tts_sample_rate () + TH_SECOND / 2) / TH_SECOND);
  take->samples = g_new0 (gint16, padded);
  memcpy (take->samples + TH_SYNTH_LEAD_SAMPLES, samples,
          MIN (n, padded - TH_SYNTH_LEAD_SAMPLES) * sizeof (gint16));
  take->n_samples = padded;
  g_free (samples);
  {
    gint64 last = th_timing_end (take->timing);
    if (total > last &&
        !th_timing_append (take->timing, last, total - last, "_", TH_SEGMENT_PAUSE, error))
      return NULL;
  }

  take->frame_phonemes = th_timing_sample_frames (take->timing, fps_n, fps_d, take->n_frames);
  take->art = th_coarticulate_frames (take->timing, fps_n, fps_d, take->n_frames);
  take->motion = th_head_motion_new (seed, total);
  return g_steal_pointer (&take);
}

void
th_synth_take_free (ThSynthTake *take)
{
  if (take == NULL)
    return;
  g_free (take->text);
  g_free (take->voice);
  g_free (take->samples);
  th_timing_free (take->timing);
  g_free (take->frame_phonemes);
  g_free (take->art);
  th_head_motion_free (take->motion);
  g_free (take);
}

void
th_synth_take_frame (const ThSynthTake *take, guint64 i, ThFaceState *state, ThHeadPose *pose)
{
  g_return_if_fail (take != NULL && i < take->n_frames);

  state->art = take->art[i];
  th_head_motion_at (take->motion, th_coarticulate_frame_time (i, take->fps_n, take->fps_d), pose,
                     &state->blink, &state->brow);
}

guint64
th_synth_hash (guint64 hash, const void *data, gsize len)
{
  const guint8 *p = data;
  for (gsize i = 0; i < len; i++) {
    hash ^= p[i];
    hash *= G_GUINT64_CONSTANT (0x100000001b3);
  }
  return hash;
}

static void
append_floats (GString *s, const char *name, const float *v, guint n)
{
  g_string_append_printf (s, "\"%s\":[", name);
  for (guint i = 0; i < n; i++)
    g_string_append_printf (s, "%s%.2f", i ? "," : "", v[i]);
  g_string_append (s, "]");
}

char *
th_synth_take_truth_json (const ThSynthTake *take, const char *id, guint width,
                          guint height, const ThRenderTruth *truths, guint64 video_hash,
                          guint64 audio_hash)
{
  GString *s = g_string_new (NULL);
  g_autofree char *text = g_strescape (take->text, NULL);

  g_string_append_printf (s,
      "{\n\"id\":\"%s\",\"text\":\"%s\",\"voice\":\"%s\",\"rate\":%d,\"pitch\":%d,"
      "\"range\":%d,\"seed\":%" G_GUINT64_FORMAT ",\n\"width\":%u,\"height\":%u,"
      "\"fps\":[%d,%d],\"n_frames\":%" G_GUINT64_FORMAT ",\"sample_rate\":%u,"
      "\"n_samples\":%" G_GSIZE_FORMAT ",\"video_hash\":\"%016" G_GINT64_MODIFIER "x\","
      "\"audio_hash\":\"%016" G_GINT64_MODIFIER "x\",\n\"frames\":[\n",
      id, text, take->tts.voice, take->tts.rate, take->tts.pitch, take->tts.range,
      take->seed, width, height, take->fps_n, take->fps_d, take->n_frames,
      th_tts_sample_rate (), take->n_samples, video_hash, audio_hash);
  for (guint64 i = 0; i < take->n_frames; i++) {
    const ThRenderTruth *t = &truths[i];
    const float *a = take->art[i].v;
    ThFaceState st;
    ThHeadPose pose;
    guint open_px = t->cavity_px + t->teeth_px + t->tongue_px;
    float pose_v[6], art_v[TH_N_ARTICULATORS];

    th_synth_take_frame (take, i, &st, &pose);
    pose_v[0] = pose.yaw; pose_v[1] = pose.pitch; pose_v[2] = pose.roll;
    pose_v[3] = pose.tx; pose_v[4] = pose.ty; pose_v[5] = pose.tz;
    memcpy (art_v, a, sizeof art_v);
    g_string_append_printf (s,
        "{\"frame\":%" G_GUINT64_FORMAT ",\"time\":%.4f,\"articulation_time\":%.4f,"
        "\"phoneme\":\"%s\",\"viseme\":\"%s\","
        "\"jaw\":%.3f,\"jaw_deg\":%.2f,\"lip_opening\":%.3f,\"lip_gap_cm\":%.3f,"
        "\"width\":%.3f,\"mouth_width_cm\":%.3f,\"protrusion\":%.3f,\"protrusion_cm\":%.3f,"
        "\"teeth\":%.3f,\"tongue\":%.3f,\"teeth_px\":%u,\"tongue_px\":%u,\"cavity_px\":%u,"
        "\"lips_px\":%u,\"blink\":%.2f,",
        i, (double) th_frame_time (i, take->fps_n, take->fps_d) / TH_SECOND,
        (double) th_coarticulate_frame_time (i, take->fps_n, take->fps_d) / TH_SECOND,
        th_phoneme_name (take->frame_phonemes[i]),
        th_viseme_name (th_phoneme_viseme (take->frame_phonemes[i])),
        a[TH_ART_JAW], t->face.jaw_deg, a[TH_ART_LIP_OPEN], t->face.lip_gap,
        a[TH_ART_WIDTH], t->face.mouth_width, a[TH_ART_ROUND], t->face.protrusion,
        open_px ? (double) t->teeth_px / open_px : 0.0,
        open_px ? (double) t->tongue_px / open_px : 0.0,
        t->teeth_px, t->tongue_px, t->cavity_px, t->lips_px, st.blink);
    append_floats (s, "articulators", art_v, TH_N_ARTICULATORS);
    g_string_append (s, ",");
    append_floats (s, "head_pose", pose_v, 6);
    g_string_append (s, ",");
    append_floats (s, "mouth_centre", t->mouth_centre_px, 2);
    g_string_append (s, ",");
    g_string_append_printf (s, "\"mouth_affine\":[%.4f,%.4f,%.2f,%.4f,%.4f,%.2f],",
                            t->mouth_affine[0], t->mouth_affine[1], t->mouth_affine[2],
                            t->mouth_affine[3], t->mouth_affine[4], t->mouth_affine[5]);
    append_floats (s, "mouth_bbox", t->mouth_bbox, 4);
    g_string_append_printf (s, "}%s\n", i + 1 < take->n_frames ? "," : "");
  }
  g_string_append (s, "],\n\"articulators\":[");
  for (int k = 0; k < TH_N_ARTICULATORS; k++)
    g_string_append_printf (s, "%s\"%s\"", k ? "," : "", th_articulator_name (k));
  g_string_append (s, "],\"head_pose\":[\"yaw_deg\",\"pitch_deg\",\"roll_deg\",\"tx_cm\",\"ty_cm\",\"tz_cm\"]\n}\n");
  return g_string_free (s, FALSE);
}
