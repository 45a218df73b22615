/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* gstphonemesrc.c: the phoneme source of the talking head. */

/**
 * SECTION:element-phonemesrc
 * @title: phonemesrc
 *
 * phonemesrc is where a talking-head pipeline starts. It speaks text with
 * espeak-ng, or plays the phoneme timings of a file, and puts out what it says on
 * two always source pads:
 *
 * - `phonemes`: application/x-th-phonemes, alphabet=espeak for text (the alphabet
 *   of the file otherwise, e.g. arpabet or ipa for a TextGrid, polly for Polly
 *   speech marks). One buffer per phoneme: PTS = start, DURATION = length, the
 *   payload one ThPhonemeRecord (lib/th-stream.h): the symbol as the source wrote
 *   it (unknown symbols pass unchanged, unitselect maps them) and the
 *   ThSegmentFlags (word start, stress, pause).
 * - `audio`: audio/x-raw, S16LE, 22050 Hz, mono: the speech of the same synthesis,
 *   in buffers of at most 882 samples (40 ms, one video frame at 25 fps) with PTS,
 *   DURATION, OFFSET and OFFSET_END counted in samples, so the audio and the
 *   phonemes agree to the sample and nothing drifts.
 *
 * Pauses that the speech itself contains (espeak-ng's `_` and `_:`, `sil` or `sp`
 * in a TextGrid) are phoneme buffers with the pause flag: they belong to the
 * utterance and unitselect gives them the rest mouth. Time that no phoneme covers,
 * that is the holes of a timing file and the silence between live utterances,
 * travels as GAP events of at most 40 ms each.
 *
 * One thread produces both outputs in time order (a phoneme before the audio it
 * overlaps); each pad has a thread of its own that pushes them through a short
 * queue (200 ms). So a sink on each branch prerolls without a queue element in
 * the pipeline, and the two pads never drift more than 200 ms apart: an
 * aggregator downstream that waits for both never starves.
 *
 * ## From text
 * With #GstThPhonemeSrc:text set, the element synthesizes the text once (many
 * times faster than real time) and sends it, then EOS on both pads. Texts given
 * with the #GstThPhonemeSrc::say signal before the end follow it. The voice is
 * #GstThPhonemeSrc:language with the variant #GstThPhonemeSrc:voice, at
 * #GstThPhonemeSrc:rate and #GstThPhonemeSrc:pitch. Text that is empty or only
 * white space is an error.
 *
 * ## From a timing file
 * With #GstThPhonemeSrc:location set (and no text), the phonemes come from a
 * timing file: Praat TextGrid, HTK .lab, Amazon Polly speech marks, Festival or
 * MaryTTS segments, GRID .align or the project's JSON, the format detected from the
 * content. A file of words only (Polly word marks, a GRID .align, Azure word
 * boundaries) gets phonemes inside each word: the word as the voice
 * (#GstThPhonemeSrc:language, #GstThPhonemeSrc:voice) speaks it, its phonemes
 * spread over the word's interval (alphabet=espeak). The audio comes from
 * elsewhere (`filesrc ! wavparse`): the audio pad only gets stream-start, caps,
 * segment and EOS. A file that cannot be read or parsed, or that has neither
 * phonemes, visemes nor words, fails the change to PAUSED with an error message.
 *
 * ## Live
 * With #GstThPhonemeSrc:is-live, the element is a live source (no preroll; it
 * answers the LATENCY query with 40 ms, one audio buffer) and paces its output
 * against the pipeline clock. Utterances come from #GstThPhonemeSrc:text and the
 * #GstThPhonemeSrc::say signal and are spoken one after the other; between them
 * time goes on: GAP events on the phonemes pad and silent audio buffers (flagged
 * GAP) of 40 ms, so a live pipeline never stalls. The #GstThPhonemeSrc::interrupt
 * signal (barge-in) drops the utterance being spoken within 40 ms: FLUSH_START
 * and FLUSH_STOP (without resetting the running time) go down both pads, then a
 * new segment that continues at the current position, then silence; the
 * utterances queued after it are still spoken. A live element never sends EOS
 * from text; from a timing file it does once the file has been played.
 *
 * ## Whole utterances
 * Both sources know an utterance's phonemes all at once. With
 * #GstThPhonemeSrc:whole-utterances (the default) the element says so in its caps
 * (`utterances=whole`) and sends all phonemes of an utterance as soon as it is
 * synthesized (or the timing file read), with their own future timestamps, then
 * the custom downstream event `th-utterance-complete` (serialized, field "end":
 * the utterance's end in stream time; TH_UTTERANCE_COMPLETE_EVENT in
 * lib/th-stream.h). unitselect then searches the utterance at once, with the
 * batch search's result and without waiting for its lookahead, and reports only
 * half a frame of latency. The audio and the GAP events keep their pace. With it
 * off, each phoneme leaves when its tick is due, as a streaming TTS would send it.
 *
 * When an utterance has been sent (or interrupted) the element posts an element
 * message "phonemesrc-utterance-end" with the fields "position" (guint64, stream
 * time in ns) and "interrupted" (gboolean), so applications know when to speak on.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 phonemesrc text="Hello world" name=s s.audio ! audioconvert ! autoaudiosink s.phonemes ! fakesink
 * ]| Speaks "Hello world" and throws the phonemes away.
 * |[
 * gst-launch-1.0 phonemesrc text="Hello world" voice=f2 rate=140 name=s s.audio ! wavenc ! filesink location=hello.wav s.phonemes ! fakesink silent=false -v
 * ]| Speaks slowly in a female voice into hello.wav and prints every phoneme buffer.
 * |[
 * gst-launch-1.0 phonemesrc location=tests/fixtures/timing/hello-short.TextGrid name=s s.phonemes ! fakesink silent=false -v filesrc location=hello.wav ! wavparse ! audioconvert ! autoaudiosink
 * ]| Phonemes from a Praat TextGrid (run in the project's source folder), the audio
 * from a WAV file.
 * |[
 * gst-launch-1.0 phonemesrc is-live=true text="I am live now." name=s s.audio ! audioconvert ! autoaudiosink s.phonemes ! fakesink
 * ]| A live source: says its text, then silence until stopped. Applications
 * queue more with `g_signal_emit_by_name (src, "say", "More text.")` and barge in
 * with `g_signal_emit_by_name (src, "interrupt")`.
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstphonemesrc.h"

#include <string.h>

#include <gst/audio/audio.h>
#include <gst/base/gstdataqueue.h>
#include <gst/base/gstflowcombiner.h>

#include "th-align.h"
#include "th-stream.h"
#include "th-timing.h"
#include "th-tts.h"

GST_DEBUG_CATEGORY_STATIC (gst_th_phoneme_src_debug);
#define GST_CAT_DEFAULT gst_th_phoneme_src_debug

/* espeak-ng's rate, in the templates; th_tts_sample_rate () must agree */
#define AUDIO_RATE 22050
/* samples per audio buffer: 40 ms, one video frame at 25 fps */
#define CHUNK_SAMPLES 882
#define CHUNK_DURATION (40 * GST_MSECOND)
/* how far a pad's output may lag behind the production */
#define QUEUE_MAX_TIME (200 * GST_MSECOND)
#define QUEUE_MAX_ITEMS 64

#define DEFAULT_TEXT NULL
#define DEFAULT_LOCATION NULL
#define DEFAULT_LANGUAGE "en"
#define DEFAULT_VOICE NULL
#define DEFAULT_RATE 175
#define MIN_RATE 80
#define MAX_RATE 450
#define DEFAULT_PITCH 50
#define DEFAULT_IS_LIVE FALSE
#define DEFAULT_WHOLE_UTTERANCES FALSE

enum
{
  PROP_0,
  PROP_TEXT,
  PROP_LOCATION,
  PROP_LANGUAGE,
  PROP_VOICE,
  PROP_RATE,
  PROP_PITCH,
  PROP_IS_LIVE,
  PROP_WHOLE_UTTERANCES,
};

enum
{
  SIGNAL_SAY,
  SIGNAL_INTERRUPT,
  LAST_SIGNAL
};

static guint gst_th_phoneme_src_signals[LAST_SIGNAL];

/* One utterance being sent: a synthesis, or the timing file. */
typedef struct
{
  ThTiming *timing;       /* the phonemes, times from the utterance start, owned */
  gint16 *samples;        /* the speech (g_free), NULL from a timing file */
  gsize n_samples;        /* of samples */
  guint64 start_sample;   /* audio sample counter at the utterance start */
  guint64 end_sample;     /* at its end: start + MAX (n_samples, end of the timing) */
  GstClockTime start;     /* ns of stream time at the start */
  GstClockTime end;       /* ns of stream time at the end */
  guint next;             /* next segment of timing to send */
  gboolean tts;           /* spoken from text (interrupt applies) */
  gboolean completed;     /* whole mode: th-utterance-complete sent */
} Utterance;

struct _GstThPhonemeSrc
{
  GstElement parent;

  GstPad *phonemes_pad;   /* always src pad: application/x-th-phonemes */
  GstPad *audio_pad;      /* always src pad: audio/x-raw S16 22050 Hz mono */

  /* properties: object lock */
  gchar *text;            /* first utterance, UTF-8, may be NULL */
  gchar *location;        /* timing file, may be NULL */
  gchar *language;        /* espeak-ng voice name, e.g. "en", "de" */
  gchar *voice;           /* variant ("m3") or full voice name ("en-us+f2"), may be NULL */
  gint rate;              /* words per minute */
  gint pitch;             /* 0..99 */
  gboolean is_live;
  gboolean whole_utterances;

  /* control, between the signals, the state changes and the streaming thread:
   * object lock; cond is signalled whenever one of them changes */
  GCond cond;
  GQueue utterances;      /* of gchar *, texts waiting to be spoken */
  gboolean active;        /* READY -> PAUSED done, until PAUSED -> READY */
  gboolean live;          /* is_live as latched at READY -> PAUSED */
  gboolean file_mode;     /* playing the timing file, latched at READY -> PAUSED */
  gboolean whole;         /* whole_utterances as latched at READY -> PAUSED */
  gboolean playing;       /* in PLAYING: a live source runs only then */
  gboolean flushing;      /* stopping: the streaming thread must return */
  gboolean speaking;      /* a spoken utterance is being synthesized or sent */
  gboolean interrupt;     /* barge-in asked for the utterance being spoken */
  gboolean done;          /* EOS sent (or non-live: due), nothing more is spoken */
  gboolean eos_pending;   /* the application sent EOS: end the stream now */
  GstClockID clock_id;    /* the pending wait of the streaming thread, or NULL */

  /* what the pads' tasks push: both outputs meet downstream apart (a sink of
   * each prerolls on its own), but never more than QUEUE_MAX_TIME apart */
  GstDataQueue *phonemes_queue;
  GstDataQueue *audio_queue;
  GstFlowCombiner *flow_combiner; /* object lock */
  GstFlowReturn flow_ret; /* object lock: combined downstream flow, once not OK */
  gboolean error_posted;  /* object lock: an error message is on the bus */

  /* the producer task: created at READY -> PAUSED, joined at PAUSED -> READY */
  GstTask *task;
  GRecMutex task_lock;

  /* producer thread (and the state changes while it is not running) */
  ThTiming *file_timing;  /* read at READY -> PAUSED in file mode, until sent */
  ThAlphabet alphabet;    /* of the phonemes caps */
  Utterance *current;     /* being sent, or NULL */
  gboolean started;       /* stream-start, caps and segment sent */
  gboolean phonemes_discont; /* mark the next phoneme buffer DISCONT */
  gboolean audio_discont; /* mark the next audio buffer DISCONT */
  guint64 sample;         /* audio samples sent so far (the audio position) */
  GstClockTime position;  /* ns of stream time up to which both pads have data */
  GstClockTime phonemes_end; /* ns: the phonemes pad is covered up to here */
};

static GstStaticPadTemplate phonemes_template = GST_STATIC_PAD_TEMPLATE ("phonemes",
    GST_PAD_SRC,
    GST_PAD_ALWAYS,
    GST_STATIC_CAPS (TH_PHONEMES_CAPS_NAME ", alphabet = (string) "
        "{ espeak, ipa, arpabet, sampa, polly, azure, internal }"));

static GstStaticPadTemplate audio_template = GST_STATIC_PAD_TEMPLATE ("audio",
    GST_PAD_SRC,
    GST_PAD_ALWAYS,
    GST_STATIC_CAPS ("audio/x-raw, format = (string) " GST_AUDIO_NE (S16) ", "
        "rate = (int) 22050, channels = (int) 1, layout = (string) interleaved"));

#define gst_th_phoneme_src_parent_class parent_class
G_DEFINE_TYPE (GstThPhonemeSrc, gst_th_phoneme_src, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE (phonemesrc, "phonemesrc", GST_RANK_NONE,
    GST_TYPE_TH_PHONEME_SRC);

static void gst_th_phoneme_src_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec);
static void gst_th_phoneme_src_get_property (GObject * object, guint prop_id,
    GValue * value, GParamSpec * pspec);
static void gst_th_phoneme_src_finalize (GObject * object);
static GstStateChangeReturn gst_th_phoneme_src_change_state (GstElement * element,
    GstStateChange transition);
static gboolean gst_th_phoneme_src_src_query (GstPad * pad, GstObject * parent,
    GstQuery * query);
static gboolean gst_th_phoneme_src_src_event (GstPad * pad, GstObject * parent,
    GstEvent * event);
static gboolean gst_th_phoneme_src_send_event (GstElement * element,
    GstEvent * event);
static void gst_th_phoneme_src_say (GstThPhonemeSrc * self, const gchar * text);
static void gst_th_phoneme_src_interrupt (GstThPhonemeSrc * self);
static void gst_th_phoneme_src_loop (gpointer user_data);
static void gst_th_phoneme_src_pad_loop (gpointer user_data);

static void
gst_th_phoneme_src_class_init (GstThPhonemeSrcClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);

  GST_DEBUG_CATEGORY_INIT (gst_th_phoneme_src_debug, "phonemesrc", 0,
      "talking head: text or timing file to phonemes and speech");

  gobject_class->set_property = gst_th_phoneme_src_set_property;
  gobject_class->get_property = gst_th_phoneme_src_get_property;
  gobject_class->finalize = gst_th_phoneme_src_finalize;

  /**
   * GstThPhonemeSrc:text:
   *
   * The text to speak (UTF-8). Without #GstThPhonemeSrc:is-live it is spoken once,
   * then EOS; in live mode it is the first utterance. Set while PAUSED or PLAYING,
   * it is queued as one more utterance, as #GstThPhonemeSrc::say does. It wins over
   * #GstThPhonemeSrc:location.
   */
  g_object_class_install_property (gobject_class, PROP_TEXT,
      g_param_spec_string ("text", "Text",
          "Text to speak with espeak-ng (UTF-8). Non-live: spoken once, then EOS; "
          "live: the first utterance. Set while PAUSED or PLAYING it is queued as "
          "one more utterance, like the say signal. Wins over location",
          DEFAULT_TEXT, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
          GST_PARAM_MUTABLE_PLAYING));

  /**
   * GstThPhonemeSrc:location:
   *
   * A phoneme timing file to play instead of text: Praat TextGrid, HTK .lab,
   * Amazon Polly speech marks, Festival or MaryTTS segments, GRID .align or the
   * project's JSON, detected from the content. Only the phonemes pad carries data.
   */
  g_object_class_install_property (gobject_class, PROP_LOCATION,
      g_param_spec_string ("location", "Timing file",
          "Phoneme timing file to play when text is not set: TextGrid, HTK .lab, "
          "Polly speech marks, Festival/MaryTTS, GRID .align or JSON (detected from "
          "the content). Only the phonemes pad carries data; the audio comes from "
          "elsewhere (filesrc ! wavparse)",
          DEFAULT_LOCATION, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
          GST_PARAM_MUTABLE_READY));

  /**
   * GstThPhonemeSrc:language:
   *
   * The espeak-ng language (voice name), e.g. en, en-us, de, fr; `espeak-ng
   * --voices` lists them. Applies from the next utterance on.
   */
  g_object_class_install_property (gobject_class, PROP_LANGUAGE,
      g_param_spec_string ("language", "Language",
          "espeak-ng language (voice name): en, en-us, de, fr ... (espeak-ng "
          "--voices). Applies from the next utterance",
          DEFAULT_LANGUAGE, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
          GST_PARAM_MUTABLE_PLAYING));

  /**
   * GstThPhonemeSrc:voice:
   *
   * The espeak-ng voice variant, spoken as language+variant: m1 .. m7, f1 .. f5,
   * croak, klatt, whisper ... (`espeak-ng --voices=variant`). A value that holds a
   * "+" (e.g. en-us+f2) is a full espeak-ng voice name and replaces
   * #GstThPhonemeSrc:language. NULL or empty: the language's own voice.
   */
  g_object_class_install_property (gobject_class, PROP_VOICE,
      g_param_spec_string ("voice", "Voice",
          "espeak-ng voice variant, used as language+variant: m1..m7, f1..f5, croak, "
          "klatt, whisper ... (espeak-ng --voices=variant). A value with a '+' "
          "(en-us+f2) is a full voice name and replaces language. Empty: the "
          "language's own voice. Applies from the next utterance",
          DEFAULT_VOICE, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
          GST_PARAM_MUTABLE_PLAYING));

  /**
   * GstThPhonemeSrc:rate:
   *
   * The speaking rate in words per minute.
   */
  g_object_class_install_property (gobject_class, PROP_RATE,
      g_param_spec_int ("rate", "Rate",
          "Speaking rate in words per minute. Applies from the next utterance",
          MIN_RATE, MAX_RATE, DEFAULT_RATE, G_PARAM_READWRITE |
          G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));

  /**
   * GstThPhonemeSrc:pitch:
   *
   * The base pitch of the voice, 0 (low) .. 99 (high).
   */
  g_object_class_install_property (gobject_class, PROP_PITCH,
      g_param_spec_int ("pitch", "Pitch",
          "Base pitch of the voice, 0 (low) .. 99 (high). Applies from the next "
          "utterance", 0, 99, DEFAULT_PITCH, G_PARAM_READWRITE |
          G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING));

  /**
   * GstThPhonemeSrc:is-live:
   *
   * Whether to act as a live source: no preroll, output paced by the clock, text
   * taken at run time from #GstThPhonemeSrc::say, GAP and silence between
   * utterances, no EOS.
   */
  g_object_class_install_property (gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean ("is-live", "Is live",
          "Live source: no preroll, output paced by the clock, utterances queued "
          "from text and the say signal, GAP events and silence between them "
          "(never EOS from text), interrupt to barge in",
          DEFAULT_IS_LIVE, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
          GST_PARAM_MUTABLE_READY));

  /**
   * GstThPhonemeSrc::say:
   * @src: the phonemesrc
   * @text: the text to speak (UTF-8)
   *
   * Queues an utterance. It is spoken when the ones before it are done; a live
   * source starts it within 40 ms when idle. Ignored after EOS and when playing a
   * timing file.
   */
  gst_th_phoneme_src_signals[SIGNAL_SAY] =
      g_signal_new_class_handler ("say", G_TYPE_FROM_CLASS (klass),
      G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION,
      G_CALLBACK (gst_th_phoneme_src_say), NULL, NULL, NULL,
      G_TYPE_NONE, 1, G_TYPE_STRING);

  /**
   * GstThPhonemeSrc::interrupt:
   * @src: the phonemesrc
   *
   * Barge-in: drops the utterance being spoken (nothing when none is). Its output
   * stops within 40 ms: FLUSH_START and FLUSH_STOP go down both pads, then a new
   * segment at the current position. Queued utterances are spoken after it.
   */
  gst_th_phoneme_src_signals[SIGNAL_INTERRUPT] =
      g_signal_new_class_handler ("interrupt", G_TYPE_FROM_CLASS (klass),
      G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION,
      G_CALLBACK (gst_th_phoneme_src_interrupt), NULL, NULL, NULL, G_TYPE_NONE, 0);

  /**
   * GstThPhonemeSrc:whole-utterances:
   *
   * Whether to send each utterance's phonemes as soon as they are known (caps
   * utterances=whole, then the th-utterance-complete event) so that unitselect
   * searches the whole utterance at once; FALSE sends each phoneme when it is due,
   * as a streaming TTS would (unitselect then decides with its bounded lookahead).
   */
  g_object_class_install_property (gobject_class, PROP_WHOLE_UTTERANCES,
      g_param_spec_boolean ("whole-utterances", "Whole utterances",
          "Send an utterance's phonemes as soon as they are known (caps "
          "utterances=whole, then a th-utterance-complete event): unitselect "
          "searches it at once, without lookahead latency. FALSE: each phoneme "
          "when it is due, as a streaming TTS sends them",
          DEFAULT_WHOLE_UTTERANCES, G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
          GST_PARAM_MUTABLE_READY));

  gst_element_class_add_static_pad_template (element_class, &phonemes_template);
  gst_element_class_add_static_pad_template (element_class, &audio_template);
  gst_element_class_set_static_metadata (element_class, "Phoneme source",
      "Source/Audio",
      "Speaks text with espeak-ng, or plays a phoneme timing file: timed "
      "phonemes and speech audio on two pads, offline or live",
      "talkinghead project <https://example.org/talkinghead>");

  element_class->change_state = GST_DEBUG_FUNCPTR (gst_th_phoneme_src_change_state);
  element_class->send_event = GST_DEBUG_FUNCPTR (gst_th_phoneme_src_send_event);
}

static GstPad *
new_src_pad (GstThPhonemeSrc * self, GstStaticPadTemplate * templ)
{
  GstPad *pad = gst_pad_new_from_static_template (templ, templ->name_template);

  gst_pad_set_query_function (pad, GST_DEBUG_FUNCPTR (gst_th_phoneme_src_src_query));
  gst_pad_set_event_function (pad, GST_DEBUG_FUNCPTR (gst_th_phoneme_src_src_event));
  gst_pad_use_fixed_caps (pad);
  gst_element_add_pad (GST_ELEMENT (self), pad);
  return pad;
}

static gboolean
queue_full (GstDataQueue * queue, guint visible, guint bytes, guint64 time,
    gpointer checkdata)
{
  return visible >= QUEUE_MAX_ITEMS || time >= QUEUE_MAX_TIME;
}

static void
gst_th_phoneme_src_init (GstThPhonemeSrc * self)
{
  self->phonemes_pad = new_src_pad (self, &phonemes_template);
  self->audio_pad = new_src_pad (self, &audio_template);

  self->text = g_strdup (DEFAULT_TEXT);
  self->location = g_strdup (DEFAULT_LOCATION);
  self->language = g_strdup (DEFAULT_LANGUAGE);
  self->voice = g_strdup (DEFAULT_VOICE);
  self->rate = DEFAULT_RATE;
  self->pitch = DEFAULT_PITCH;
  self->is_live = DEFAULT_IS_LIVE;
  self->whole_utterances = DEFAULT_WHOLE_UTTERANCES;

  g_cond_init (&self->cond);
  g_queue_init (&self->utterances);
  g_rec_mutex_init (&self->task_lock);

  self->phonemes_queue = gst_data_queue_new (queue_full, NULL, NULL, self);
  self->audio_queue = gst_data_queue_new (queue_full, NULL, NULL, self);
  gst_data_queue_set_flushing (self->phonemes_queue, TRUE);
  gst_data_queue_set_flushing (self->audio_queue, TRUE);
  self->flow_combiner = gst_flow_combiner_new ();
  gst_flow_combiner_add_pad (self->flow_combiner, self->phonemes_pad);
  gst_flow_combiner_add_pad (self->flow_combiner, self->audio_pad);

  GST_OBJECT_FLAG_SET (self, GST_ELEMENT_FLAG_SOURCE);
}

static void
utterance_free (Utterance * u)
{
  if (u == NULL)
    return;
  th_timing_free (u->timing);
  g_free (u->samples);
  g_free (u);
}

static void
gst_th_phoneme_src_finalize (GObject * object)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (object);

  g_free (self->text);
  g_free (self->location);
  g_free (self->language);
  g_free (self->voice);
  g_queue_clear_full (&self->utterances, g_free);
  g_cond_clear (&self->cond);
  g_rec_mutex_clear (&self->task_lock);
  gst_flow_combiner_free (self->flow_combiner);
  g_object_unref (self->phonemes_queue);
  g_object_unref (self->audio_queue);
  utterance_free (self->current);
  g_clear_pointer (&self->file_timing, th_timing_free);

  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static gboolean
text_is_blank (const gchar * text)
{
  if (text == NULL)
    return TRUE;
  for (const gchar * p = text; *p; p++)
    if (!g_ascii_isspace (*p))
      return FALSE;
  return TRUE;
}

/* Queues TEXT; object lock held. */
static void
queue_text_locked (GstThPhonemeSrc * self, const gchar * text)
{
  if (self->done || self->file_mode) {
    GST_WARNING_OBJECT (self, "not speaking \"%s\": %s", text,
        self->done ? "the stream has ended" : "playing a timing file");
    return;
  }
  g_queue_push_tail (&self->utterances, g_strdup (text));
  /* an idle live source starts it in the tick it waits for (not sent yet) */
  if (!self->speaking && self->clock_id)
    gst_clock_id_unschedule (self->clock_id);
  g_cond_broadcast (&self->cond);
}

static void
gst_th_phoneme_src_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (object);

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_TEXT:
      g_free (self->text);
      self->text = g_value_dup_string (value);
      if (self->active && !text_is_blank (self->text))
        queue_text_locked (self, self->text);
      break;
    case PROP_LOCATION:
      g_free (self->location);
      self->location = g_value_dup_string (value);
      break;
    case PROP_LANGUAGE:
      g_free (self->language);
      self->language = g_value_dup_string (value);
      break;
    case PROP_VOICE:
      g_free (self->voice);
      self->voice = g_value_dup_string (value);
      break;
    case PROP_RATE:
      self->rate = g_value_get_int (value);
      break;
    case PROP_PITCH:
      self->pitch = g_value_get_int (value);
      break;
    case PROP_IS_LIVE:
      self->is_live = g_value_get_boolean (value);
      break;
    case PROP_WHOLE_UTTERANCES:
      self->whole_utterances = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_th_phoneme_src_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (object);

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_TEXT:
      g_value_set_string (value, self->text);
      break;
    case PROP_LOCATION:
      g_value_set_string (value, self->location);
      break;
    case PROP_LANGUAGE:
      g_value_set_string (value, self->language);
      break;
    case PROP_VOICE:
      g_value_set_string (value, self->voice);
      break;
    case PROP_RATE:
      g_value_set_int (value, self->rate);
      break;
    case PROP_PITCH:
      g_value_set_int (value, self->pitch);
      break;
    case PROP_IS_LIVE:
      g_value_set_boolean (value, self->is_live);
      break;
    case PROP_WHOLE_UTTERANCES:
      g_value_set_boolean (value, self->whole_utterances);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* ---- signals ------------------------------------------------------------ */

static void
gst_th_phoneme_src_say (GstThPhonemeSrc * self, const gchar * text)
{
  if (text_is_blank (text)) {
    GST_WARNING_OBJECT (self, "say: nothing to say");
    return;
  }
  GST_DEBUG_OBJECT (self, "say \"%s\"", text);
  GST_OBJECT_LOCK (self);
  queue_text_locked (self, text);
  GST_OBJECT_UNLOCK (self);
}

static void
gst_th_phoneme_src_interrupt (GstThPhonemeSrc * self)
{
  GST_OBJECT_LOCK (self);
  if (self->speaking) {
    GST_DEBUG_OBJECT (self, "interrupt");
    self->interrupt = TRUE;
    if (self->clock_id)
      gst_clock_id_unschedule (self->clock_id);
    g_cond_broadcast (&self->cond);
  } else {
    GST_DEBUG_OBJECT (self, "interrupt: not speaking");
  }
  GST_OBJECT_UNLOCK (self);
}

/* EOS sent to the element (gst-launch-1.0 -e, an application stopping a live
 * source): the stream ends at once, in the middle of an utterance too. */
static gboolean
gst_th_phoneme_src_send_event (GstElement * element, GstEvent * event)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (element);

  if (GST_EVENT_TYPE (event) == GST_EVENT_EOS) {
    GST_DEBUG_OBJECT (self, "EOS requested");
    GST_OBJECT_LOCK (self);
    self->eos_pending = TRUE;
    if (self->clock_id)
      gst_clock_id_unschedule (self->clock_id);
    g_cond_broadcast (&self->cond);
    GST_OBJECT_UNLOCK (self);
    gst_event_unref (event);
    return TRUE;
  }
  return GST_ELEMENT_CLASS (parent_class)->send_event (element, event);
}

/* ---- pads --------------------------------------------------------------- */

static gboolean
gst_th_phoneme_src_src_query (GstPad * pad, GstObject * parent, GstQuery * query)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (parent);

  switch (GST_QUERY_TYPE (query)) {
    case GST_QUERY_LATENCY:{
      gboolean live;

      GST_OBJECT_LOCK (self);
      live = self->active ? self->live : self->is_live;
      GST_OBJECT_UNLOCK (self);
      /* a buffer leaves when its last sample is due: one buffer late */
      gst_query_set_latency (query, live, live ? CHUNK_DURATION : 0,
          GST_CLOCK_TIME_NONE);
      GST_DEBUG_OBJECT (pad, "latency: live %d", live);
      return TRUE;
    }
    case GST_QUERY_CAPS:{
      GstCaps *caps, *filter;
      gboolean whole;

      if (pad != self->phonemes_pad || gst_pad_has_current_caps (pad))
        return gst_pad_query_default (pad, parent, query);
      /* before the caps are sent (a live pipeline asks for the latency first):
       * what they will say about whole utterances, so unitselect can answer */
      GST_OBJECT_LOCK (self);
      whole = self->active ? self->whole : self->whole_utterances;
      GST_OBJECT_UNLOCK (self);
      caps = gst_pad_get_pad_template_caps (pad);
      if (whole) {
        caps = gst_caps_make_writable (caps);
        gst_caps_set_simple (caps, TH_PHONEMES_UTTERANCES_FIELD, G_TYPE_STRING,
        TH_PHONEMES_UTTERANCES_WHOLE, NULL);
      }
      gst_query_parse_caps (query, &filter);
      if (filter) {
        GstCaps *both = gst_caps_intersect_full (filter, caps, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref (caps);
        caps = both;
      }
      gst_query_set_caps_result (query, caps);
      gst_caps_unref (caps);
      return TRUE;
    }
    default:
      return gst_pad_query_default (pad, parent, query);
  }
}

static gboolean
gst_th_phoneme_src_src_event (GstPad * pad, GstObject * parent, GstEvent * event)
{
  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_SEEK:
      GST_DEBUG_OBJECT (pad, "seeking is not supported");
      gst_event_unref (event);
      return FALSE;
    default:
      return gst_pad_event_default (pad, parent, event);
  }
}

/* ---- streaming ---------------------------------------------------------- */

static GstClockTime
samples_to_time (guint64 samples)
{
  return gst_util_uint64_scale_round (samples, GST_SECOND, AUDIO_RATE);
}

static guint64
time_to_samples (GstClockTime time)
{
  return gst_util_uint64_scale_round (time, AUDIO_RATE, GST_SECOND);
}

/* SYMBOL cut to the record's size on a character boundary. */
static void
copy_symbol (char *dest, const char *symbol)
{
  gsize len = strlen (symbol);

  if (len > TH_PHONEME_SYMBOL_MAX) {
    len = TH_PHONEME_SYMBOL_MAX;
    while (len > 0 && (symbol[len] & 0xc0) == 0x80)
      len--;
  }
  memcpy (dest, symbol, len);
  dest[len] = '\0';
}

static void
item_free (GstDataQueueItem * item)
{
  if (item->object)
    gst_mini_object_unref (item->object);
  g_free (item);
}

/* Hands OBJ (a buffer or an event, DURATION ns of data) to the task of the pad
 * of QUEUE; blocks while that queue is full. FLUSHING when stopping, otherwise
 * the combined flow of the pushes so far. */
static GstFlowReturn
enqueue_item (GstThPhonemeSrc * self, GstDataQueue * queue, gpointer obj,
    GstClockTime duration, gboolean visible)
{
  GstDataQueueItem *item = g_new0 (GstDataQueueItem, 1);
  GstFlowReturn ret;

  item->object = GST_MINI_OBJECT_CAST (obj);
  item->size = GST_IS_BUFFER (obj) ? gst_buffer_get_size (GST_BUFFER_CAST (obj)) : 0;
  item->duration = duration;
  item->visible = visible;
  item->destroy = (GDestroyNotify) item_free;
  if (!gst_data_queue_push (queue, item)) {
    item_free (item);
    return GST_FLOW_FLUSHING;
  }
  GST_OBJECT_LOCK (self);
  ret = self->flow_ret;
  GST_OBJECT_UNLOCK (self);
  return ret;
}

static GstFlowReturn
enqueue (GstThPhonemeSrc * self, GstDataQueue * queue, gpointer obj,
    GstClockTime duration)
{
  return enqueue_item (self, queue, obj, duration, TRUE);
}

/* A phoneme sent ahead of its time (whole mode): it does not count towards the
 * queue's fill level, or the producer would block on a whole utterance before it
 * sends the audio that a sink needs to preroll. */
static GstFlowReturn
enqueue_ahead (GstThPhonemeSrc * self, gpointer obj)
{
  return enqueue_item (self, self->phonemes_queue, obj, 0, FALSE);
}

static GstFlowReturn
enqueue_event_both (GstThPhonemeSrc * self, GstEvent * event)
{
  GstFlowReturn ret;

  enqueue (self, self->phonemes_queue, gst_event_ref (event), 0);
  ret = enqueue (self, self->audio_queue, event, 0);
  return ret == GST_FLOW_FLUSHING ? ret : GST_FLOW_OK;
}

/* The task of each pad: pushes what the producer queued. */
static void
gst_th_phoneme_src_pad_loop (gpointer user_data)
{
  GstPad *pad = GST_PAD_CAST (user_data);
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (GST_OBJECT_PARENT (pad));
  GstDataQueue *queue = pad == self->phonemes_pad ? self->phonemes_queue :
      self->audio_queue;
  GstDataQueueItem *item;
  GstMiniObject *obj;

  if (!gst_data_queue_pop (queue, &item))
    goto pause;                 /* stopping, or an interrupt flushes */
  obj = g_steal_pointer (&item->object);
  item->destroy (item);

  if (GST_IS_BUFFER (obj)) {
    GstFlowReturn ret = gst_pad_push (pad, GST_BUFFER_CAST (obj));
    gboolean post = FALSE;

    GST_OBJECT_LOCK (self);
    ret = gst_flow_combiner_update_pad_flow (self->flow_combiner, pad, ret);
    if (ret != GST_FLOW_OK && ret != GST_FLOW_FLUSHING &&
        self->flow_ret == GST_FLOW_OK) {
      self->flow_ret = ret;
      post = (ret == GST_FLOW_NOT_LINKED || ret < GST_FLOW_EOS) && !self->error_posted;
      self->error_posted |= post;
    }
    GST_OBJECT_UNLOCK (self);
    if (ret != GST_FLOW_OK)
      GST_DEBUG_OBJECT (pad, "push: %s", gst_flow_get_name (ret));
    if (post)
      GST_ELEMENT_FLOW_ERROR (self, ret);
  } else {
    GstEvent *event = GST_EVENT_CAST (obj);
    gboolean eos = GST_EVENT_TYPE (event) == GST_EVENT_EOS;

    GST_LOG_OBJECT (pad, "pushing %" GST_PTR_FORMAT, event);
    gst_pad_push_event (pad, event);
    if (eos)
      goto pause;
  }
  return;

pause:
  GST_DEBUG_OBJECT (pad, "pausing");
  gst_pad_pause_task (pad);
}

static void
push_segment (GstThPhonemeSrc * self, GstClockTime position)
{
  GstSegment segment;

  gst_segment_init (&segment, GST_FORMAT_TIME);
  /* running time = stream time = position: the clock keeps its pace */
  segment.start = segment.time = segment.position = segment.base = position;
  enqueue_event_both (self, gst_event_new_segment (&segment));
}

/* Stream-start, caps and segment on both pads; a timing file has no audio. */
static void
start_streams (GstThPhonemeSrc * self)
{
  guint group_id = gst_util_group_id_next ();
  GstPad *pads[2] = { self->phonemes_pad, self->audio_pad };
  const char *names[2] = { "phonemes", "audio" };
  GstCaps *caps;
  gboolean live, file_mode;
  GstClock *clock = NULL;
  GstClockTime base_time = 0;

  for (guint i = 0; i < G_N_ELEMENTS (pads); i++) {
    gchar *stream_id = gst_pad_create_stream_id (pads[i], GST_ELEMENT (self), names[i]);
    GstEvent *event = gst_event_new_stream_start (stream_id);

    gst_event_set_group_id (event, group_id);
    enqueue (self, i == 0 ? self->phonemes_queue : self->audio_queue, event, 0);
    g_free (stream_id);
  }

  caps = gst_caps_new_simple (TH_PHONEMES_CAPS_NAME, "alphabet", G_TYPE_STRING,
      th_alphabet_name (self->alphabet), NULL);
  if (self->whole)
    gst_caps_set_simple (caps, TH_PHONEMES_UTTERANCES_FIELD, G_TYPE_STRING,
        TH_PHONEMES_UTTERANCES_WHOLE, NULL);
  enqueue (self, self->phonemes_queue, gst_event_new_caps (caps), 0);
  gst_caps_unref (caps);
  caps = gst_caps_new_simple ("audio/x-raw",
      "format", G_TYPE_STRING, GST_AUDIO_NE (S16),
      "rate", G_TYPE_INT, AUDIO_RATE, "channels", G_TYPE_INT, 1,
      "layout", G_TYPE_STRING, "interleaved", NULL);
  enqueue (self, self->audio_queue, gst_event_new_caps (caps), 0);
  gst_caps_unref (caps);

  GST_OBJECT_LOCK (self);
  live = self->live;
  file_mode = self->file_mode;
  if (live && GST_ELEMENT_CLOCK (self)) {
    clock = gst_object_ref (GST_ELEMENT_CLOCK (self));
    base_time = GST_ELEMENT_CAST (self)->base_time;
  }
  GST_OBJECT_UNLOCK (self);

  /* a live source starts at the running time it is started at */
  self->sample = 0;
  self->position = 0;
  if (clock) {
    GstClockTime now = gst_clock_get_time (clock);

    if (now > base_time) {
      self->sample = time_to_samples (now - base_time);
      self->position = samples_to_time (self->sample);
    }
    gst_object_unref (clock);
  }
  self->phonemes_end = self->position;
  self->phonemes_discont = self->audio_discont = TRUE;
  push_segment (self, 0);

  if (file_mode) {
    enqueue (self, self->audio_queue, gst_event_new_eos (), 0);
    GST_OBJECT_LOCK (self);
    gst_flow_combiner_update_pad_flow (self->flow_combiner, self->audio_pad,
        GST_FLOW_EOS);
    GST_OBJECT_UNLOCK (self);
  }
  self->started = TRUE;
  GST_DEBUG_OBJECT (self, "streams started at %" GST_TIME_FORMAT,
      GST_TIME_ARGS (self->position));
}

/* The voice name for espeak-ng: language+variant, or the full name in voice. */
static gchar *
voice_name_locked (GstThPhonemeSrc * self)
{
  const gchar *language = text_is_blank (self->language) ? DEFAULT_LANGUAGE :
      self->language;

  if (text_is_blank (self->voice))
    return g_strdup (language);
  if (strchr (self->voice, '+'))
    return g_strdup (self->voice);
  return g_strconcat (language, "+", self->voice, NULL);
}

/* Synthesizes TEXT into a new utterance at the current position. NULL on error:
 * *RET is GST_FLOW_ERROR when the error is fatal (posted), OK when it was only
 * an empty text of a live source (warned). */
static Utterance *
synthesize (GstThPhonemeSrc * self, const gchar * text, GstFlowReturn * ret)
{
  ThTtsOptions opts = TH_TTS_OPTIONS_INIT;
  g_autofree gchar *voice = NULL;
  g_autoptr (GError) error = NULL;
  Utterance *u = g_new0 (Utterance, 1);
  gint64 t0, t1;
  gboolean ok, live;

  GST_OBJECT_LOCK (self);
  voice = voice_name_locked (self);
  opts.rate = self->rate;
  opts.pitch = self->pitch;
  live = self->live;
  GST_OBJECT_UNLOCK (self);
  opts.voice = voice;

  t0 = g_get_monotonic_time ();
  ok = th_tts_synthesize (&opts, text, &u->samples, &u->n_samples, &u->timing, &error);
  t1 = g_get_monotonic_time ();

  if (!ok) {
    g_free (u);
    if (live && g_error_matches (error, TH_TTS_ERROR, TH_TTS_ERROR_TEXT)) {
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
          ("Not speaking \"%s\": %s", text, error->message), (NULL));
      *ret = GST_FLOW_OK;
    } else {
      GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
          ("Could not speak \"%s\" with voice \"%s\": %s", text, voice,
              error->message), (NULL));
      GST_OBJECT_LOCK (self);
      self->error_posted = TRUE;
      GST_OBJECT_UNLOCK (self);
      *ret = GST_FLOW_ERROR;
    }
    return NULL;
  }

  u->tts = TRUE;
  u->start_sample = self->sample;
  u->end_sample = self->sample + MAX (u->n_samples,
      time_to_samples (th_timing_end (u->timing)));
  u->start = samples_to_time (u->start_sample);
  u->end = samples_to_time (u->end_sample);
  GST_INFO_OBJECT (self, "synthesized \"%s\" (voice %s): %u phonemes, %.3f s of "
      "speech in %.3f s (%.1fx real time)", text, voice,
      th_timing_n_segments (u->timing), (double) u->n_samples / AUDIO_RATE,
      (t1 - t0) / 1e6,
      (double) u->n_samples / AUDIO_RATE / MAX ((t1 - t0) / 1e6, 1e-6));
  *ret = GST_FLOW_OK;
  return u;
}

/* Takes the next utterance: the timing file, or the next text of the queue.
 * NULL when there is none (or on error, *RET then says so). */
static Utterance *
next_utterance (GstThPhonemeSrc * self, GstFlowReturn * ret)
{
  gchar *text;
  Utterance *u;

  *ret = GST_FLOW_OK;
  if (self->file_timing) {
    u = g_new0 (Utterance, 1);
    u->timing = g_steal_pointer (&self->file_timing);
    u->start = self->position;
    u->end = self->position + th_timing_end (u->timing);
    return u;
  }

  GST_OBJECT_LOCK (self);
  text = g_queue_pop_head (&self->utterances);
  self->speaking = text != NULL;
  self->interrupt = FALSE;
  /* non-live: the end; a text said from now on comes too late */
  if (text == NULL && !self->live)
    self->done = TRUE;
  GST_OBJECT_UNLOCK (self);
  if (text == NULL)
    return NULL;

  u = synthesize (self, text, ret);
  g_free (text);
  if (u == NULL) {
    GST_OBJECT_LOCK (self);
    self->speaking = FALSE;
    GST_OBJECT_UNLOCK (self);
  }
  return u;
}

/* Tells the application (th-say --live, kiosks) that an utterance is over:
 * an element message "phonemesrc-utterance-end" with the stream time it ended at
 * and whether it was interrupted. */
static void
post_utterance_end (GstThPhonemeSrc * self, gboolean interrupted)
{
  GstStructure *s = gst_structure_new ("phonemesrc-utterance-end",
      "position", G_TYPE_UINT64, (guint64) self->position,
      "interrupted", G_TYPE_BOOLEAN, interrupted, NULL);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_element (GST_OBJECT (self), s));
}

/* INTERRUPTED: by a barge-in (the loop has taken the request off
 * self->interrupt before it gets here). */
static void
finish_utterance (GstThPhonemeSrc * self, gboolean interrupted)
{
  if (self->current)
    post_utterance_end (self, interrupted);
  g_clear_pointer (&self->current, utterance_free);
  GST_OBJECT_LOCK (self);
  self->speaking = FALSE;
  self->interrupt = FALSE;
  GST_OBJECT_UNLOCK (self);
}

/* Drops what QUEUE holds and flushes downstream of PAD; FALSE when stopping. */
static gboolean
flush_pad (GstThPhonemeSrc * self, GstPad * pad, GstDataQueue * queue)
{
  gboolean running;

  gst_data_queue_set_flushing (queue, TRUE);
  gst_data_queue_flush (queue);
  gst_pad_push_event (pad, gst_event_new_flush_start ());
  /* the pad's task holds the stream lock until it has paused */
  GST_PAD_STREAM_LOCK (pad);
  gst_pad_push_event (pad, gst_event_new_flush_stop (FALSE));
  GST_OBJECT_LOCK (self);
  running = !self->flushing;
  if (running)
    gst_data_queue_set_flushing (queue, FALSE);
  GST_OBJECT_UNLOCK (self);
  if (running)
    gst_pad_start_task (pad, gst_th_phoneme_src_pad_loop, pad, NULL);
  GST_PAD_STREAM_UNLOCK (pad);
  return running;
}

/* Barge-in: drops the current utterance and flushes downstream. */
static void
do_interrupt (GstThPhonemeSrc * self)
{
  GST_INFO_OBJECT (self, "interrupted at %" GST_TIME_FORMAT,
      GST_TIME_ARGS (self->position));
  finish_utterance (self, TRUE);
  if (!flush_pad (self, self->phonemes_pad, self->phonemes_queue) ||
      !flush_pad (self, self->audio_pad, self->audio_queue))
    return;                     /* stopping */
  push_segment (self, self->position);
  self->phonemes_end = self->position;
  self->phonemes_discont = self->audio_discont = TRUE;
}

/* Waits until the running time RUNNING_TIME is due. UNSCHEDULED when it must not
 * send now: stopping, pausing, an interrupt to handle first, or (IDLE) a text to
 * speak in this tick. */
static GstClockReturn
wait_until (GstThPhonemeSrc * self, GstClockTime running_time, gboolean idle)
{
  GstClockID id;
  GstClockReturn ret;
  GstClock *clock;

  GST_OBJECT_LOCK (self);
  if (self->flushing || !self->playing || self->interrupt || self->eos_pending ||
      (idle && !g_queue_is_empty (&self->utterances))) {
    GST_OBJECT_UNLOCK (self);
    return GST_CLOCK_UNSCHEDULED;
  }
  clock = GST_ELEMENT_CLOCK (self);
  if (clock == NULL) {
    GST_OBJECT_UNLOCK (self);
    return GST_CLOCK_OK;
  }
  id = gst_clock_new_single_shot_id (clock,
      GST_ELEMENT_CAST (self)->base_time + running_time);
  self->clock_id = id;
  GST_OBJECT_UNLOCK (self);

  GST_LOG_OBJECT (self, "waiting for %" GST_TIME_FORMAT, GST_TIME_ARGS (running_time));
  ret = gst_clock_id_wait (id, NULL);

  GST_OBJECT_LOCK (self);
  self->clock_id = NULL;
  GST_OBJECT_UNLOCK (self);
  gst_clock_id_unref (id);
  return ret;
}

static void
segment_times (const Utterance * u, const ThSegment * seg, GstClockTime * start,
    GstClockTime * end)
{
  if (u->tts) {
    /* espeak-ng's segments lie on its samples: keep them there */
    *start = samples_to_time (u->start_sample + time_to_samples (seg->start));
    *end = samples_to_time (u->start_sample +
        time_to_samples (seg->start + seg->duration));
  } else {
    *start = u->start + seg->start;
    *end = *start + seg->duration;
  }
}

/* AHEAD: sent before its time, as part of a whole utterance (enqueue_ahead). */
static GstFlowReturn
push_gap (GstThPhonemeSrc * self, GstClockTime end, gboolean ahead)
{
  GstFlowReturn ret = GST_FLOW_OK;

  if (end > self->phonemes_end) {
    GstEvent *gap = gst_event_new_gap (self->phonemes_end, end - self->phonemes_end);

    GST_LOG_OBJECT (self, "gap %" GST_TIME_FORMAT " - %" GST_TIME_FORMAT,
        GST_TIME_ARGS (self->phonemes_end), GST_TIME_ARGS (end));
    ret = ahead ? enqueue_ahead (self, gap) :
        enqueue (self, self->phonemes_queue, gap, end - self->phonemes_end);
    self->phonemes_end = end;
  }
  return ret;
}

/* The phonemes that start before TICK_END, GAP events for the time between them.
 * In whole mode the utterance's phonemes all go at once, then the
 * th-utterance-complete event. */
static GstFlowReturn
push_phonemes (GstThPhonemeSrc * self, GstClockTime tick_end)
{
  Utterance *u = self->current;
  GstFlowReturn ret = GST_FLOW_OK;
  gboolean ahead = self->whole && u && !u->completed;
  GstClockTime until = ahead ? GST_CLOCK_TIME_NONE : tick_end;

  while (u && u->next < th_timing_n_segments (u->timing)) {
    const ThSegment *seg = th_timing_segment (u->timing, u->next);
    ThPhonemeRecord rec = { 0 };
    GstClockTime start, end;
    GstBuffer *buf;

    segment_times (u, seg, &start, &end);
    if (start >= until)
      break;
    u->next++;
    ret = push_gap (self, start, ahead);
    if (ret != GST_FLOW_OK)
      return ret;
    start = MAX (start, self->phonemes_end);
    if (end <= start)
      continue;

    rec.flags = seg->flags;
    copy_symbol (rec.symbol, seg->symbol);
    buf = gst_buffer_new_memdup (&rec, sizeof (rec));
    GST_BUFFER_PTS (buf) = start;
    GST_BUFFER_DURATION (buf) = end - start;
    if (self->phonemes_discont)
      GST_BUFFER_FLAG_SET (buf, GST_BUFFER_FLAG_DISCONT);
    self->phonemes_discont = FALSE;
    GST_LOG_OBJECT (self, "phoneme \"%s\" %" GST_TIME_FORMAT " + %" GST_TIME_FORMAT,
        rec.symbol, GST_TIME_ARGS (start), GST_TIME_ARGS (end - start));
    self->phonemes_end = end;
    ret = ahead ? enqueue_ahead (self, buf) :
        enqueue (self, self->phonemes_queue, buf, end - start);
    if (ret != GST_FLOW_OK)
      return ret;
  }
  if (ahead) {
    u->completed = TRUE;
    ret = enqueue_ahead (self, gst_event_new_custom (GST_EVENT_CUSTOM_DOWNSTREAM,
            gst_structure_new (TH_UTTERANCE_COMPLETE_EVENT, "end", G_TYPE_UINT64,
                (guint64) u->end, NULL)));
    if (ret != GST_FLOW_OK)
      return ret;
  }
  /* nothing more starts before the end of the tick: the rest of it is a gap */
  return push_gap (self, tick_end, FALSE);
}

/* Audio samples [self->sample, END_SAMPLE): speech, or silence between utterances. */
static GstFlowReturn
push_audio (GstThPhonemeSrc * self, guint64 end_sample)
{
  Utterance *u = self->current;
  guint64 n = end_sample - self->sample;
  GstBuffer *buf = gst_buffer_new_allocate (NULL, n * sizeof (gint16), NULL);
  GstMapInfo map;
  gint16 *out;
  guint64 copied = 0;

  gst_buffer_map (buf, &map, GST_MAP_WRITE);
  out = (gint16 *) map.data;
  if (u && u->samples) {
    guint64 from = self->sample - u->start_sample;

    if (from < u->n_samples) {
      copied = MIN (n, u->n_samples - from);
      memcpy (out, u->samples + from, copied * sizeof (gint16));
    }
  }
  memset (out + copied, 0, (n - copied) * sizeof (gint16));
  gst_buffer_unmap (buf, &map);

  if (u == NULL)
    GST_BUFFER_FLAG_SET (buf, GST_BUFFER_FLAG_GAP);
  if (self->audio_discont)
    GST_BUFFER_FLAG_SET (buf, GST_BUFFER_FLAG_DISCONT);
  self->audio_discont = FALSE;
  GST_BUFFER_PTS (buf) = samples_to_time (self->sample);
  GST_BUFFER_DURATION (buf) = samples_to_time (end_sample) - GST_BUFFER_PTS (buf);
  GST_BUFFER_OFFSET (buf) = self->sample;
  GST_BUFFER_OFFSET_END (buf) = end_sample;
  return enqueue (self, self->audio_queue, buf, GST_BUFFER_DURATION (buf));
}

static void
push_eos (GstThPhonemeSrc * self)
{
  gboolean file_mode;

  GST_OBJECT_LOCK (self);
  file_mode = self->file_mode;
  self->done = TRUE;
  GST_OBJECT_UNLOCK (self);
  enqueue (self, self->phonemes_queue, gst_event_new_eos (), 0);
  if (!file_mode || !self->started)
    enqueue (self, self->audio_queue, gst_event_new_eos (), 0);
}

static void
gst_th_phoneme_src_loop (gpointer user_data)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (user_data);
  GstFlowReturn ret = GST_FLOW_OK;
  GstClockTime tick_end;
  guint64 end_sample;
  gboolean live, file_mode, interrupt;

  GST_OBJECT_LOCK (self);
  live = self->live;
  file_mode = self->file_mode;
  while (live && !self->flushing && !self->playing && !self->eos_pending)
    g_cond_wait (&self->cond, GST_OBJECT_GET_LOCK (self));
  if (self->flushing) {
    GST_OBJECT_UNLOCK (self);
    ret = GST_FLOW_FLUSHING;
    goto pause;
  }
  if (self->eos_pending) {
    GST_OBJECT_UNLOCK (self);
    if (!self->started)
      start_streams (self);
    ret = GST_FLOW_EOS;
    goto pause;
  }
  interrupt = self->interrupt;
  self->interrupt = FALSE;
  GST_OBJECT_UNLOCK (self);

  if (!self->started)
    start_streams (self);
  if (interrupt && self->current && self->current->tts)
    do_interrupt (self);

  if (self->current == NULL) {
    self->current = next_utterance (self, &ret);
    if (ret != GST_FLOW_OK)
      goto pause;
    if (self->current == NULL && (!live || file_mode)) {
      ret = GST_FLOW_EOS;
      goto pause;
    }
  }

  /* one tick: at most 40 ms, ending with the utterance */
  if (!file_mode) {
    end_sample = self->sample + CHUNK_SAMPLES;
    if (self->current)
      end_sample = MIN (end_sample, self->current->end_sample);
    tick_end = samples_to_time (end_sample);
  } else {
    end_sample = self->sample;
    tick_end = MIN (self->position + CHUNK_DURATION, self->current->end);
  }

  /* a live source sends the tick when its end is due (the running time of a
   * position is the position: see push_segment) */
  if (live && wait_until (self, tick_end, self->current == NULL) ==
      GST_CLOCK_UNSCHEDULED)
    return;

  ret = push_phonemes (self, tick_end);
  if (ret == GST_FLOW_OK && !file_mode)
    ret = push_audio (self, end_sample);
  if (ret != GST_FLOW_OK)
    goto pause;
  self->sample = end_sample;
  self->position = tick_end;

  if (self->current && self->position >= self->current->end) {
    GST_DEBUG_OBJECT (self, "utterance done at %" GST_TIME_FORMAT,
        GST_TIME_ARGS (self->position));
    finish_utterance (self, FALSE);
  }
  return;

pause:
  GST_DEBUG_OBJECT (self, "pausing: %s", gst_flow_get_name (ret));
  if (ret == GST_FLOW_EOS) {
    push_eos (self);
  } else if (ret == GST_FLOW_NOT_LINKED || ret < GST_FLOW_EOS) {
    gboolean post;

    GST_OBJECT_LOCK (self);
    post = !self->error_posted;
    self->error_posted = TRUE;
    GST_OBJECT_UNLOCK (self);
    if (post)
      GST_ELEMENT_FLOW_ERROR (self, ret);
    push_eos (self);
  }
  gst_task_pause (self->task);
}

/* ---- state changes ------------------------------------------------------ */

/* A timing of words only (Polly word marks, a GRID .align, Azure word
 * boundaries): TIMING replaced by phonemes spread inside the words, as VOICE
 * speaks them (lib/th-align, the code th-say uses). FALSE with an error posted. */
static gboolean
phonemes_of_words (GstThPhonemeSrc * self, ThTiming ** timing, const gchar * location,
    const gchar * voice)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThTiming) words = th_align_given_words (*timing, &error);
  ThAlignOptions opts;
  ThTiming *phonemes;

  if (!words) {
    GST_ELEMENT_ERROR (self, STREAM, DECODE,
        ("The timing file \"%s\" has no segments%s%s", location,
            error ? ": " : " (neither phonemes, visemes nor words)",
            error ? error->message : ""), (NULL));
    return FALSE;
  }
  th_align_options_init (&opts);
  opts.tts.voice = voice;
  phonemes = th_align_spread_words (&opts, words, &error);
  if (!phonemes) {
    GST_ELEMENT_ERROR (self, STREAM, DECODE,
        ("The words of the timing file \"%s\" cannot be made phonemes: %s", location,
            error->message), ("voice %s", voice));
    return FALSE;
  }
  GST_INFO_OBJECT (self, "%s: %u words spread into %u phonemes", location,
      th_timing_n_segments (words), th_timing_n_segments (phonemes));
  th_timing_free (*timing);
  *timing = phonemes;
  return TRUE;
}

/* READY -> PAUSED: latches the mode, reads the timing file, queues the text. */
static gboolean
prepare (GstThPhonemeSrc * self)
{
  g_autofree gchar *location = NULL, *voice = NULL;
  g_autoptr (GError) error = NULL;
  gboolean live, have_text, whole;

  GST_OBJECT_LOCK (self);
  live = self->is_live;
  whole = self->whole_utterances;
  have_text = !text_is_blank (self->text);
  location = text_is_blank (self->location) ? NULL : g_strdup (self->location);
  voice = voice_name_locked (self);
  GST_OBJECT_UNLOCK (self);

  if (th_tts_sample_rate () != AUDIO_RATE) {
    GST_ELEMENT_ERROR (self, LIBRARY, INIT, ("The speech synthesizer runs at %u Hz, "
            "not %d Hz", th_tts_sample_rate (), AUDIO_RATE), (NULL));
    return FALSE;
  }
  if (have_text && location)
    GST_WARNING_OBJECT (self, "text and location are set: speaking the text");

  self->alphabet = TH_ALPHABET_ESPEAK;
  if (!have_text && location) {
    ThTiming *timing = th_timing_read_file (location, NULL, &error);

    if (timing == NULL) {
      if (g_error_matches (error, TH_TIMING_ERROR, TH_TIMING_ERROR_IO))
        GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
            ("Could not read the timing file \"%s\": %s", location, error->message),
            (NULL));
      else
        GST_ELEMENT_ERROR (self, STREAM, DECODE,
            ("Could not parse the timing file \"%s\": %s", location, error->message),
            (NULL));
      return FALSE;
    }
    if ((th_timing_n_segments (timing) == 0 || timing->kind == TH_TIMING_WORDS)
        && !phonemes_of_words (self, &timing, location, voice)) {
      th_timing_free (timing);
      return FALSE;
    }
    self->alphabet = timing->alphabet;
    if (self->alphabet == TH_ALPHABET_AUTO)
      self->alphabet = th_timing_guess_alphabet (timing);
    if (self->alphabet == TH_ALPHABET_AUTO)
      self->alphabet = TH_ALPHABET_INTERNAL;
    GST_INFO_OBJECT (self, "%s: %u segments, %" GST_TIME_FORMAT ", alphabet %s",
        location, th_timing_n_segments (timing),
        GST_TIME_ARGS (th_timing_end (timing)), th_alphabet_name (self->alphabet));
    self->file_timing = timing;
  } else if (!have_text && !live) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
        ("Nothing to say: the text is empty and no timing file is set"),
        ("set text, location, or is-live=true to speak what the say signal gives"));
    return FALSE;
  }

  GST_OBJECT_LOCK (self);
  self->live = live;
  self->whole = whole;
  self->file_mode = self->file_timing != NULL;
  if (self->file_mode)
    g_queue_clear_full (&self->utterances, g_free);
  else if (have_text)
    g_queue_push_head (&self->utterances, g_strdup (self->text));
  self->active = TRUE;
  self->playing = FALSE;
  self->flushing = FALSE;
  self->speaking = FALSE;
  self->interrupt = FALSE;
  self->done = FALSE;
  self->eos_pending = FALSE;
  GST_OBJECT_UNLOCK (self);

  self->started = FALSE;
  GST_OBJECT_LOCK (self);
  self->error_posted = FALSE;
  self->flow_ret = GST_FLOW_OK;
  gst_flow_combiner_reset (self->flow_combiner);
  GST_OBJECT_UNLOCK (self);
  gst_data_queue_flush (self->phonemes_queue);
  gst_data_queue_flush (self->audio_queue);
  gst_data_queue_set_flushing (self->phonemes_queue, FALSE);
  gst_data_queue_set_flushing (self->audio_queue, FALSE);
  return TRUE;
}

/* Asks the streaming thread to stop (before the pads are deactivated). */
static void
stop_task (GstThPhonemeSrc * self)
{
  GST_OBJECT_LOCK (self);
  self->flushing = TRUE;
  /* wakes the producer and the pads' tasks wherever they wait */
  gst_data_queue_set_flushing (self->phonemes_queue, TRUE);
  gst_data_queue_set_flushing (self->audio_queue, TRUE);
  if (self->clock_id)
    gst_clock_id_unschedule (self->clock_id);
  g_cond_broadcast (&self->cond);
  GST_OBJECT_UNLOCK (self);
  if (self->task)
    gst_task_stop (self->task);
}

/* Waits for the streaming thread to end and drops what it held. */
static void
join_task (GstThPhonemeSrc * self)
{
  if (self->task) {
    /* the task lock is ours once the loop function has returned: it cannot
     * pause the task after the join below stopped it */
    g_rec_mutex_lock (&self->task_lock);
    g_rec_mutex_unlock (&self->task_lock);
    gst_task_join (self->task);
    gst_clear_object (&self->task);
  }
  /* the producer is gone: nobody restarts the pads' tasks any more */
  gst_pad_stop_task (self->phonemes_pad);
  gst_pad_stop_task (self->audio_pad);
  gst_data_queue_flush (self->phonemes_queue);
  gst_data_queue_flush (self->audio_queue);

  g_clear_pointer (&self->current, utterance_free);
  g_clear_pointer (&self->file_timing, th_timing_free);
  GST_OBJECT_LOCK (self);
  g_queue_clear_full (&self->utterances, g_free);
  self->active = FALSE;
  self->file_mode = FALSE;
  self->speaking = FALSE;
  self->interrupt = FALSE;
  GST_OBJECT_UNLOCK (self);
}

static GstStateChangeReturn
gst_th_phoneme_src_change_state (GstElement * element, GstStateChange transition)
{
  GstThPhonemeSrc *self = GST_TH_PHONEME_SRC (element);
  GstStateChangeReturn ret;
  gboolean no_preroll = FALSE;

  switch (transition) {
    case GST_STATE_CHANGE_READY_TO_PAUSED:
      if (!prepare (self))
        return GST_STATE_CHANGE_FAILURE;
      break;
    case GST_STATE_CHANGE_PAUSED_TO_PLAYING:
      GST_OBJECT_LOCK (self);
      self->playing = TRUE;
      g_cond_broadcast (&self->cond);
      GST_OBJECT_UNLOCK (self);
      break;
    case GST_STATE_CHANGE_PLAYING_TO_PAUSED:
      GST_OBJECT_LOCK (self);
      self->playing = FALSE;
      if (self->clock_id)
        gst_clock_id_unschedule (self->clock_id);
      no_preroll = self->live;
      GST_OBJECT_UNLOCK (self);
      break;
    case GST_STATE_CHANGE_PAUSED_TO_READY:
      stop_task (self);
      break;
    default:
      break;
  }

  ret = GST_ELEMENT_CLASS (parent_class)->change_state (element, transition);

  switch (transition) {
    case GST_STATE_CHANGE_READY_TO_PAUSED:
      if (ret == GST_STATE_CHANGE_FAILURE) {
        join_task (self);
        break;
      }
      self->task = gst_task_new (gst_th_phoneme_src_loop, self, NULL);
      gst_object_set_name (GST_OBJECT (self->task), GST_ELEMENT_NAME (self));
      gst_task_set_lock (self->task, &self->task_lock);
      if (!gst_pad_start_task (self->phonemes_pad, gst_th_phoneme_src_pad_loop,
              self->phonemes_pad, NULL) ||
          !gst_pad_start_task (self->audio_pad, gst_th_phoneme_src_pad_loop,
              self->audio_pad, NULL) || !gst_task_start (self->task)) {
        GST_ELEMENT_ERROR (self, CORE, THREAD, ("Could not start the streaming "
                "thread"), (NULL));
        stop_task (self);
        join_task (self);
        ret = GST_STATE_CHANGE_FAILURE;
        break;
      }
      GST_OBJECT_LOCK (self);
      no_preroll = self->live;
      GST_OBJECT_UNLOCK (self);
      break;
    case GST_STATE_CHANGE_PAUSED_TO_READY:
      join_task (self);
      break;
    default:
      break;
  }

  if (no_preroll && ret == GST_STATE_CHANGE_SUCCESS)
    ret = GST_STATE_CHANGE_NO_PREROLL;
  return ret;
}
