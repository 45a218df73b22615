/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gsttalkinghead.c: phonemesrc ! unitselect ! mouthcompositor (+ speakersrc) !
 * avsync in one bin with an audio and a video source pad.
 */

/**
 * SECTION:element-talkinghead
 * @title: talkinghead
 *
 * The complete talking head for applications that embed it: text in (the
 * #GstThTalkingHead:text property, or the "say" action signal when live), speech
 * on the `audio` pad and the lip-synced video of the speaker on the `video` pad.
 * Inside: phonemesrc (espeak-ng) gives audio and phonemes, unitselect picks one
 * recorded mouth per frame, speakersrc plays the speaker's background video,
 * mouthcompositor stitches the mouth in, and avsync delivers both in sync.
 * "interrupt" (barge-in) stops the current utterance within a frame.
 *
 * Speech of another TTS: #GstThTalkingHead:audio-location names its audio (WAV or
 * any file decodebin reads) and #GstThTalkingHead:location its phoneme timing
 * (any format phonemesrc reads); the bin then plays that audio instead of
 * espeak-ng's, with the mouth following the timing. When the two differ in
 * length, the shorter is padded (silence, or the resting mouth) to the longer on
 * the frame grid, so the streams end together. A timing without audio-location
 * gives silence under the video.
 *
 * Without #GstThTalkingHead:database it uses the default speaker, the synthetic
 * speaker that `th-say --default-speaker` makes once and caches ($TH_CACHE_DIR, else
 * $XDG_CACHE_HOME/talkinghead); with none there, going to PAUSED fails with an
 * error that says so.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 talkinghead name=th text="Hello, how are you?" th.video ! queue ! videoconvert ! autovideosink th.audio ! queue ! audioconvert ! autoaudiosink
 * ]| Says one sentence in a window, with the default speaker.
 * |[
 * gst-launch-1.0 -e talkinghead name=th text="Hello" th.video ! queue ! videoconvert ! x264enc ! mp4mux name=mux ! mp4opusfix ! filesink location=hello.mp4 th.audio ! queue ! audioconvert ! audioresample ! opusenc ! mux.
 * ]| To an MP4 file (H.264 and Opus; mp4opusfix repairs mp4mux 1.22's Opus header, so
 * that ffmpeg and browsers decode the whole audio).
 * |[
 * gst-launch-1.0 talkinghead name=th database=speaker.thdb text="Another speaker." th.video ! queue ! videoconvert ! autovideosink th.audio ! queue ! audioconvert ! autoaudiosink
 * ]| A speaker database of your own (th-build-db makes one from recordings).
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gsttalkinghead.h"

#include "th-default-speaker.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_talking_head_debug);
#define GST_CAT_DEFAULT gst_th_talking_head_debug

enum {
  PROP_0,
  PROP_TEXT,
  PROP_DATABASE,
  PROP_VOICE,
  PROP_LANGUAGE,
  PROP_RATE,
  PROP_IS_LIVE,
  PROP_LOOKAHEAD,
  PROP_LOCATION,
  PROP_AUDIO_LOCATION,
};

enum {
  SIGNAL_SAY,
  SIGNAL_INTERRUPT,
  N_SIGNALS,
};

static guint signals[N_SIGNALS];

struct _GstThTalkingHead {
  GstBin parent;

  /* children, set in init, never changed */
  GstElement *phonemes, *units, *background, *compositor, *sync;
  GstElement *audio_queue, *phoneme_queue, *audio_out_queue;
  GstPad *audio_pad, *video_pad;  /* ghost pads */

  /* audio-location: its file branch (filesrc ! decodebin ! audioconvert !
   * audioresample) replaces phonemesrc's audio, made on NULL -> READY */
  gchar *audio_location;          /* object lock */
  GstElement *file_src, *file_decode, *file_convert, *file_resample, *tts_audio_sink;
};

static GstStaticPadTemplate audio_template = GST_STATIC_PAD_TEMPLATE ("audio",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS ("audio/x-raw"));
static GstStaticPadTemplate video_template = GST_STATIC_PAD_TEMPLATE ("video",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw"));

#define gst_th_talking_head_parent_class parent_class
G_DEFINE_TYPE (GstThTalkingHead, gst_th_talking_head, GST_TYPE_BIN);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (talkinghead, "talkinghead", GST_RANK_NONE,
    GST_TYPE_TH_TALKING_HEAD,
    GST_DEBUG_CATEGORY_INIT (gst_th_talking_head_debug, "talkinghead", 0,
        "talking-head bin"));

/* Which child a bin property belongs to, and its name there. */
static GstElement *
child_for (GstThTalkingHead *self, guint prop_id, const char **name)
{
  switch (prop_id) {
    case PROP_TEXT: *name = "text"; return self->phonemes;
    case PROP_VOICE: *name = "voice"; return self->phonemes;
    case PROP_LANGUAGE: *name = "language"; return self->phonemes;
    case PROP_RATE: *name = "rate"; return self->phonemes;
    case PROP_LOOKAHEAD: *name = "lookahead"; return self->units;
    case PROP_LOCATION: *name = "location"; return self->phonemes;
    default: return NULL;
  }
}

static void
gst_th_talking_head_set_property (GObject *object, guint prop_id, const GValue *value,
                                  GParamSpec *pspec)
{
  GstThTalkingHead *self = GST_TH_TALKING_HEAD (object);
  const char *name;
  GstElement *child;

  if (prop_id == PROP_DATABASE) {
    /* one database for the three elements that read it */
    g_object_set_property (G_OBJECT (self->units), "database", value);
    g_object_set_property (G_OBJECT (self->background), "database", value);
    g_object_set_property (G_OBJECT (self->compositor), "database", value);
    return;
  }
  if (prop_id == PROP_IS_LIVE) {
    g_object_set_property (G_OBJECT (self->phonemes), "is-live", value);
    g_object_set_property (G_OBJECT (self->background), "is-live", value);
    return;
  }
  if (prop_id == PROP_AUDIO_LOCATION) {
    GST_OBJECT_LOCK (self);
    g_free (self->audio_location);
    self->audio_location = g_value_dup_string (value);
    GST_OBJECT_UNLOCK (self);
    return;
  }
  child = child_for (self, prop_id, &name);
  if (!child) {
    G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
    return;
  }
  g_object_set_property (G_OBJECT (child), name, value);
}

static void
gst_th_talking_head_get_property (GObject *object, guint prop_id, GValue *value,
                                  GParamSpec *pspec)
{
  GstThTalkingHead *self = GST_TH_TALKING_HEAD (object);
  const char *name;
  GstElement *child;

  if (prop_id == PROP_DATABASE) {
    g_object_get_property (G_OBJECT (self->units), "database", value);
    return;
  }
  if (prop_id == PROP_IS_LIVE) {
    g_object_get_property (G_OBJECT (self->phonemes), "is-live", value);
    return;
  }
  if (prop_id == PROP_AUDIO_LOCATION) {
    GST_OBJECT_LOCK (self);
    g_value_set_string (value, self->audio_location);
    GST_OBJECT_UNLOCK (self);
    return;
  }
  child = child_for (self, prop_id, &name);
  if (!child) {
    G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
    return;
  }
  g_object_get_property (G_OBJECT (child), name, value);
}

/* No database set: the default speaker, which `th-say --default-speaker` makes once
 * (the bin does not make it: that takes a minute or more). */
static gboolean
ensure_database (GstThTalkingHead *self)
{
  g_autofree char *database = NULL;
  g_autofree char *path = NULL;

  g_object_get (self->units, "database", &database, NULL);
  if (database && *database)
    return TRUE;
  path = th_default_speaker_path ();
  if (!g_file_test (path, G_FILE_TEST_IS_REGULAR)) {
    GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND,
                       ("No speaker database: set database=FILE (or random:UNITS), or make the "
                        "default speaker once with th-say --default-speaker"),
                       ("no default speaker at %s", path));
    return FALSE;
  }
  GST_INFO_OBJECT (self, "no database set: the default speaker %s", path);
  g_object_set (self, "database", path, NULL);
  return TRUE;
}

static gboolean make_file_audio (GstThTalkingHead *self);

static GstStateChangeReturn
gst_th_talking_head_change_state (GstElement *element, GstStateChange transition)
{
  GstThTalkingHead *self = GST_TH_TALKING_HEAD (element);

  if (transition == GST_STATE_CHANGE_NULL_TO_READY && !make_file_audio (self)) {
    GST_ELEMENT_ERROR (self, CORE, MISSING_PLUGIN,
        ("Cannot play the audio file: an element is missing (filesrc, decodebin, "
         "audioconvert or audioresample)"), (NULL));
    return GST_STATE_CHANGE_FAILURE;
  }
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED && !ensure_database (self))
    return GST_STATE_CHANGE_FAILURE;
  return GST_ELEMENT_CLASS (parent_class)->change_state (element, transition);
}

static void
gst_th_talking_head_say (GstThTalkingHead *self, const char *text)
{
  g_signal_emit_by_name (self->phonemes, "say", text);
}

static void
gst_th_talking_head_interrupt (GstThTalkingHead *self)
{
  g_signal_emit_by_name (self->phonemes, "interrupt");
}

/* Copies a child's property spec under the bin, so gst-inspect shows one text. */
static void
install_from (GObjectClass *klass, guint id, const char *factory, const char *prop,
              const char *name)
{
  GstElement *e = gst_element_factory_make (factory, NULL);
  GParamSpec *spec;

  if (!e) {
    /* plugin incomplete: keep the property so set/get stay valid */
    g_object_class_install_property (klass, id,
        g_param_spec_string (name, name, "(element missing)", NULL, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS));
    return;
  }
  spec = g_object_class_find_property (G_OBJECT_GET_CLASS (e), prop);
  g_assert (spec != NULL);
  if (G_IS_PARAM_SPEC_STRING (spec))
    spec = g_param_spec_string (name, g_param_spec_get_nick (spec), g_param_spec_get_blurb (spec),
                                G_PARAM_SPEC_STRING (spec)->default_value,
                                spec->flags & (G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING
                                               | GST_PARAM_MUTABLE_READY));
  else if (G_IS_PARAM_SPEC_UINT (spec))
    spec = g_param_spec_uint (name, g_param_spec_get_nick (spec), g_param_spec_get_blurb (spec),
                              G_PARAM_SPEC_UINT (spec)->minimum, G_PARAM_SPEC_UINT (spec)->maximum,
                              G_PARAM_SPEC_UINT (spec)->default_value,
                              spec->flags & (G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING));
  else if (G_IS_PARAM_SPEC_INT (spec))
    spec = g_param_spec_int (name, g_param_spec_get_nick (spec), g_param_spec_get_blurb (spec),
                             G_PARAM_SPEC_INT (spec)->minimum, G_PARAM_SPEC_INT (spec)->maximum,
                             G_PARAM_SPEC_INT (spec)->default_value,
                             spec->flags & (G_PARAM_READWRITE | GST_PARAM_MUTABLE_PLAYING));
  else if (G_IS_PARAM_SPEC_BOOLEAN (spec))
    spec = g_param_spec_boolean (name, g_param_spec_get_nick (spec), g_param_spec_get_blurb (spec),
                                 G_PARAM_SPEC_BOOLEAN (spec)->default_value,
                                 spec->flags & (G_PARAM_READWRITE | GST_PARAM_MUTABLE_READY));
  else
    g_error ("talkinghead: unexpected type of %s::%s", factory, prop);
  g_object_class_install_property (klass, id, spec);
  gst_object_unref (gst_object_ref_sink (e));
}

static GstElement *add_child (GstThTalkingHead *self, const char *factory, const char *name);

static void
gst_th_talking_head_finalize (GObject *object)
{
  GstThTalkingHead *self = GST_TH_TALKING_HEAD (object);
  g_free (self->audio_location);
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

/* decodebin streams as soon as it is PAUSED, and the bin may set it PAUSED before
 * the elements after it: unlinked until its pad comes, it counts as a sink in the
 * bin's order. Its first buffer then met an audioconvert, audioresample, queue or
 * avsync still in READY, the push was FLUSHING, wavparse stopped without an error
 * and the pipeline never prerolled (th-say --audio hung now and then under load).
 * So the file's audio path goes to the bin's state here, before any data (decodebin
 * holds its pads until they are exposed). */
static void
sync_file_audio_path (GstThTalkingHead *self)
{
  /* downstream first, as the bin does it */
  GstElement *path[] = { self->audio_out_queue, self->sync, self->audio_queue,
                         self->file_resample, self->file_convert };

  for (guint i = 0; i < G_N_ELEMENTS (path); i++)
    gst_element_sync_state_with_parent (path[i]);
}

static void
on_decoded_pad (GstElement *decodebin, GstPad *pad, gpointer data)
{
  GstThTalkingHead *self = data;
  GstCaps *caps = gst_pad_get_current_caps (pad);
  GstPad *sink = gst_element_get_static_pad (self->file_convert, "sink");

  if (!caps)
    caps = gst_pad_query_caps (pad, NULL);
  if (g_str_has_prefix (gst_structure_get_name (gst_caps_get_structure (caps, 0)), "audio/")
      && !gst_pad_is_linked (sink)) {
    sync_file_audio_path (self);
    gst_pad_link (pad, sink);
  }
  gst_caps_unref (caps);
  gst_object_unref (sink);
}

static void
on_decoded_all (GstElement *decodebin, gpointer data)
{
  GstThTalkingHead *self = data;
  GstPad *sink = gst_element_get_static_pad (self->file_convert, "sink");

  if (!gst_pad_is_linked (sink))
    GST_ELEMENT_ERROR (self, STREAM, WRONG_TYPE,
        ("The audio file \"%s\" has no audio stream", self->audio_location), (NULL));
  gst_object_unref (sink);
}

/* audio-location set: the file's audio goes to avsync, phonemesrc's (none: it
 * plays a timing file) to a fakesink. Once; NULL -> READY. */
static gboolean
make_file_audio (GstThTalkingHead *self)
{
  g_autofree gchar *location = NULL;

  GST_OBJECT_LOCK (self);
  location = g_strdup (self->audio_location);
  GST_OBJECT_UNLOCK (self);
  if (!location || !*location || self->file_src)
    return TRUE;
  self->file_src = add_child (self, "filesrc", "audio-file");
  self->file_decode = add_child (self, "decodebin", "audio-decode");
  self->file_convert = add_child (self, "audioconvert", "audio-convert");
  self->file_resample = add_child (self, "audioresample", "audio-resample");
  self->tts_audio_sink = add_child (self, "fakesink", "tts-audio");
  if (!self->file_src || !self->file_decode || !self->file_convert || !self->file_resample
      || !self->tts_audio_sink)
    return FALSE;
  g_object_set (self->file_src, "location", location, NULL);
  g_object_set (self->tts_audio_sink, "sync", FALSE, "async", FALSE, NULL);
  g_signal_connect (self->file_decode, "pad-added", G_CALLBACK (on_decoded_pad), self);
  g_signal_connect (self->file_decode, "no-more-pads", G_CALLBACK (on_decoded_all), self);
  gst_element_unlink_pads (self->phonemes, "audio", self->audio_queue, "sink");
  return gst_element_link_pads (self->phonemes, "audio", self->tts_audio_sink, "sink")
      && gst_element_link (self->file_src, self->file_decode)
      && gst_element_link_many (self->file_convert, self->file_resample, self->audio_queue, NULL);
}

static void
gst_th_talking_head_class_init (GstThTalkingHeadClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);

  gobject_class->set_property = gst_th_talking_head_set_property;
  gobject_class->get_property = gst_th_talking_head_get_property;
  element_class->change_state = GST_DEBUG_FUNCPTR (gst_th_talking_head_change_state);

  /* The properties are the children's, under the same names (see phonemesrc,
   * unitselect, speakersrc and mouthcompositor). */
  install_from (gobject_class, PROP_TEXT, "phonemesrc", "text", "text");
  install_from (gobject_class, PROP_VOICE, "phonemesrc", "voice", "voice");
  install_from (gobject_class, PROP_LANGUAGE, "phonemesrc", "language", "language");
  install_from (gobject_class, PROP_RATE, "phonemesrc", "rate", "rate");
  install_from (gobject_class, PROP_IS_LIVE, "phonemesrc", "is-live", "is-live");
  install_from (gobject_class, PROP_DATABASE, "unitselect", "database", "database");
  install_from (gobject_class, PROP_LOOKAHEAD, "unitselect", "lookahead", "lookahead");
  install_from (gobject_class, PROP_LOCATION, "phonemesrc", "location", "location");

  /**
   * GstThTalkingHead:audio-location:
   *
   * Speech of another TTS to play instead of espeak-ng's: a WAV (or any file
   * decodebin reads), with its phoneme timing in #GstThTalkingHead:location. The
   * shorter of the two is padded to the longer on the frame grid. Set in NULL.
   */
  g_object_class_install_property (gobject_class, PROP_AUDIO_LOCATION,
      g_param_spec_string ("audio-location", "Audio file",
          "Speech of another TTS (WAV or any file decodebin reads) to play instead of "
          "espeak-ng's, its phoneme timing in location; the shorter is padded to the longer",
          NULL, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS));
  gobject_class->finalize = gst_th_talking_head_finalize;

  /**
   * GstThTalkingHead::say:
   * @text: what to say
   *
   * Queues an utterance (live mode).
   */
  signals[SIGNAL_SAY] = g_signal_new_class_handler ("say", G_TYPE_FROM_CLASS (klass),
      G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION, G_CALLBACK (gst_th_talking_head_say), NULL, NULL,
      NULL, G_TYPE_NONE, 1, G_TYPE_STRING);
  /**
   * GstThTalkingHead::interrupt:
   *
   * Barge-in: drops the current utterance; speech and mouth stop within a frame.
   */
  signals[SIGNAL_INTERRUPT] = g_signal_new_class_handler ("interrupt",
      G_TYPE_FROM_CLASS (klass), G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION,
      G_CALLBACK (gst_th_talking_head_interrupt), NULL, NULL, NULL, G_TYPE_NONE, 0);

  gst_element_class_add_static_pad_template (element_class, &audio_template);
  gst_element_class_add_static_pad_template (element_class, &video_template);
  gst_element_class_set_static_metadata (element_class, "Talking head",
      "Source/Audio/Video/Talking head",
      "Text in, speech and the lip-synced video of a recorded speaker out "
      "(phonemesrc, unitselect, speakersrc, mouthcompositor, avsync in one bin)",
      "talkinghead developers");
}

static GstElement *
add_child (GstThTalkingHead *self, const char *factory, const char *name)
{
  GstElement *e = gst_element_factory_make (factory, name);
  if (!e) {
    GST_ERROR_OBJECT (self, "element %s is missing: the talkinghead plugin is incomplete", factory);
    return NULL;
  }
  gst_bin_add (GST_BIN (self), e);
  return e;
}

static void
gst_th_talking_head_init (GstThTalkingHead *self)
{
  GstPadTemplate *templ;
  GstPad *target;

  self->phonemes = add_child (self, "phonemesrc", "phonemes");
  self->units = add_child (self, "unitselect", "units");
  self->background = add_child (self, "speakersrc", "background");
  self->compositor = add_child (self, "mouthcompositor", "compositor");
  self->sync = add_child (self, "avsync", "sync");
  /* phonemesrc pushes both pads from one thread: queues decouple them, so a
   * muxer that waits for video never blocks the phonemes that make it */
  self->audio_queue = add_child (self, "queue", "audio-queue");
  self->phoneme_queue = add_child (self, "queue", "phoneme-queue");
  /* after avsync: the audio goes on up to its end while the video's encoder
   * holds frames back until the video's EOS (x264enc's lookahead, 1.6 s, is more
   * than a default queue before the muxer holds), and avsync ends the video
   * only when the audio has ended too. Audio is small: 10 s of it. */
  self->audio_out_queue = add_child (self, "queue", "audio-out-queue");
  if (!self->phonemes || !self->units || !self->background || !self->compositor || !self->sync
      || !self->audio_queue || !self->phoneme_queue || !self->audio_out_queue)
    return;
  g_object_set (self->audio_out_queue, "max-size-buffers", 0, "max-size-bytes", 0,
                "max-size-time", (guint64) 10 * GST_SECOND, NULL);
  /* each utterance's phonemes go ahead at once and unitselect searches it whole:
   * batch quality and no lookahead latency (the phoneme queue takes them) */
  g_object_set (self->phonemes, "whole-utterances", TRUE, NULL);
  g_object_set (self->audio_queue, "max-size-buffers", 0, "max-size-bytes", 0,
                "max-size-time", (guint64) 3 * GST_SECOND, NULL);
  g_object_set (self->phoneme_queue, "max-size-buffers", 0, "max-size-bytes", 0,
                "max-size-time", (guint64) 3 * GST_SECOND, NULL);

  gst_element_link_pads (self->phonemes, "phonemes", self->phoneme_queue, "sink");
  gst_element_link_pads (self->phoneme_queue, "src", self->units, "sink");
  gst_element_link_pads (self->units, "src", self->compositor, "units");
  gst_element_link_pads (self->background, "src", self->compositor, "video");
  gst_element_link_pads (self->compositor, "src", self->sync, "vsink");
  gst_element_link_pads (self->phonemes, "audio", self->audio_queue, "sink");
  gst_element_link_pads (self->audio_queue, "src", self->sync, "asink");
  gst_element_link_pads (self->sync, "asrc", self->audio_out_queue, "sink");

  target = gst_element_get_static_pad (self->audio_out_queue, "src");
  templ = gst_static_pad_template_get (&audio_template);
  self->audio_pad = gst_ghost_pad_new_from_template ("audio", target, templ);
  gst_object_unref (templ);
  gst_object_unref (target);
  target = gst_element_get_static_pad (self->sync, "vsrc");
  templ = gst_static_pad_template_get (&video_template);
  self->video_pad = gst_ghost_pad_new_from_template ("video", target, templ);
  gst_object_unref (templ);
  gst_object_unref (target);
  gst_element_add_pad (GST_ELEMENT (self), self->audio_pad);
  gst_element_add_pad (GST_ELEMENT (self), self->video_pad);
}
