/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstunitselect.c: the unit-selection element. */

/**
 * SECTION:element-unitselect
 * @title: unitselect
 *
 * unitselect turns a phoneme stream (application/x-th-phonemes, from phonemesrc or
 * any element that reads phoneme timings) into one mouth unit of a speaker
 * database per output video frame (application/x-th-mouth-units), on an exact
 * frame grid at the frame rate negotiated downstream (25/1 by default). It runs the
 * incremental Viterbi search of the paper "Realistic Facial Animation System for
 * Interactive Services" (target cost eq. 1, concatenation cost eq. 2) with a
 * bounded lookahead: frame t is decided when the phonemes of frame
 * t + #GstThUnitSelect:lookahead + #GstThUnitSelect:n have arrived (n, or 2 if more,
 * with the trajectory term #GstThUnitSelect:wtraj on), so the element adds that many
 * frames of latency, and half a frame, which it reports in the LATENCY query. Each frame is targeted with the phoneme at its middle, where the
 * database's images were labelled: a frame is shown over its whole interval.
 *
 * The cost weights default to those trained into the database (th-train --store),
 * where it has them, for every property the application does not set. The output
 * frame rate is the database's: downstream caps that force another rate are a
 * negotiation error (a random table takes any rate, 25/1 by default).
 *
 * A source that knows each utterance's phonemes all at once (phonemesrc from text
 * or a timing file) says so in its caps (`utterances=whole`), sends them ahead of
 * their time and closes each utterance with the custom downstream event
 * `th-utterance-complete` (lib/th-stream.h). unitselect then decides nothing
 * before that event and searches the utterance whole: the result is the batch
 * search's (no lookahead bound), its units go out at once, ahead of their time,
 * and the element's own latency is only the half frame. Put a queue between the
 * source and unitselect (the talkinghead bin has one): pushing an utterance's
 * units blocks until the compositor takes them.
 *
 * Each GAP event ends an utterance: the remaining frames are decided by a full
 * traceback and the frames of the gap get the rest unit (a closed, neutral mouth).
 * So do EOS, a new segment and a timestamp discontinuity. A flush (barge-in)
 * drops the undecided frames and starts afresh.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 phonemesrc text="Hello world" name=s s.phonemes ! queue ! unitselect database=random:10000 ! fakesink dump=true s.audio ! queue ! fakesink
 * ]| Speaks with espeak-ng and selects units from a random 10 000-unit table (the
 * queues matter: phonemesrc feeds both branches from one thread, and unitselect
 * holds frames back for its lookahead).
 * |[
 * gst-launch-1.0 phonemesrc location=speech.TextGrid name=s s.phonemes ! unitselect database=speaker.thdb lookahead=4 ! fakesink s.audio ! fakesink
 * ]| Phoneme timings from a Praat TextGrid (the audio pad only ends at once), a short
 * lookahead for live use.
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstunitselect.h"

#include <string.h>

#include "th-db.h"
#include "th-search.h"
#include "th-trajectory.h"
#include "th-stream.h"
#include "th-timing.h"
#include "gstthdatabase.h"
#include "th-units-open.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_unit_select_debug);
#define GST_CAT_DEFAULT gst_th_unit_select_debug

#define DEFAULT_DATABASE NULL
#define DEFAULT_CANDIDATES 200
#define DEFAULT_LOOKAHEAD 8
#define DEFAULT_FPS_N 25
#define DEFAULT_FPS_D 1

enum {
  PROP_0,
  PROP_DATABASE,
  PROP_WTC,
  PROP_WCC,
  PROP_WCCF,
  PROP_WCCG,
  PROP_WTRAJ,
  PROP_N,
  PROP_BETA1,
  PROP_BETA2,
  PROP_P,
  PROP_CANDIDATES,
  PROP_LOOKAHEAD,
};

struct _GstThUnitSelect {
  GstElement parent;

  GstPad *sinkpad, *srcpad;

  /* properties, protected by the object lock */
  char *database;
  ThCostParams params;
  guint candidates;       /* K, 0 = all */
  guint lookahead;        /* L, frames */
  gboolean params_dirty;  /* a search parameter changed: rebuild at the next utterance */
  gboolean whole;         /* the caps say utterances=whole (written by the streaming thread) */
  gboolean have_caps;     /* whole is known from the caps */
  gint reported_whole;    /* whole as the last LATENCY answer assumed it, -1: none yet */
  guint explicit_props;   /* 1 << PROP_* of the parameters the application set */

  /* streaming thread only */
  ThUnitTable *table;
  ThSearch *search;
  ThAlphabet alphabet;    /* of the incoming symbols, from the caps */
  gint fps_n, fps_d;      /* output frame rate */
  gint db_fps_n, db_fps_d; /* the database's frame rate (0/1 for random tables) */
  GstSegment segment;
  gboolean have_position;
  guint64 next_frame;     /* next frame to target, on the grid i * fps_d / fps_n s */
  GstClockTime stream_end; /* the end of the last phoneme or gap received */
  gboolean in_utterance;
  guint64 utterance_start; /* first frame of the current utterance */
  guint64 pending_out;    /* next frame to push */
  gint64 last_unit;       /* unit of the previous pushed frame, -1 after rest/start */
  GHashTable *unknown_symbols; /* warned about once each */
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS (TH_PHONEMES_CAPS_NAME));

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS (TH_MOUTH_UNITS_CAPS_NAME ", framerate = (fraction) [ 1/1, 240/1 ]"));

#define gst_th_unit_select_parent_class parent_class
G_DEFINE_TYPE (GstThUnitSelect, gst_th_unit_select, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (unitselect, "unitselect", GST_RANK_NONE,
    GST_TYPE_TH_UNIT_SELECT,
    GST_DEBUG_CATEGORY_INIT (gst_th_unit_select_debug, "unitselect", 0,
        "talking-head unit selection"));

/* ---- frame grid ---------------------------------------------------------- */

/* Frames beyond a frame that its scoring reads (th_search_latency_frames without L):
 * n, or the trajectory predictor's reach when that term is on. */
static guint
context_frames (const ThCostParams *params)
{
  return params->wtraj > 0.f ? MAX (params->n, TH_TRAJECTORY_REACH) : params->n;
}

static GstClockTime
frame_time (GstThUnitSelect *self, guint64 frame)
{
  return gst_util_uint64_scale (frame, (guint64) self->fps_d * GST_SECOND, self->fps_n);
}

/* The first frame whose start is at or after T. */
static guint64
frame_at_or_after (GstThUnitSelect *self, GstClockTime t)
{
  return gst_util_uint64_scale_ceil (t, self->fps_n, (guint64) self->fps_d * GST_SECOND);
}

/* Frames are targeted at their middle: frame k is shown over [k T, (k+1) T), and
 * the database's images show the mouth at their frame's middle too (a camera's
 * exposure, th_coarticulate_frame_time). Input times are moved half a frame earlier
 * and then sampled at frame starts. */
static GstClockTime
target_time (GstThUnitSelect *self, GstClockTime t)
{
  GstClockTime half = frame_time (self, 1) / 2;
  return t > half ? t - half : 0;
}

/* ---- output -------------------------------------------------------------- */

static GstFlowReturn
push_record (GstThUnitSelect *self, guint64 frame, const ThMouthUnitRecord *record)
{
  GstBuffer *buf = gst_buffer_new_memdup (record, sizeof (*record));

  GST_LOG_OBJECT (self, "frame %" G_GUINT64_FORMAT ": unit %u (sequence %u frame %u), %s",
                  frame, record->unit, record->sequence, record->frame,
                  th_phoneme_name ((ThPhoneme) record->phoneme));

  GST_BUFFER_PTS (buf) = frame_time (self, frame);
  GST_BUFFER_DURATION (buf) = frame_time (self, frame + 1) - GST_BUFFER_PTS (buf);
  GST_BUFFER_OFFSET (buf) = frame;
  GST_BUFFER_OFFSET_END (buf) = frame + 1;
  if (record->flags & TH_MOUTH_UNIT_UTTERANCE_START)
    GST_BUFFER_FLAG_SET (buf, GST_BUFFER_FLAG_DISCONT);
  self->pending_out = frame + 1;
  return gst_pad_push (self->srcpad, buf);
}

static GstFlowReturn
push_rest (GstThUnitSelect *self, guint64 frame)
{
  ThMouthUnitRecord r = { .unit = TH_UNIT_REST, .phoneme = TH_PH_SIL,
                          .flags = TH_MOUTH_UNIT_REST };
  self->last_unit = -1;
  return push_record (self, frame, &r);
}

/* Pushes the decisions the search has made. */
static GstFlowReturn
drain_decisions (GstThUnitSelect *self)
{
  GstFlowReturn ret = GST_FLOW_OK;
  ThDecision d;

  while (ret == GST_FLOW_OK && th_search_pop (self->search, &d)) {
    const ThUnit *unit = th_unit_table_unit (self->table, d.unit);
    ThMouthUnitRecord r = {
      .unit = d.unit,
      .sequence = unit->sequence,
      .frame = unit->frame,
      .phoneme = unit->phoneme,
      .target_cost = d.tc,
      .concat_cost = self->params.wccf * d.vc + self->params.wccg * d.sc,
      .flags = d.frame == 0 ? TH_MOUTH_UNIT_UTTERANCE_START : 0,
    };
    self->last_unit = d.unit;
    ret = push_record (self, self->utterance_start + d.frame, &r);
  }
  return ret;
}

/* Rebuilds the search when a property changed; called between utterances. */
static gboolean
ensure_search (GstThUnitSelect *self)
{
  ThCostParams params;
  guint k, lag;
  gboolean dirty;
  GError *error = NULL;
  ThSearch *search;

  GST_OBJECT_LOCK (self);
  params = self->params;
  k = self->candidates;
  /* whole utterances: no bound, nothing is decided before the utterance is complete */
  lag = self->whole ? G_MAXUINT : self->lookahead;
  dirty = self->params_dirty;
  self->params_dirty = FALSE;
  GST_OBJECT_UNLOCK (self);

  if (self->search && !dirty)
    return TRUE;
  search = th_search_new (self->table, &params, k, lag, &error);
  if (!search) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("Invalid unit-selection parameters"),
                       ("%s", error->message));
    g_error_free (error);
    return FALSE;
  }
  if (self->search)
    th_search_free (self->search);
  self->search = search;
  return TRUE;
}

/* Ends the utterance: every remaining frame decided by a full traceback. */
static GstFlowReturn
end_utterance (GstThUnitSelect *self)
{
  if (!self->in_utterance)
    return GST_FLOW_OK;
  self->in_utterance = FALSE;
  th_search_finish (self->search);
  return drain_decisions (self);
}

/* Rest units for the frames before END (a gap). */
static GstFlowReturn
fill_rest (GstThUnitSelect *self, GstClockTime end)
{
  GstFlowReturn ret = GST_FLOW_OK;
  while (ret == GST_FLOW_OK && frame_time (self, self->next_frame) < end)
    ret = push_rest (self, self->next_frame++);
  return ret;
}

static ThPhoneme
map_symbol (GstThUnitSelect *self, const ThPhonemeRecord *rec)
{
  gboolean known;
  ThPhoneme ph;

  if (rec->flags & TH_SEGMENT_PAUSE)
    return TH_PH_SIL;
  ph = th_phoneme_lookup_fallback (self->alphabet, rec->symbol, &known);
  if (!known && !g_hash_table_contains (self->unknown_symbols, rec->symbol)) {
    g_hash_table_add (self->unknown_symbols, g_strdup (rec->symbol));
    GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("Unknown phoneme \"%s\"", rec->symbol),
                         ("No mapping from %s; it is shown as a neutral, half-open mouth (schwa)",
                          th_alphabet_name (self->alphabet)));
  }
  return ph;
}

static GstFlowReturn
gst_th_unit_select_chain (GstPad *pad, GstObject *parent, GstBuffer *buf)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (parent);
  GstFlowReturn ret = GST_FLOW_OK;
  ThPhonemeRecord rec = { 0 };
  GstClockTime start, end, raw_end;
  ThPhoneme ph;

  if (!GST_BUFFER_PTS_IS_VALID (buf)) {
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Malformed phoneme buffer: no timestamp"), (NULL));
    gst_buffer_unref (buf);
    return GST_FLOW_ERROR;
  }
  {
    GstMapInfo map = GST_MAP_INFO_INIT;
    GError *error = NULL;
    gboolean ok = gst_buffer_map (buf, &map, GST_MAP_READ);
    ok = ok && th_phoneme_record_read (map.data, map.size, &rec, &error);
    if (map.memory != NULL)
      gst_buffer_unmap (buf, &map);
    if (!ok) {
      GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Malformed phoneme buffer: %s",
                         error ? error->message : "cannot map it"), (NULL));
      g_clear_error (&error);
      gst_buffer_unref (buf);
      return GST_FLOW_ERROR;
    }
  }
  start = GST_BUFFER_PTS (buf);
  /* without a duration a phoneme lasts one frame */
  end = start + (GST_BUFFER_DURATION_IS_VALID (buf) ? GST_BUFFER_DURATION (buf)
                                                    : frame_time (self, 1));
  ph = map_symbol (self, &rec);
  raw_end = end;
  start = target_time (self, start);
  end = target_time (self, end);

  /* a jump back in time, or a flagged discontinuity, ends the utterance */
  if (self->have_position && (GST_BUFFER_IS_DISCONT (buf)
                              || start + frame_time (self, 1) < frame_time (self, self->next_frame))) {
    ret = end_utterance (self);
    if (start < frame_time (self, self->next_frame)) {
      self->next_frame = frame_at_or_after (self, start);
      self->stream_end = raw_end;
    }
  }
  self->stream_end = MAX (self->stream_end, raw_end);
  if (!self->have_position) {
    self->next_frame = frame_at_or_after (self, start);
    self->have_position = TRUE;
  }
  gst_buffer_unref (buf);

  while (ret == GST_FLOW_OK && frame_time (self, self->next_frame) < end) {
    GstClockTime t = frame_time (self, self->next_frame);
    if (!self->in_utterance) {
      if (t < start || ph == TH_PH_SIL) {
        /* silence before the utterance's first sound */
        ret = push_rest (self, self->next_frame++);
        continue;
      }
      if (!ensure_search (self))
        return GST_FLOW_ERROR;
      self->in_utterance = TRUE;
      self->utterance_start = self->next_frame;
    }
    /* inside an utterance, a hole between phonemes is a pause */
    th_search_push (self->search, t < start ? TH_PH_SIL : ph);
    self->next_frame++;
    /* a whole utterance goes out when it is complete (th-utterance-complete): the
     * frames the search could fix early would block the source's thread
     * downstream while it still has phonemes of the utterance to send */
    if (!self->whole)
      ret = drain_decisions (self);
  }
  return ret;
}

/* ---- events and queries -------------------------------------------------- */

static gboolean
negotiate_src (GstThUnitSelect *self)
{
  GstCaps *tmpl = gst_pad_get_pad_template_caps (self->srcpad);
  GstCaps *peer = gst_pad_peer_query_caps (self->srcpad, tmpl);
  GstCaps *caps;
  GstStructure *s;
  gboolean ok;

  gst_caps_unref (tmpl);
  if (gst_caps_is_empty (peer)) {
    gst_caps_unref (peer);
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("Downstream accepts no mouth-unit stream"),
                       ("no common caps with %s", TH_MOUTH_UNITS_CAPS_NAME));
    return FALSE;
  }
  caps = gst_caps_truncate (peer);
  caps = gst_caps_make_writable (caps);
  s = gst_caps_get_structure (caps, 0);
  /* the rate the speaker was recorded at (25/1 for a random table) */
  gst_structure_fixate_field_nearest_fraction (s, "framerate",
                                               self->db_fps_n ? self->db_fps_n : DEFAULT_FPS_N,
                                               self->db_fps_n ? self->db_fps_d : DEFAULT_FPS_D);
  caps = gst_caps_fixate (caps);
  gst_structure_get_fraction (gst_caps_get_structure (caps, 0), "framerate", &self->fps_n,
                              &self->fps_d);
  /* a unit is one recorded frame: at another rate the mouth would move too fast
   * or too slow against the speech */
  if (self->db_fps_n
      && (gint64) self->fps_n * self->db_fps_d != (gint64) self->db_fps_n * self->fps_d) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION,
                       ("The speaker database was recorded at %d/%d fps, but downstream wants %d/%d",
                        self->db_fps_n, self->db_fps_d, self->fps_n, self->fps_d),
                       ("use a database recorded at the output rate, or let the rate follow the "
                        "database (no framerate in the caps after unitselect)"));
    gst_caps_unref (caps);
    return FALSE;
  }
  GST_INFO_OBJECT (self, "output %" GST_PTR_FORMAT, caps);
  ok = gst_pad_set_caps (self->srcpad, caps);
  gst_caps_unref (caps);
  return ok;
}

/* Whether CAPS announce whole utterances (lib/th-stream.h). */
static gboolean
caps_whole (const GstCaps *caps)
{
  const char *v;

  if (caps == NULL || gst_caps_is_empty (caps) || gst_caps_is_any (caps))
    return FALSE;
  v = gst_structure_get_string (gst_caps_get_structure (caps, 0), TH_PHONEMES_UTTERANCES_FIELD);
  return g_strcmp0 (v, TH_PHONEMES_UTTERANCES_WHOLE) == 0;
}

static gboolean
set_sink_caps (GstThUnitSelect *self, GstCaps *caps)
{
  const char *alphabet = gst_structure_get_string (gst_caps_get_structure (caps, 0), "alphabet");
  gboolean whole = caps_whole (caps), repost;

  /* the lookahead bound and the latency follow the mode */
  GST_OBJECT_LOCK (self);
  if (whole != self->whole || !self->have_caps)
    self->params_dirty = TRUE;
  self->whole = whole;
  self->have_caps = TRUE;
  repost = self->reported_whole >= 0 && self->reported_whole != whole;
  GST_OBJECT_UNLOCK (self);
  GST_INFO_OBJECT (self, "%s", whole ? "whole utterances: batch search, half a frame of latency"
                                     : "streamed phonemes: bounded lookahead");
  if (repost)
    gst_element_post_message (GST_ELEMENT (self), gst_message_new_latency (GST_OBJECT (self)));

  self->alphabet = TH_ALPHABET_AUTO;
  if (alphabet && !th_alphabet_from_name (alphabet, &self->alphabet)) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("Unknown phoneme alphabet \"%s\"", alphabet),
                       ("known: internal, arpabet, ipa, espeak, sampa, polly, auto"));
    return FALSE;
  }
  return negotiate_src (self);
}

static void
reset_stream (GstThUnitSelect *self)
{
  if (self->search)
    th_search_reset (self->search);
  self->in_utterance = FALSE;
  self->have_position = FALSE;
  self->stream_end = 0;
  self->last_unit = -1;
}

static gboolean
gst_th_unit_select_sink_event (GstPad *pad, GstObject *parent, GstEvent *event)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (parent);

  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_CAPS: {
      GstCaps *caps;
      gboolean ok;
      gst_event_parse_caps (event, &caps);
      ok = set_sink_caps (self, caps);
      gst_event_unref (event);
      return ok;
    }
    case GST_EVENT_SEGMENT: {
      const GstSegment *segment;
      gst_event_parse_segment (event, &segment);
      if (segment->format != GST_FORMAT_TIME) {
        GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Phonemes need a TIME segment"), (NULL));
        gst_event_unref (event);
        return FALSE;
      }
      end_utterance (self);
      self->segment = *segment;
      self->have_position = FALSE;
      self->stream_end = 0;
      break;
    }
    case GST_EVENT_GAP: {
      GstClockTime ts, duration;
      gst_event_parse_gap (event, &ts, &duration);
      end_utterance (self);
      if (!self->have_position) {
        self->next_frame = frame_at_or_after (self, target_time (self, ts));
        self->have_position = TRUE;
      }
      ts += GST_CLOCK_TIME_IS_VALID (duration) ? duration : 0;
      self->stream_end = MAX (self->stream_end, ts);
      fill_rest (self, target_time (self, ts));
      gst_event_unref (event);
      return TRUE;
    }
    case GST_EVENT_EOS:
      /* the frames still undecided go out before EOS, and the last ones, whose
       * middle lies after the last phoneme, at rest */
      end_utterance (self);
      if (self->have_position)
        fill_rest (self, self->stream_end);
      break;
    case GST_EVENT_FLUSH_STOP:
      reset_stream (self);
      break;
    case GST_EVENT_CUSTOM_DOWNSTREAM:
      if (gst_event_has_name (event, TH_UTTERANCE_COMPLETE_EVENT)) {
        /* every phoneme of the utterance is here: decide it whole */
        end_utterance (self);
        gst_event_unref (event);
        return TRUE;
      }
      break;
    default:
      break;
  }
  return gst_pad_event_default (pad, parent, event);
}

static gboolean
gst_th_unit_select_src_query (GstPad *pad, GstObject *parent, GstQuery *query)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (parent);

  if (GST_QUERY_TYPE (query) == GST_QUERY_LATENCY) {
    gboolean live, whole, known;
    GstClockTime min, max, own;
    guint frames;

    if (!gst_pad_peer_query (self->sinkpad, query))
      return FALSE;
    gst_query_parse_latency (query, &live, &min, &max);
    GST_OBJECT_LOCK (self);
    known = self->have_caps;
    whole = self->whole;
    GST_OBJECT_UNLOCK (self);
    if (!known) {
      /* a live pipeline asks before the caps come: what upstream will send */
      GstCaps *peer = gst_pad_peer_query_caps (self->sinkpad, NULL);
      whole = caps_whole (peer);
      gst_caps_unref (peer);
    }
    GST_OBJECT_LOCK (self);
    /* whole utterances come ahead and are decided at once: no frames of lookahead */
    frames = whole ? 0 : self->lookahead + context_frames (&self->params);
    self->reported_whole = whole;
    GST_OBJECT_UNLOCK (self);
    /* and half a frame: a frame is targeted at its middle */
    own = frame_time (self, frames) + frame_time (self, 1) / 2;
    GST_DEBUG_OBJECT (self, "own latency %" GST_TIME_FORMAT " (%u frames%s)", GST_TIME_ARGS (own),
                      frames, whole ? ", whole utterances" : "");
    gst_query_set_latency (query, live, min + own,
                           GST_CLOCK_TIME_IS_VALID (max) ? max + own : GST_CLOCK_TIME_NONE);
    return TRUE;
  }
  return gst_pad_query_default (pad, parent, query);
}

/* ---- state --------------------------------------------------------------- */

/* The weights trained into the database (th-train --store) are the defaults:
 * they replace every parameter the application did not set itself. */
static void
take_database_weights (GstThUnitSelect *self, const ThDb *db)
{
  ThCostParams stored;
  guint explicit_props;
  guint fps_n, fps_d;

  th_db_fps (db, &fps_n, &fps_d);
  self->db_fps_n = fps_n;
  self->db_fps_d = fps_d;
  GST_OBJECT_LOCK (self);
  explicit_props = self->explicit_props;
  if (th_db_get_weights (db, &stored)) {
    GST_INFO_OBJECT (self, "trained weights from the database: wtc %g wcc %g wccf %g wccg %g "
                     "wtraj %g", stored.wtc, stored.wcc, stored.wccf, stored.wccg, stored.wtraj);
#define TAKE(prop, field) \
    if (!(explicit_props & (1u << (prop)))) self->params.field = stored.field
    TAKE (PROP_WTC, wtc);
    TAKE (PROP_WCC, wcc);
    TAKE (PROP_WCCF, wccf);
    TAKE (PROP_WCCG, wccg);
    TAKE (PROP_WTRAJ, wtraj);
    TAKE (PROP_N, n);
    TAKE (PROP_BETA1, beta1);
    TAKE (PROP_BETA2, beta2);
    TAKE (PROP_P, p);
#undef TAKE
  }
  /* the database's feature-group weights k_d, trained or not */
  self->params.n_groups = stored.n_groups;
  memcpy (self->params.k, stored.k, sizeof stored.k);
  GST_OBJECT_UNLOCK (self);
}

/* A database file gives units, weights and frame rate; "random:..." a random
 * table with no recorded rate (any output rate will do). The database is the
 * pipeline's (gstthdatabase.h): opened once, shared with speakersrc and
 * mouthcompositor. A random one that no other element has built is only a unit
 * table here: unitselect draws no mouth images. */
static gboolean
open_database (GstThUnitSelect *self)
{
  GError *error = NULL;
  char *database;
  ThDbName parsed;

  GST_OBJECT_LOCK (self);
  database = g_strdup (self->database);
  GST_OBJECT_UNLOCK (self);
  self->db_fps_n = 0;
  self->db_fps_d = 1;
  if (th_db_name_parse (database, &parsed, &error)) {
    g_autoptr (ThDb) db = gst_th_database_acquire (GST_ELEMENT (self), database, !parsed.random,
                                                   &error);
    if (db)
      self->table = th_db_unit_table (db);
    else if (parsed.random && !error)
      self->table = th_unit_table_open (database, &error);
    if (db && !parsed.random)
      take_database_weights (self, db);
  }
  if (!self->table) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
                       ("Could not open the speaker database: %s", error->message),
                       ("database \"%s\"", database ? database : "(none)"));
    g_error_free (error);
    g_free (database);
    return FALSE;
  }
  g_free (database);
  GST_OBJECT_LOCK (self);
  th_cost_params_resolve (&self->params, self->table);
  self->params_dirty = TRUE;
  GST_OBJECT_UNLOCK (self);
  return ensure_search (self);
}

static void
close_database (GstThUnitSelect *self)
{
  g_clear_pointer (&self->search, th_search_free);
  g_clear_pointer (&self->table, th_unit_table_unref);
}

static GstStateChangeReturn
gst_th_unit_select_change_state (GstElement *element, GstStateChange transition)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (element);
  GstStateChangeReturn ret;

  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED) {
    if (!open_database (self))
      return GST_STATE_CHANGE_FAILURE;
    reset_stream (self);
    GST_OBJECT_LOCK (self);
    self->have_caps = self->whole = FALSE;
    GST_OBJECT_UNLOCK (self);
    self->fps_n = DEFAULT_FPS_N;
    self->fps_d = DEFAULT_FPS_D;
    gst_segment_init (&self->segment, GST_FORMAT_TIME);
  }
  ret = GST_ELEMENT_CLASS (parent_class)->change_state (element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) {
    close_database (self);
    g_hash_table_remove_all (self->unknown_symbols);
  }
  return ret;
}

/* ---- properties ---------------------------------------------------------- */

static float *
weight_field (GstThUnitSelect *self, guint prop_id)
{
  switch (prop_id) {
    case PROP_WTC: return &self->params.wtc;
    case PROP_WCC: return &self->params.wcc;
    case PROP_WCCF: return &self->params.wccf;
    case PROP_WCCG: return &self->params.wccg;
    case PROP_WTRAJ: return &self->params.wtraj;
    case PROP_BETA1: return &self->params.beta1;
    case PROP_BETA2: return &self->params.beta2;
    default: return NULL;
  }
}

static void
gst_th_unit_select_set_property (GObject *object, guint prop_id, const GValue *value,
                                 GParamSpec *pspec)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (object);
  gboolean latency_changed = FALSE;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_DATABASE:
      g_free (self->database);
      self->database = g_value_dup_string (value);
      break;
    case PROP_WTC: case PROP_WCC: case PROP_WCCF: case PROP_WCCG:
    case PROP_BETA1: case PROP_BETA2:
      *weight_field (self, prop_id) = g_value_get_float (value);
      break;
    case PROP_WTRAJ:
      /* the trajectory term reads further ahead: the latency may change */
      latency_changed = (self->params.wtraj > 0.f) != (g_value_get_float (value) > 0.f);
      self->params.wtraj = g_value_get_float (value);
      break;
    case PROP_N:
      latency_changed = self->params.n != g_value_get_uint (value);
      self->params.n = g_value_get_uint (value);
      break;
    case PROP_P:
      self->params.p = g_value_get_uint (value);
      break;
    case PROP_CANDIDATES:
      self->candidates = g_value_get_uint (value);
      break;
    case PROP_LOOKAHEAD:
      latency_changed = self->lookahead != g_value_get_uint (value);
      self->lookahead = g_value_get_uint (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      GST_OBJECT_UNLOCK (self);
      return;
  }
  self->params_dirty = TRUE;
  self->explicit_props |= 1u << prop_id;
  GST_OBJECT_UNLOCK (self);
  if (latency_changed)
    gst_element_post_message (GST_ELEMENT (self), gst_message_new_latency (GST_OBJECT (self)));
}

static void
gst_th_unit_select_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (object);

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_DATABASE: g_value_set_string (value, self->database); break;
    case PROP_WTC: case PROP_WCC: case PROP_WCCF: case PROP_WCCG: case PROP_WTRAJ:
    case PROP_BETA1: case PROP_BETA2:
      g_value_set_float (value, *weight_field (self, prop_id));
      break;
    case PROP_N: g_value_set_uint (value, self->params.n); break;
    case PROP_P: g_value_set_uint (value, self->params.p); break;
    case PROP_CANDIDATES: g_value_set_uint (value, self->candidates); break;
    case PROP_LOOKAHEAD: g_value_set_uint (value, self->lookahead); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec); break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_th_unit_select_finalize (GObject *object)
{
  GstThUnitSelect *self = GST_TH_UNIT_SELECT (object);

  close_database (self);
  g_free (self->database);
  g_hash_table_unref (self->unknown_symbols);
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
install_float (GObjectClass *klass, guint id, const char *name, const char *blurb, float min,
               float max, float def)
{
  g_object_class_install_property (klass, id,
      g_param_spec_float (name, name, blurb, min, max, def,
          G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));
}

static void
gst_th_unit_select_class_init (GstThUnitSelectClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  const guint flags = G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS;

  gobject_class->set_property = gst_th_unit_select_set_property;
  gobject_class->get_property = gst_th_unit_select_get_property;
  gobject_class->finalize = gst_th_unit_select_finalize;

  /**
   * GstThUnitSelect:database:
   *
   * The speaker database: a database file, or random:UNITS[:SEED] for a random
   * speech-like unit table (for tests and fake-source pipelines).
   */
  g_object_class_install_property (gobject_class, PROP_DATABASE,
      g_param_spec_string ("database", "Database",
          "Speaker database file, or random:UNITS[:SEED] for a random test table",
          DEFAULT_DATABASE, flags | GST_PARAM_MUTABLE_READY));
  /**
   * GstThUnitSelect:wtc: Weight of the target cost (lip synchronisation), eq. (5).
   * GstThUnitSelect:wcc: Weight of the concatenation cost (smoothness), eq. (5).
   * GstThUnitSelect:wccf: Weight of the visual cost within the concatenation cost, eq. (2).
   * GstThUnitSelect:wccg: Weight of the skip cost within the concatenation cost, eq. (2).
   *
   * Changes apply from the next utterance on. Only the ratios matter.
   */
  install_float (gobject_class, PROP_WTC, "wtc",
      "Weight of the target cost (lip sync), eq. (5); applies from the next utterance",
      0.f, 1e6f, TH_COST_DEFAULT_WTC);
  install_float (gobject_class, PROP_WCC, "wcc",
      "Weight of the concatenation cost (smoothness), eq. (5)", 0.f, 1e6f, TH_COST_DEFAULT_WEIGHT);
  install_float (gobject_class, PROP_WCCF, "wccf",
      "Weight of the visual cost in the concatenation cost, eq. (2)", 0.f, 1e6f,
      TH_COST_DEFAULT_WEIGHT);
  install_float (gobject_class, PROP_WCCG, "wccg",
      "Weight of the skip cost in the concatenation cost, eq. (2)", 0.f, 1e6f,
      TH_COST_DEFAULT_WEIGHT);
  /**
   * GstThUnitSelect:wtraj:
   *
   * Weight of the trajectory term of the target cost (beyond the paper): the distance of
   * a unit's opening, width and leading texture parameters to those the database's
   * predictor expects at the frame (docs/unit-selection.md). 0 turns it off; while
   * it is on the element looks max (n, 2) frames ahead instead of n. Defaults to the
   * database's trained weight (0 for databases trained without it).
   */
  install_float (gobject_class, PROP_WTRAJ, "wtraj",
      "Weight of the trajectory term of the target cost (the distance to the visual "
      "parameters predicted from the phoneme context); 0 = off; default: the database's",
      0.f, 1e6f, TH_COST_DEFAULT_WTRAJ);
  /**
   * GstThUnitSelect:n: Phoneme context length in frames each side, eq. (1).
   */
  g_object_class_install_property (gobject_class, PROP_N,
      g_param_spec_uint ("n", "Context",
          "Phoneme context in frames each side of the target cost, eq. (1); adds to the latency",
          0, TH_MAX_CONTEXT, TH_COST_DEFAULT_N, flags | GST_PARAM_MUTABLE_PLAYING));
  install_float (gobject_class, PROP_BETA1, "beta1",
      "Context weight decay of the target cost, v = exp (beta1 |t|), eq. (1); <= 0",
      -10.f, 0.f, TH_COST_DEFAULT_BETA1);
  install_float (gobject_class, PROP_BETA2, "beta2",
      "Growth of the skip cost with the jump, w_i = exp (beta2 i), eq. (4)", 0.f, 10.f,
      TH_COST_DEFAULT_BETA2);
  /**
   * GstThUnitSelect:p: Jumps of p frames or more (or to another sentence) cost w_p, eq. (4).
   */
  g_object_class_install_property (gobject_class, PROP_P,
      g_param_spec_uint ("p", "Skip saturation",
          "Jumps of p or more frames, or to another sentence, cost w_p, eq. (4)",
          2, TH_MAX_SKIP, TH_COST_DEFAULT_P, flags | GST_PARAM_MUTABLE_PLAYING));
  /**
   * GstThUnitSelect:candidates: K, the candidates kept per frame (0 = all).
   */
  g_object_class_install_property (gobject_class, PROP_CANDIDATES,
      g_param_spec_uint ("candidates", "Candidates",
          "Candidates per frame: the K best by target cost (plus up to K recorded "
          "continuations); 0 keeps every unit of the viseme",
          0, G_MAXINT32, DEFAULT_CANDIDATES, flags | GST_PARAM_MUTABLE_PLAYING));
  /**
   * GstThUnitSelect:lookahead: L, frames the search looks ahead before deciding a frame.
   */
  g_object_class_install_property (gobject_class, PROP_LOOKAHEAD,
      g_param_spec_uint ("lookahead", "Lookahead",
          "Frames the search looks ahead before it decides a frame (latency = lookahead + n frames)",
          0, 1000, DEFAULT_LOOKAHEAD, flags | GST_PARAM_MUTABLE_PLAYING));

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);
  gst_element_class_set_static_metadata (element_class, "Talking-head unit selection",
      "Filter/Video/Talking head",
      "Chooses one recorded mouth image per video frame for a phoneme stream "
      "(Viterbi search over target and concatenation costs, bounded lookahead)",
      "talkinghead developers");
  element_class->change_state = GST_DEBUG_FUNCPTR (gst_th_unit_select_change_state);
}

static void
gst_th_unit_select_init (GstThUnitSelect *self)
{
  self->sinkpad = gst_pad_new_from_static_template (&sink_template, "sink");
  gst_pad_set_chain_function (self->sinkpad, GST_DEBUG_FUNCPTR (gst_th_unit_select_chain));
  gst_pad_set_event_function (self->sinkpad, GST_DEBUG_FUNCPTR (gst_th_unit_select_sink_event));
  gst_element_add_pad (GST_ELEMENT (self), self->sinkpad);

  self->srcpad = gst_pad_new_from_static_template (&src_template, "src");
  gst_pad_set_query_function (self->srcpad, GST_DEBUG_FUNCPTR (gst_th_unit_select_src_query));
  gst_pad_use_fixed_caps (self->srcpad);
  gst_element_add_pad (GST_ELEMENT (self), self->srcpad);

  th_cost_params_init (&self->params);
  self->candidates = DEFAULT_CANDIDATES;
  self->lookahead = DEFAULT_LOOKAHEAD;
  self->fps_n = DEFAULT_FPS_N;
  self->fps_d = DEFAULT_FPS_D;
  self->db_fps_n = 0;
  self->db_fps_d = 1;
  self->last_unit = -1;
  self->reported_whole = -1;
  self->unknown_symbols = g_hash_table_new_full (g_str_hash, g_str_equal, g_free, NULL);
}
