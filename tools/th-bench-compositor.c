/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-bench-compositor: mouthcompositor alone at 1280x720 on one core, against
 * GStreamer's own compositor overlaying a patch of the same size, in one run.
 *
 *   th-bench-compositor [--frames N] [--width W] [--height H] [--mouth-width PX]
 *                       [--database DB] [--cpu N] [--repeat N]
 *
 * The process pins itself (and so every streaming thread it starts) to one CPU
 * with sched_setaffinity before GStreamer starts, and compositor runs with
 * max-threads=1. Each pipeline plays N frames as fast as it can (fakesink
 * sync=false); the time of the sources alone (the same videotestsrc pipelines
 * into fakesink) is measured too and taken off, so the figures are the
 * elements' own:
 *
 *   mouthcompositor: videotestsrc (I420, W x H) + N unit records through appsrc
 *     -> mouthcompositor (the mouth image warped to PX wide, feathered, colour
 *     matched; units cycle through the database so that most frames decode a new
 *     image) -> fakesink
 *   compositor: videotestsrc (I420, W x H) + videotestsrc (I420, the mouth's
 *     bounding box) -> compositor (the patch at the mouth's place, alpha 1: a
 *     copy; and alpha 0.5: a blend) -> fakesink
 *
 * The pipelines run in turn, --repeat rounds (default 3), so that a change of
 * the machine's load hits each alike; each one's fastest run counts. Besides
 * the wall clock, the process's CPU time (all its threads) is measured per run
 * and its least is reported the same way: on a shared machine wall time swings
 * with the other processes' load, CPU time much less.
 */
#define _GNU_SOURCE
#include <sched.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <gst/gst.h>

#include <glib/gstdio.h>

#include "th-db.h"
#include "th-jaw-warp.h"
#include "th-stream.h"

static int frames = 500, width = 1280, height = 720, mouth_width = 320, cpu = 0, repeat = 3;
static char *database = NULL;

static GOptionEntry entries[] = {
  { "frames", 'n', 0, G_OPTION_ARG_INT, &frames, "Frames per run (500)", "N" },
  { "width", 0, 0, G_OPTION_ARG_INT, &width, "Frame width (1280)", "PX" },
  { "height", 0, 0, G_OPTION_ARG_INT, &height, "Frame height (720)", "PX" },
  { "mouth-width", 0, 0, G_OPTION_ARG_INT, &mouth_width, "Width of the warped mouth (320)", "PX" },
  { "database", 'd', 0, G_OPTION_ARG_STRING, &database,
    "Speaker database (default: a random one of 2000 units, written first)", "DB" },
  { "cpu", 0, 0, G_OPTION_ARG_INT, &cpu, "The CPU to run on (0)", "N" },
  { "repeat", 0, 0, G_OPTION_ARG_INT, &repeat, "Runs per pipeline, the fastest counts (3)", "N" },
  { NULL }
};

/* The jaw warp alone (mouthcompositor:jaw-follow; the pipelines' frames carry
 * no chins): milliseconds of CPU per W x H I420 frame, the chin moved 0.1 D, the
 * face as the mouth patch places it. */
static double
jaw_warp_ms (void);

static double
cpu_seconds (void)
{
  struct timespec ts;
  clock_gettime (CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec / 1e9;
}

/* Plays DESCRIPTION to EOS; returns the seconds it took, or -1, and the CPU
 * seconds in *CPU_S. With N_UNITS, first queues FRAMES unit records into the
 * appsrc called "u". */
static double
run (const char *description, guint n_units, double *cpu_s)
{
  GError *error = NULL;
  /* fatal errors: a missing element must not leave a pipeline that never ends */
  GstElement *pipeline = gst_parse_launch_full (description, NULL, GST_PARSE_FLAG_FATAL_ERRORS,
                                                &error);
  GstBus *bus;
  GstMessage *msg;
  gint64 t0, t1;
  double seconds = -1, c0, c1;

  if (!pipeline) {
    g_printerr ("th-bench-compositor: %s\n", error->message);
    g_error_free (error);
    return -1;
  }
  if (n_units > 0) {
    GstElement *appsrc = gst_bin_get_by_name (GST_BIN (pipeline), "u");
    GstFlowReturn ret;
    for (int i = 0; i < frames; i++) {
      /* a new unit nearly every frame, as in speech: the cache rarely helps */
      ThMouthUnitRecord r = { .unit = (guint) (((guint64) i * 7) % n_units), .phoneme = 5 };
      GstBuffer *buf = gst_buffer_new_memdup (&r, sizeof (r));
      GST_BUFFER_PTS (buf) = gst_util_uint64_scale (i, GST_SECOND, 25);
      GST_BUFFER_DURATION (buf) = gst_util_uint64_scale (i + 1, GST_SECOND, 25)
                                  - GST_BUFFER_PTS (buf);
      g_signal_emit_by_name (appsrc, "push-buffer", buf, &ret);
      gst_buffer_unref (buf);
    }
    g_signal_emit_by_name (appsrc, "end-of-stream", &ret);
    gst_object_unref (appsrc);
  }
  bus = gst_element_get_bus (pipeline);
  t0 = g_get_monotonic_time ();
  c0 = cpu_seconds ();
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE, GST_MESSAGE_EOS | GST_MESSAGE_ERROR);
  t1 = g_get_monotonic_time ();
  c1 = cpu_seconds ();
  *cpu_s = c1 - c0;
  if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    char *debug = NULL;
    gst_message_parse_error (msg, &error, &debug);
    g_printerr ("th-bench-compositor: %s (%s)\n", error->message, debug);
    g_error_free (error);
    g_free (debug);
  } else {
    seconds = (t1 - t0) / 1e6;
  }
  gst_message_unref (msg);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
  return seconds;
}

/* Keeps the least of T (wall) and C (CPU) in *BEST_T and *BEST_C (negative:
 * none yet); FALSE when the run failed. */
static gboolean
keep_best (double t, double c, double *best_t, double *best_c)
{
  if (t < 0)
    return FALSE;
  if (*best_t < 0 || t < *best_t)
    *best_t = t;
  if (*best_c < 0 || c < *best_c)
    *best_c = c;
  return TRUE;
}

int
main (int argc, char **argv)
{
  GOptionContext *context = g_option_context_new ("- mouthcompositor against compositor");
  GError *error = NULL;
  cpu_set_t set;
  char *bg, *patch, *ours, *copy, *blend;
  double t_bg, t_patch, t_ours, t_copy, t_blend, e_ours, e_copy, e_blend;
  double c_bg, c_patch, c_ours, c_copy, c_blend, ec_ours, ec_copy, ec_blend;
  int patch_w, patch_h, mouth_height, x, y;
  char *tmp_database = NULL;
  gboolean ok = TRUE;

  g_option_context_add_main_entries (context, entries, NULL);
  g_option_context_add_group (context, gst_init_get_option_group ());
  if (!g_option_context_parse (context, &argc, &argv, &error)) {
    g_printerr ("th-bench-compositor: %s\n", error->message);
    return 2;
  }
  g_option_context_free (context);
  if (repeat < 1 || frames < 1) {
    g_printerr ("th-bench-compositor: --repeat and --frames want a positive number\n");
    return 2;
  }
  if (!database) {
    /* written before any timing, so that no run pays for making it */
    ThDbRandomOptions options;
    ThDbWriter *writer;
    int fd = g_file_open_tmp ("th-bench-compositor-XXXXXX.thdb", &tmp_database, &error);
    if (fd < 0) {
      g_printerr ("th-bench-compositor: %s\n", error->message);
      return 1;
    }
    g_close (fd, NULL);
    th_db_random_options_init (&options, 2000, 1);
    options.held_out_every = 0;
    writer = th_db_writer_new_random (&options);
    if (!th_db_writer_write (writer, tmp_database, &error)) {
      g_printerr ("th-bench-compositor: %s\n", error->message);
      return 1;
    }
    th_db_writer_free (writer);
    database = g_strdup (tmp_database);
  }

  /* one core for every thread of the process */
  CPU_ZERO (&set);
  CPU_SET (cpu, &set);
  if (sched_setaffinity (0, sizeof (set), &set) != 0)
    g_printerr ("th-bench-compositor: could not pin to CPU %d; timings use all cores\n", cpu);
  gst_init (NULL, NULL);

  /* the random databases' mouth images are 64 x 48: the patch is the bounding
   * box of the warped image */
  mouth_height = mouth_width * 48 / 64;
  patch_w = mouth_width;
  patch_h = mouth_height;
  x = width / 2 - patch_w / 2;
  y = height * 2 / 3 - patch_h / 2;

  bg = g_strdup_printf ("videotestsrc num-buffers=%d pattern=gradient ! "
                        "video/x-raw,format=I420,width=%d,height=%d,framerate=25/1",
                        frames, width, height);
  patch = g_strdup_printf ("videotestsrc num-buffers=%d pattern=ball ! "
                           "video/x-raw,format=I420,width=%d,height=%d,framerate=25/1",
                           frames, patch_w, patch_h);
  ours = g_strdup_printf ("%s ! mouthcompositor name=m database=\"%s\" mouth-x=%d mouth-y=%d "
                          "mouth-width=%d ! fakesink sync=false "
                          "appsrc name=u format=time max-bytes=0 "
                          "caps=\"%s,framerate=25/1\" ! m.units",
                          bg, database, width / 2, height * 2 / 3, mouth_width,
                          TH_MOUTH_UNITS_CAPS_NAME);
  copy = g_strdup_printf ("compositor name=c max-threads=1 sink_1::xpos=%d sink_1::ypos=%d "
                          "sink_1::alpha=1.0 ! video/x-raw,format=I420,width=%d,height=%d ! "
                          "fakesink sync=false %s ! c.sink_0 %s ! c.sink_1",
                          x, y, width, height, bg, patch);
  blend = g_strdup_printf ("compositor name=c max-threads=1 sink_1::xpos=%d sink_1::ypos=%d "
                           "sink_1::alpha=0.5 ! video/x-raw,format=I420,width=%d,height=%d ! "
                           "fakesink sync=false %s ! c.sink_0 %s ! c.sink_1",
                           x, y, width, height, bg, patch);

  g_print ("th-bench-compositor: %d frames of %dx%d I420 on CPU %d, mouth patch %dx%d, "
           "database %s, best of %d\n", frames, width, height, cpu, patch_w, patch_h, database,
           repeat);
  {
    g_autofree char *bg_only = g_strdup_printf ("%s ! fakesink sync=false", bg);
    g_autofree char *patch_only = g_strdup_printf ("%s ! fakesink sync=false", patch);
    ThDb *db = th_db_open (database, &error);
    guint n_units;
    if (!db) {
      g_printerr ("th-bench-compositor: %s\n", error->message);
      return 1;
    }
    n_units = th_db_n_selectable_units (db);
    th_db_unref (db);
    /* the pipelines in turn, --repeat rounds: a change of the machine's load
     * hits each of them alike (run one after the other, the first would be
     * measured at another load than the last) */
    t_bg = t_patch = t_ours = t_copy = t_blend = -1;
    c_bg = c_patch = c_ours = c_copy = c_blend = -1;
    for (int r = 0; r < repeat && ok; r++) {
      double t, c;
      t = run (bg_only, 0, &c);
      ok = keep_best (t, c, &t_bg, &c_bg);
      t = ok ? run (patch_only, 0, &c) : -1;
      ok = ok && keep_best (t, c, &t_patch, &c_patch);
      t = ok ? run (ours, MAX (n_units, 1), &c) : -1;
      ok = ok && keep_best (t, c, &t_ours, &c_ours);
      t = ok ? run (copy, 0, &c) : -1;
      ok = ok && keep_best (t, c, &t_copy, &c_copy);
      t = ok ? run (blend, 0, &c) : -1;
      ok = ok && keep_best (t, c, &t_blend, &c_blend);
    }
  }
  if (tmp_database) {
    g_unlink (tmp_database);
    g_free (tmp_database);
  }
  if (!ok)
    return 1;
  e_ours = MAX (t_ours - t_bg, 1e-9);
  e_copy = MAX (t_copy - t_bg - t_patch, 1e-9);
  e_blend = MAX (t_blend - t_bg - t_patch, 1e-9);
  g_print ("sources alone:            background %.1f fps, patch %.1f fps\n", frames / t_bg,
           frames / t_patch);
  g_print ("mouthcompositor:          pipeline %7.1f fps, element alone %8.1f fps (%.3f ms/frame)\n",
           frames / t_ours, frames / e_ours, 1e3 * e_ours / frames);
  g_print ("compositor, patch copy:   pipeline %7.1f fps, element alone %8.1f fps (%.3f ms/frame)\n",
           frames / t_copy, frames / e_copy, 1e3 * e_copy / frames);
  g_print ("compositor, patch blend:  pipeline %7.1f fps, element alone %8.1f fps (%.3f ms/frame)\n",
           frames / t_blend, frames / e_blend, 1e3 * e_blend / frames);
  g_print ("ratio (element frames/s, mouthcompositor / compositor): %.2f against the copy, "
           "%.2f against the blend\n", e_copy / e_ours, e_blend / e_ours);
  ec_ours = MAX (c_ours - c_bg, 1e-9);
  ec_copy = MAX (c_copy - c_bg - c_patch, 1e-9);
  ec_blend = MAX (c_blend - c_bg - c_patch, 1e-9);
  g_print ("CPU time, element alone:  mouthcompositor %.3f ms/frame, compositor copy %.3f, "
           "blend %.3f; ratio %.2f against the copy, %.2f against the blend\n",
           1e3 * ec_ours / frames, 1e3 * ec_copy / frames, 1e3 * ec_blend / frames,
           ec_copy / ec_ours, ec_blend / ec_ours);
  g_print ("jaw warp (jaw-follow, lib alone, the chin moved 0.1 D): %.3f ms/frame CPU\n",
           jaw_warp_ms ());
  g_free (bg);
  g_free (patch);
  g_free (ours);
  g_free (copy);
  g_free (blend);
  g_free (database);
  return 0;
}

static double
jaw_warp_ms (void)
{
  /* the mouth image 64 x 48 scaled to the patch's width, centred as mouth-x/-y
   * place it; the chin 1.1 mouth widths below its centre (64 / 1.6 = 40 px) */
  const float scale = (float) mouth_width / 64.f, cx = width / 2.f, cy = height * 2.f / 3.f;
  const float placement[6] = { scale, 0, cx - 32.f * scale, 0, scale, cy - 24.f * scale };
  g_autofree guint8 *y = g_malloc0 ((gsize) width * height);
  g_autofree guint8 *uv = g_malloc0 ((gsize) width * height / 2);
  g_autoptr (GByteArray) scratch = g_byte_array_new ();
  ThPlane planes[3] = {
    { y, (gsize) width, 1, width, height, 0, 0 },
    { uv, (gsize) width / 2, 1, width / 2, height / 2, 1, 1 },
    { uv + (gsize) width * height / 4, (gsize) width / 2, 1, width / 2, height / 2, 1, 1 },
  };
  ThOutline bg, unit;
  ThJawWarp w;
  double c0;

  th_outline_unknown (&bg);
  th_outline_unknown (&unit);
  bg.chin_u = unit.chin_u = 32.f;
  bg.chin_v = 24.f + 44.f;
  unit.chin_v = bg.chin_v + 4.4f;
  for (gsize i = 0; i < (gsize) width * height; i++)
    y[i] = (guint8) (i * 7);
  if (!th_jaw_warp_init (&w, placement, 64, 48, &bg, &unit, width, height))
    return NAN;
  c0 = cpu_seconds ();
  for (int f = 0; f < frames; f++)
    th_jaw_warp_apply (&w, planes, 3, scratch);
  return 1e3 * (cpu_seconds () - c0) / frames;
}
