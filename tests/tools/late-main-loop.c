/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* LD_PRELOAD shim for the shell tests: every g_main_loop_run () starts 300 ms late,
 * as a loaded machine may start it. gst-launch-1.0 1.22 quits its main loop from
 * its bus sync handler when an error is posted; with this shim, an error posted in
 * the first 300 ms of the pipeline quits a loop that is not running yet, and
 * gst-launch-1.0 waits forever, every time (without it, now and then under load).
 * The shell tests preload it where they expect an error, so that a launcher with
 * that race fails at once instead of once in a while. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <unistd.h>

/* no GLib header: the shim is preloaded into every program of a test line
 * (timeout, grep), and only those that have GLib call it */
typedef struct _GMainLoop GMainLoop;
void g_main_loop_run (GMainLoop *loop);

void
g_main_loop_run (GMainLoop *loop)
{
  static void (*real_run) (GMainLoop *loop);

  if (real_run == NULL)
    real_run = (void (*) (GMainLoop *)) dlsym (RTLD_NEXT, "g_main_loop_run");
  usleep (300 * 1000);
  real_run (loop);
}
