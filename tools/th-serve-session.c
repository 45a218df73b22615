/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-session.c: one talking-head pipeline per WebSocket peer.
 *
 *   talkinghead (live) .video ! queue ! videoconvert ! I420 ! x264enc|vp8enc ! rtp*pay ! webrtcbin
 *                      .audio ! queue ! audioconvert ! audioresample ! opusenc ! rtpopuspay ! webrtcbin
 *
 * webrtcbin calls back from its own threads; everything that touches the
 * WebSocket or the session's state runs on the main context (to_main). A session
 * ends when its peer leaves (WebSocket closed, ICE failed) or its pipeline fails:
 * the pipeline goes to NULL and is freed there and then. */
#include "th-serve-session.h"

#define GST_USE_UNSTABLE_API
#include <gst/rtp/rtp.h>
#include <gst/sdp/sdp.h>
#include <gst/webrtc/webrtc.h>
#include <json-glib/json-glib.h>
#include <string.h>

#include "th-say-input.h"
#include "th-stream.h"
#include "th-tts.h"

#define WS_MAX_PAYLOAD (64 * 1024)     /* a JSON message: an SDP answer is ~5 KiB */
#define WS_KEEPALIVE_S 15              /* pings find peers that vanished */
/* "busy": 1013 (Try Again Later) would say it best, but libsoup sends only the
 * codes of RFC 6455 itself and makes 1002 of others */
#define CLOSE_BUSY SOUP_WEBSOCKET_CLOSE_POLICY_VIOLATION
#define VIDEO_PT 96
#define AUDIO_PT 97

struct _ThServeSessions {
  ThServeSessionConfig config;   /* strings owned */
  GHashTable *live;              /* Session * -> itself: those running */
  guint started;
  GstContext *database;          /* the first session's talkinghead.database context */
};

typedef struct {
  gatomicrefcount ref;
  ThServeSessions *owner;        /* NULL once the session has ended */
  guint id;
  SoupWebsocketConnection *ws;
  GstElement *pipeline, *head, *webrtc;
  guint bus_watch;
  GQueue sentences;              /* to say after the current one, owned strings */
  gboolean speaking;
  guint utterance;               /* utterances begun */
  /* the first speaking frame of the utterance, found on the streaming threads */
  GMutex lock;                   /* protects the four below */
  int want_speaking;             /* 1: look at the units, 2: at the RTP packets, 0: done */
  GstClockTime speaking_pts;     /* the PTS of that frame at unitselect */
  GstClockTime start_pts;        /* the PTS of the utterance's first frame */
  GstClockTime frame_duration;   /* ns of one frame */
  GstClockTime last_rtp_pts;     /* the PTS of the last video packet */
  guint64 frames_sent;           /* video frames payloaded (for /status, benchmarks) */
} Session;

static void session_end (Session *s, const char *why);

/* Sessions not yet freed: the pads' probes hold references, so this is 0 only
 * when every pipeline that ended has really been finalized. */
static gint sessions_allocated;

static Session *
session_ref (Session *s)
{
  g_atomic_ref_count_inc (&s->ref);
  return s;
}

static void
session_unref (Session *s)
{
  if (!g_atomic_ref_count_dec (&s->ref))
    return;
  g_queue_clear_full (&s->sentences, g_free);
  g_clear_object (&s->ws);
  g_mutex_clear (&s->lock);
  g_free (s);
  g_atomic_int_add (&sessions_allocated, -1);
}

/* ---- messages to the peer ---- */

static void
send_json (Session *s, JsonBuilder *b)
{
  g_autoptr (JsonNode) root = json_builder_get_root (b);
  g_autofree char *text = json_to_string (root, FALSE);

  if (s->ws && soup_websocket_connection_get_state (s->ws) == SOUP_WEBSOCKET_STATE_OPEN)
    soup_websocket_connection_send_text (s->ws, text);
}

static JsonBuilder *
message_begin (const char *type)
{
  JsonBuilder *b = json_builder_new ();
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "type");
  json_builder_add_string_value (b, type);
  return b;
}

static void
message_send (Session *s, JsonBuilder *b)
{
  json_builder_end_object (b);
  send_json (s, b);
  g_object_unref (b);
}

static void
send_error (Session *s, const char *message)
{
  JsonBuilder *b = message_begin ("error");
  json_builder_set_member_name (b, "message");
  json_builder_add_string_value (b, message);
  message_send (s, b);
}

/* ---- from webrtcbin's threads to the main context ---- */

typedef struct {
  Session *session;
  JsonBuilder *message;   /* to send, or NULL */
  char *end_reason;       /* end the session, or NULL */
} MainCall;

static gboolean
run_main_call (gpointer data)
{
  MainCall *c = data;
  if (c->session->owner) {
    if (c->message)
      message_send (c->session, g_steal_pointer (&c->message));
    if (c->end_reason)
      session_end (c->session, c->end_reason);
  }
  g_clear_object (&c->message);
  g_free (c->end_reason);
  session_unref (c->session);
  g_free (c);
  return G_SOURCE_REMOVE;
}

static void
to_main (Session *s, JsonBuilder *message, const char *end_reason)
{
  MainCall *c = g_new0 (MainCall, 1);
  c->session = session_ref (s);
  c->message = message;
  c->end_reason = g_strdup (end_reason);
  g_main_context_invoke (NULL, run_main_call, c);
}

typedef struct {
  Session *session;
  GstElement *webrtc;   /* its own reference: the session may end meanwhile */
} OfferCall;

static void
on_offer_created (GstPromise *promise, gpointer data)
{
  OfferCall *call = data;
  Session *s = call->session;
  /* interrupted when the session ends before webrtcbin answers */
  const GstStructure *reply = gst_promise_wait (promise) == GST_PROMISE_RESULT_REPLIED
      ? gst_promise_get_reply (promise) : NULL;
  GstWebRTCSessionDescription *offer = NULL;
  g_autofree char *sdp = NULL;
  JsonBuilder *b;

  if (reply)
    gst_structure_get (reply, "offer", GST_TYPE_WEBRTC_SESSION_DESCRIPTION, &offer, NULL);
  gst_promise_unref (promise);
  if (!offer) {
    to_main (s, NULL, "webrtcbin made no offer");
  } else {
    g_signal_emit_by_name (call->webrtc, "set-local-description", offer, NULL);
    sdp = gst_sdp_message_as_text (offer->sdp);
    gst_webrtc_session_description_free (offer);
    b = message_begin ("offer");
    json_builder_set_member_name (b, "sdp");
    json_builder_add_string_value (b, sdp);
    to_main (s, b, NULL);
  }
  gst_object_unref (call->webrtc);
  session_unref (s);
  g_free (call);
}

static void
on_negotiation_needed (GstElement *webrtc, gpointer data)
{
  OfferCall *call = g_new0 (OfferCall, 1);
  GstPromise *promise;

  call->session = session_ref (data);
  call->webrtc = gst_object_ref (webrtc);
  promise = gst_promise_new_with_change_func (on_offer_created, call, NULL);
  g_signal_emit_by_name (webrtc, "create-offer", NULL, promise);
}

static void
on_ice_candidate (GstElement *webrtc, guint mline, const char *candidate, gpointer data)
{
  JsonBuilder *b = message_begin ("ice");
  json_builder_set_member_name (b, "candidate");
  json_builder_add_string_value (b, candidate);
  json_builder_set_member_name (b, "sdpMLineIndex");
  json_builder_add_int_value (b, mline);
  to_main (data, b, NULL);
}

static void
on_ice_state (GObject *webrtc, GParamSpec *pspec, gpointer data)
{
  GstWebRTCICEConnectionState state;
  g_object_get (webrtc, "ice-connection-state", &state, NULL);
  if (state == GST_WEBRTC_ICE_CONNECTION_STATE_FAILED)
    to_main (data, NULL, "ICE failed (no route to the browser: --stun for peers beyond the LAN)");
}

/* ---- the first speaking frame, for the peer's latency measurement ---- */

/* unitselect's output: the utterance's first frame and its first frame that is not
 * the rest mouth. */
static GstPadProbeReturn
on_unit (GstPad *pad, GstPadProbeInfo *info, gpointer data)
{
  Session *s = data;
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER (info);
  ThMouthUnitRecord rec;

  if (gst_buffer_extract (buf, 0, &rec, sizeof rec) != sizeof rec)
    return GST_PAD_PROBE_OK;
  g_mutex_lock (&s->lock);
  if (GST_BUFFER_DURATION_IS_VALID (buf))
    s->frame_duration = GST_BUFFER_DURATION (buf);
  if (rec.flags & TH_MOUTH_UNIT_UTTERANCE_START)
    s->start_pts = GST_BUFFER_PTS (buf);
  if (!(rec.flags & TH_MOUTH_UNIT_REST) && s->want_speaking == 1
      && GST_BUFFER_PTS_IS_VALID (buf)) {
    s->speaking_pts = GST_BUFFER_PTS (buf);
    s->want_speaking = 2;
  }
  g_mutex_unlock (&s->lock);
  return GST_PAD_PROBE_OK;
}

/* The video payloader's output: the RTP timestamp of that frame, which the page
 * finds again in requestVideoFrameCallback's metadata. */
static GstPadProbeReturn
on_video_rtp (GstPad *pad, GstPadProbeInfo *info, gpointer data)
{
  Session *s = data;
  GstBuffer *buf = GST_PAD_PROBE_INFO_BUFFER (info);
  GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
  gboolean found;
  guint32 ts;
  JsonBuilder *b;

  g_mutex_lock (&s->lock);
  if (GST_BUFFER_PTS (buf) != s->last_rtp_pts) {
    s->last_rtp_pts = GST_BUFFER_PTS (buf);
    s->frames_sent++;
  }
  found = s->want_speaking == 2 && GST_BUFFER_PTS_IS_VALID (buf)
      && GST_BUFFER_PTS (buf) >= s->speaking_pts;
  if (found)
    s->want_speaking = 0;
  g_mutex_unlock (&s->lock);
  if (!found || !gst_rtp_buffer_map (buf, GST_MAP_READ, &rtp))
    return GST_PAD_PROBE_OK;
  ts = gst_rtp_buffer_get_timestamp (&rtp);
  gst_rtp_buffer_unmap (&rtp);
  b = message_begin ("speaking");
  json_builder_set_member_name (b, "rtpTimestamp");
  json_builder_add_int_value (b, ts);
  to_main (s, b, NULL);
  return GST_PAD_PROBE_OK;
}

/* ---- the pipeline ---- */

static GstElement *
add (GstBin *bin, const char *factory, GError **error)
{
  GstElement *e = gst_element_factory_make (factory, NULL);
  if (!e) {
    if (error && !*error)
      g_set_error (error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND,
                   "the GStreamer element %s is missing (run scripts/setup.sh)", factory);
    return NULL;
  }
  gst_bin_add (bin, e);
  return e;
}

static GstElement *
add_caps (GstBin *bin, const char *caps, GError **error)
{
  GstElement *f = add (bin, "capsfilter", error);
  if (f) {
    GstCaps *c = gst_caps_from_string (caps);
    g_object_set (f, "caps", c, NULL);
    gst_caps_unref (c);
  }
  return f;
}

/* Links HEAD's pad SRC_PAD through CHAIN (NULL-terminated) to a new sink pad of
 * webrtcbin, sending only. */
static gboolean
link_branch (Session *s, const char *src_pad, GstElement **chain, GError **error)
{
  GstPad *src, *sink;
  GstWebRTCRTPTransceiver *trans = NULL;
  int n = 0;

  while (chain[n])
    n++;
  if (!gst_element_link_pads (s->head, src_pad, chain[0], NULL))
    goto fail;
  for (int i = 0; i + 1 < n; i++)
    if (!gst_element_link (chain[i], chain[i + 1]))
      goto fail;
  src = gst_element_get_static_pad (chain[n - 1], "src");
  sink = gst_element_request_pad_simple (s->webrtc, "sink_%u");
  if (gst_pad_link (src, sink) != GST_PAD_LINK_OK) {
    gst_object_unref (src);
    gst_object_unref (sink);
    goto fail;
  }
  g_object_get (sink, "transceiver", &trans, NULL);
  if (trans) {
    g_object_set (trans, "direction", GST_WEBRTC_RTP_TRANSCEIVER_DIRECTION_SENDONLY, NULL);
    gst_object_unref (trans);
  }
  gst_object_unref (src);
  gst_object_unref (sink);
  return TRUE;
fail:
  g_set_error (error, G_IO_ERROR, G_IO_ERROR_FAILED, "cannot link the %s branch", src_pad);
  return FALSE;
}

static gboolean
build_video (Session *s, const char *codec, GError **error)
{
  GstBin *bin = GST_BIN (s->pipeline);
  gboolean h264 = g_str_equal (codec, "h264");
  GstElement *v[8] = { NULL };
  GstPad *pay_src;

  v[0] = add (bin, "queue", error);
  v[1] = add (bin, "videoconvert", error);
  v[2] = add_caps (bin, "video/x-raw,format=I420", error);
  v[3] = add (bin, h264 ? "x264enc" : "vp8enc", error);
  v[4] = h264 ? add_caps (bin, "video/x-h264,profile=constrained-baseline", error)
              : add (bin, "queue", error);
  v[5] = add (bin, h264 ? "rtph264pay" : "rtpvp8pay", error);
  v[6] = add_caps (bin, h264
      ? "application/x-rtp,media=video,encoding-name=H264,clock-rate=90000,payload=96"
      : "application/x-rtp,media=video,encoding-name=VP8,clock-rate=90000,payload=96", error);
  for (int i = 0; i < 7; i++)
    if (!v[i])
      return FALSE;
  /* the newest frames matter: a slow encoder drops old ones, not the session */
  g_object_set (v[0], "max-size-buffers", 3, "max-size-time", (guint64) 0,
                "max-size-bytes", 0, "leaky", 2 /* downstream */, NULL);
  if (h264) {
    gst_util_set_object_arg (G_OBJECT (v[3]), "tune", "zerolatency");
    gst_util_set_object_arg (G_OBJECT (v[3]), "speed-preset", "ultrafast");
    g_object_set (v[3], "key-int-max", 50, "bitrate", 1500, NULL);
    g_object_set (v[5], "config-interval", -1, "aggregate-mode", 1 /* zero-latency */, NULL);
  } else {
    g_object_set (v[3], "deadline", (gint64) 1, "cpu-used", 8, "target-bitrate", 1500000,
                  "keyframe-max-dist", 50, "error-resilient", 1, NULL);
  }
  g_object_set (v[5], "pt", VIDEO_PT, NULL);
  pay_src = gst_element_get_static_pad (v[5], "src");
  gst_pad_add_probe (pay_src, GST_PAD_PROBE_TYPE_BUFFER, on_video_rtp, session_ref (s),
                     (GDestroyNotify) session_unref);
  gst_object_unref (pay_src);
  return link_branch (s, "video", v, error);
}

static gboolean
build_audio (Session *s, GError **error)
{
  GstBin *bin = GST_BIN (s->pipeline);
  GstElement *a[7] = { NULL };

  a[0] = add (bin, "queue", error);
  a[1] = add (bin, "audioconvert", error);
  a[2] = add (bin, "audioresample", error);
  a[3] = add (bin, "opusenc", error);
  a[4] = add (bin, "rtpopuspay", error);
  a[5] = add_caps (bin, "application/x-rtp,media=audio,encoding-name=OPUS,clock-rate=48000,"
                   "payload=97", error);
  for (int i = 0; i < 6; i++)
    if (!a[i])
      return FALSE;
  /* webrtcbin holds its input until the peer has answered and ICE is through: the
   * head runs on (utterances end, barge-in works) and only the oldest audio waiting
   * beyond a second is dropped */
  g_object_set (a[0], "leaky", 2 /* downstream */, NULL);
  g_object_set (a[4], "pt", AUDIO_PT, NULL);
  return link_branch (s, "audio", a, error);
}

static gboolean
build_pipeline (Session *s, GError **error)
{
  ThServeSessions *owner = s->owner;
  g_autofree char *name = g_strdup_printf ("th-serve-%u", s->id);
  GstElement *units;

  s->pipeline = gst_pipeline_new (name);
  s->head = add (GST_BIN (s->pipeline), "talkinghead", error);
  s->webrtc = add (GST_BIN (s->pipeline), "webrtcbin", error);
  if (!s->head || !s->webrtc)
    return FALSE;
  /* the first session's database, mapped once, for every later one */
  if (owner->database)
    gst_element_set_context (s->pipeline, owner->database);
  g_object_set (s->head, "database", owner->config.database, "is-live", TRUE, NULL);
  gst_util_set_object_arg (G_OBJECT (s->webrtc), "bundle-policy", "max-bundle");
  if (owner->config.stun_server)
    g_object_set (s->webrtc, "stun-server", owner->config.stun_server, NULL);
  if (!build_video (s, owner->config.video_codec, error) || !build_audio (s, error))
    return FALSE;

  units = gst_bin_get_by_name (GST_BIN (s->head), "units");
  if (units) {
    GstPad *src = gst_element_get_static_pad (units, "src");
    gst_pad_add_probe (src, GST_PAD_PROBE_TYPE_BUFFER, on_unit, session_ref (s),
                       (GDestroyNotify) session_unref);
    gst_object_unref (src);
    gst_object_unref (units);
  }
  g_signal_connect (s->webrtc, "on-negotiation-needed", G_CALLBACK (on_negotiation_needed), s);
  g_signal_connect (s->webrtc, "on-ice-candidate", G_CALLBACK (on_ice_candidate), s);
  g_signal_connect (s->webrtc, "notify::ice-connection-state", G_CALLBACK (on_ice_state), s);
  return TRUE;
}

/* ---- speaking ---- */

static void
feed (Session *s)
{
  char *sentence;
  JsonBuilder *b;

  if (s->speaking || !(sentence = g_queue_pop_head (&s->sentences)))
    return;
  s->speaking = TRUE;
  s->utterance++;
  g_mutex_lock (&s->lock);
  s->want_speaking = 1;
  g_mutex_unlock (&s->lock);
  g_signal_emit_by_name (s->head, "say", sentence);
  b = message_begin ("saying");
  json_builder_set_member_name (b, "utterance");
  json_builder_add_int_value (b, s->utterance);
  json_builder_set_member_name (b, "text");
  json_builder_add_string_value (b, sentence);
  message_send (s, b);
  g_free (sentence);
}

static void
on_utterance_end (Session *s, const GstStructure *st)
{
  guint64 end = 0, start, frame;
  gboolean interrupted = FALSE;
  JsonBuilder *b = message_begin ("done");

  g_mutex_lock (&s->lock);
  start = s->start_pts;
  frame = s->frame_duration;
  g_mutex_unlock (&s->lock);

  gst_structure_get_uint64 (st, "position", &end);
  gst_structure_get_boolean (st, "interrupted", &interrupted);
  json_builder_set_member_name (b, "utterance");
  json_builder_add_int_value (b, s->utterance);
  json_builder_set_member_name (b, "interrupted");
  json_builder_add_boolean_value (b, interrupted);
  /* the utterance's length on the frame grid: what the peer must have decoded */
  json_builder_set_member_name (b, "frames");
  json_builder_add_int_value (b, GST_CLOCK_TIME_IS_VALID (start) && frame > 0 && end > start
                              ? (gint64) ((end - start) / frame) : 0);
  message_send (s, b);
  s->speaking = FALSE;
  feed (s);
}

/* Member NAME of O when it is a string, else NULL (a peer may send anything). */
static const char *
get_string (JsonObject *o, const char *name)
{
  JsonNode *n = json_object_get_member (o, name);
  return n && JSON_NODE_HOLDS_VALUE (n) && json_node_get_value_type (n) == G_TYPE_STRING
      ? json_node_get_string (n) : NULL;
}

/* Member NAME of O when it is an integer, else FALLBACK. */
static gint64
get_int (JsonObject *o, const char *name, gint64 fallback)
{
  JsonNode *n = json_object_get_member (o, name);
  return n && JSON_NODE_HOLDS_VALUE (n) && json_node_get_value_type (n) == G_TYPE_INT64
      ? json_node_get_int (n) : fallback;
}

static void
handle_say (Session *s, JsonObject *o)
{
  const char *text = get_string (o, "text");
  g_autoptr (GPtrArray) pieces = NULL;
  g_autofree char *msg = NULL;
  gsize len;

  if (!text) {
    send_error (s, "\"say\" needs a \"text\" string");
    return;
  }
  len = strlen (text);
  if (len > s->owner->config.max_text) {
    msg = g_strdup_printf ("the text is %" G_GSIZE_FORMAT " bytes; at most %" G_GSIZE_FORMAT
                           " are said at once (th-serve --max-text)", len,
                           s->owner->config.max_text);
    send_error (s, msg);
    return;
  }
  pieces = th_tts_split_sentences (text, s->owner->config.max_text);
  for (guint i = 0; i < pieces->len; i++)
    g_queue_push_tail (&s->sentences, g_strdup (g_ptr_array_index (pieces, i)));
  if (pieces->len == 0)
    send_error (s, "there is nothing to say in the text");
  feed (s);
}

/* Barge-in: what is being said stops at the next frame, the rest is dropped. */
static void
handle_stop (Session *s)
{
  g_queue_clear_full (&s->sentences, g_free);
  g_mutex_lock (&s->lock);
  s->want_speaking = 0;
  g_mutex_unlock (&s->lock);
  if (s->speaking)
    g_signal_emit_by_name (s->head, "interrupt");
}

static void
handle_voice (Session *s, JsonObject *o)
{
  const char *language = get_string (o, "language");
  const char *voice = get_string (o, "voice");
  gint64 rate = get_int (o, "rate", 0);
  g_autoptr (GError) error = NULL;
  g_autofree char *full = NULL;
  JsonBuilder *b;

  if (language && !*language)
    language = NULL;
  if (voice && !*voice)
    voice = NULL;
  if (rate < 0 || rate > G_MAXINT || !th_say_check_rate ((int) rate, &error)) {
    send_error (s, error ? error->message : "the rate is out of range");
    return;
  }
  full = th_say_resolve_voice (language, voice, &error);
  if (!full) {
    send_error (s, error->message);
    return;
  }
  /* the next utterance speaks with it (phonemesrc reads them per utterance) */
  g_object_set (s->head, "language", full, NULL);
  if (rate > 0)
    g_object_set (s->head, "rate", (int) rate, NULL);
  b = message_begin ("voice");
  json_builder_set_member_name (b, "voice");
  json_builder_add_string_value (b, full);
  json_builder_set_member_name (b, "rate");
  json_builder_add_int_value (b, rate);
  message_send (s, b);
}

static void
handle_answer (Session *s, JsonObject *o)
{
  const char *text = get_string (o, "sdp");
  GstSDPMessage *sdp = NULL;
  GstWebRTCSessionDescription *answer;

  if (!text || gst_sdp_message_new_from_text (text, &sdp) != GST_SDP_OK) {
    if (sdp)
      gst_sdp_message_free (sdp);
    session_end (s, "the answer holds no SDP");
    return;
  }
  answer = gst_webrtc_session_description_new (GST_WEBRTC_SDP_TYPE_ANSWER, sdp);
  g_signal_emit_by_name (s->webrtc, "set-remote-description", answer, NULL);
  gst_webrtc_session_description_free (answer);
}

static void
handle_ice (Session *s, JsonObject *o)
{
  const char *candidate = get_string (o, "candidate");
  gint64 mline = get_int (o, "sdpMLineIndex", -1);

  /* an empty candidate ends the peer's candidates: nothing to add */
  if (!candidate || !*candidate)
    return;
  if (mline < 0 || mline > 16) {
    send_error (s, "\"ice\" needs \"sdpMLineIndex\" 0..16");
    return;
  }
  g_signal_emit_by_name (s->webrtc, "add-ice-candidate", (guint) mline, candidate);
}

static void
on_ws_message (SoupWebsocketConnection *ws, SoupWebsocketDataType type, GBytes *message,
               gpointer data)
{
  Session *s = data;
  gsize size;
  const char *bytes = g_bytes_get_data (message, &size);
  g_autoptr (JsonParser) parser = json_parser_new ();
  g_autoptr (GError) error = NULL;
  JsonNode *root;
  JsonObject *o;
  const char *kind;

  if (!s->owner)
    return;
  if (type != SOUP_WEBSOCKET_DATA_TEXT
      || !json_parser_load_from_data (parser, bytes, (gssize) size, &error)
      || !(root = json_parser_get_root (parser)) || !JSON_NODE_HOLDS_OBJECT (root)) {
    send_error (s, "messages are JSON objects with a \"type\" (docs/th-serve.md)");
    return;
  }
  o = json_node_get_object (root);
  kind = get_string (o, "type");
  if (!kind)
    kind = "";
  if (g_str_equal (kind, "answer"))
    handle_answer (s, o);
  else if (g_str_equal (kind, "ice"))
    handle_ice (s, o);
  else if (g_str_equal (kind, "say"))
    handle_say (s, o);
  else if (g_str_equal (kind, "stop"))
    handle_stop (s);
  else if (g_str_equal (kind, "voice"))
    handle_voice (s, o);
  else {
    g_autofree char *m = g_strdup_printf ("unknown message type \"%s\" (answer, ice, say, "
                                          "stop, voice)", kind);
    send_error (s, m);
  }
}

static gboolean
on_bus (GstBus *bus, GstMessage *msg, gpointer data)
{
  Session *s = data;

  switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_ERROR: {
      g_autoptr (GError) err = NULL;
      g_autofree char *text = NULL;
      gst_message_parse_error (msg, &err, NULL);
      text = g_strdup_printf ("the talking head failed: %s", err->message);
      send_error (s, text);
      session_end (s, text);
      return G_SOURCE_REMOVE;
    }
    case GST_MESSAGE_HAVE_CONTEXT: {
      GstContext *context;
      gst_message_parse_have_context (msg, &context);
      if (g_str_equal (gst_context_get_context_type (context), "talkinghead.database")
          && s->owner && !s->owner->database)
        s->owner->database = gst_context_ref (context);
      gst_context_unref (context);
      break;
    }
    case GST_MESSAGE_ELEMENT:
      if (gst_message_has_name (msg, "phonemesrc-utterance-end"))
        on_utterance_end (s, gst_message_get_structure (msg));
      break;
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

static void
on_ws_closed (SoupWebsocketConnection *ws, gpointer data)
{
  session_end (data, NULL);
}

static gboolean
unref_later (gpointer data)
{
  session_unref (data);
  return G_SOURCE_REMOVE;
}

/* The end of a session: the pipeline stops and goes, the peer is let go. WHY
 * (the reason, or NULL when the peer left) is logged. */
static void
session_end (Session *s, const char *why)
{
  ThServeSessions *owner = s->owner;

  if (!owner)
    return;
  s->owner = NULL;
  if (why)
    g_printerr ("th-serve: session %u ended: %s\n", s->id, why);
  if (s->bus_watch)
    g_source_remove (s->bus_watch);
  s->bus_watch = 0;
  if (s->pipeline) {
    gst_element_set_state (s->pipeline, GST_STATE_NULL);
    if (s->webrtc)
      g_signal_handlers_disconnect_by_data (s->webrtc, s);
    s->head = NULL;     /* the pipeline's, as webrtc */
    gst_clear_object (&s->pipeline);
    s->webrtc = NULL;
  }
  if (s->ws) {
    g_signal_handlers_disconnect_by_data (s->ws, s);
    if (soup_websocket_connection_get_state (s->ws) == SOUP_WEBSOCKET_STATE_OPEN)
      soup_websocket_connection_close (s->ws, why ? SOUP_WEBSOCKET_CLOSE_SERVER_ERROR
                                                  : SOUP_WEBSOCKET_CLOSE_NORMAL, why);
  }
  /* it no longer counts, but it may be inside one of its own WebSocket's signals:
   * the table's reference (and with it the WebSocket) goes when that is over */
  g_hash_table_steal (owner->live, s);
  g_idle_add (unref_later, s);
}

/* The first message: the session's number and the STUN server the browser
 * should use too (none on loopback and LAN). */
static void
send_hello (Session *s)
{
  JsonBuilder *b = message_begin ("hello");
  const char *stun = s->owner->config.stun_server;

  json_builder_set_member_name (b, "session");
  json_builder_add_int_value (b, s->id);
  json_builder_set_member_name (b, "iceServers");
  json_builder_begin_array (b);
  if (stun) {
    g_autofree char *url = g_strconcat ("stun:", stun + strlen ("stun://"), NULL);
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "urls");
    json_builder_add_string_value (b, url);
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  message_send (s, b);
}

static void
refuse_busy (SoupWebsocketConnection *ws, guint max)
{
  g_autofree char *text = g_strdup_printf (
      "{\"type\":\"busy\",\"message\":\"Every talking head of this server is in use "
      "(%u at once). Please try again in a minute.\"}", max);
  soup_websocket_connection_send_text (ws, text);
  soup_websocket_connection_close (ws, CLOSE_BUSY, "busy");
}

static void
on_websocket (SoupServer *server, SoupServerMessage *msg, const char *path,
              SoupWebsocketConnection *ws, gpointer data)
{
  ThServeSessions *sessions = data;
  g_autoptr (GError) error = NULL;
  Session *s;
  GstBus *bus;

  if (th_serve_sessions_full (sessions)) {
    refuse_busy (ws, sessions->config.max_sessions);
    return;
  }
  s = g_new0 (Session, 1);
  g_atomic_int_inc (&sessions_allocated);
  g_atomic_ref_count_init (&s->ref);
  g_queue_init (&s->sentences);
  s->owner = sessions;
  s->id = ++sessions->started;
  s->ws = g_object_ref (ws);
  g_mutex_init (&s->lock);
  s->start_pts = s->speaking_pts = s->last_rtp_pts = GST_CLOCK_TIME_NONE;
  g_object_set (ws, "max-incoming-payload-size", (guint64) WS_MAX_PAYLOAD,
                "keepalive-interval", WS_KEEPALIVE_S, NULL);
  /* the table holds the session's own reference until it ends */
  g_hash_table_add (sessions->live, s);
  g_signal_connect (ws, "message", G_CALLBACK (on_ws_message), s);
  g_signal_connect (ws, "closed", G_CALLBACK (on_ws_closed), s);

  if (!build_pipeline (s, &error)) {
    send_error (s, error->message);
    session_end (s, error->message);
    return;
  }
  send_hello (s);
  bus = gst_element_get_bus (s->pipeline);
  s->bus_watch = gst_bus_add_watch (bus, on_bus, s);
  gst_object_unref (bus);
  if (gst_element_set_state (s->pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    GstBus *b = gst_element_get_bus (s->pipeline);
    GstMessage *m = gst_bus_pop_filtered (b, GST_MESSAGE_ERROR);
    g_autoptr (GError) err = NULL;
    if (m)
      gst_message_parse_error (m, &err, NULL);
    send_error (s, err ? err->message : "the talking head did not start");
    session_end (s, err ? err->message : "the pipeline did not start");
    if (m)
      gst_message_unref (m);
    gst_object_unref (b);
  }
}

ThServeSessions *
th_serve_sessions_new (const ThServeSessionConfig *config)
{
  ThServeSessions *s = g_new0 (ThServeSessions, 1);

  s->config = *config;
  s->config.database = g_strdup (config->database);
  s->config.stun_server = g_strdup (config->stun_server);
  s->config.video_codec = g_strdup (config->video_codec);
  s->live = g_hash_table_new_full (NULL, NULL, (GDestroyNotify) session_unref, NULL);
  return s;
}

void
th_serve_sessions_free (ThServeSessions *sessions)
{
  GList *all;

  if (!sessions)
    return;
  all = g_hash_table_get_keys (sessions->live);
  for (GList *l = all; l; l = l->next)
    session_end (l->data, "the server stops");
  g_list_free (all);
  g_hash_table_unref (sessions->live);
  g_clear_pointer (&sessions->database, gst_context_unref);
  g_free ((char *) sessions->config.database);
  g_free ((char *) sessions->config.stun_server);
  g_free ((char *) sessions->config.video_codec);
  g_free (sessions);
}

void
th_serve_sessions_attach (ThServeSessions *sessions, SoupServer *server, const char *path)
{
  soup_server_add_websocket_handler (server, path, NULL, NULL, on_websocket, sessions, NULL);
}

guint
th_serve_sessions_count (ThServeSessions *sessions)
{
  return g_hash_table_size (sessions->live);
}

gboolean
th_serve_sessions_full (ThServeSessions *sessions)
{
  return th_serve_sessions_count (sessions) >= sessions->config.max_sessions;
}

guint
th_serve_sessions_started (ThServeSessions *sessions)
{
  return sessions->started;
}

guint
th_serve_sessions_allocated (void)
{
  return (guint) g_atomic_int_get (&sessions_allocated);
}

char *
th_serve_sessions_status_json (ThServeSessions *sessions)
{
  GString *out = g_string_new (NULL);
  GHashTableIter iter;
  gpointer key;
  gboolean first = TRUE;

  g_string_append_printf (out, "{\"sessions\": %u, \"started\": %u, \"allocated\": %u, "
                          "\"full\": %s, \"frames_sent\": {",
                          th_serve_sessions_count (sessions), sessions->started,
                          th_serve_sessions_allocated (),
                          th_serve_sessions_full (sessions) ? "true" : "false");
  g_hash_table_iter_init (&iter, sessions->live);
  while (g_hash_table_iter_next (&iter, &key, NULL)) {
    Session *s = key;
    guint64 frames;
    g_mutex_lock (&s->lock);
    frames = s->frames_sent;
    g_mutex_unlock (&s->lock);
    g_string_append_printf (out, "%s\"%u\": %" G_GUINT64_FORMAT, first ? "" : ", ", s->id,
                            frames);
    first = FALSE;
  }
  g_string_append (out, "}}\n");
  return g_string_free (out, FALSE);
}
