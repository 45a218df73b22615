/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-say-run.h: running th-say's pipeline to its end.
 *
 * Live mode reads stdin line by line: each line is an utterance, "/stop" (or
 * SIGUSR1) interrupts the one being spoken and drops the sentences of the input
 * not spoken yet (barge-in: they are handed to the head one by one, each when
 * the one before has ended), a line that is not UTF-8
 * is reported and skipped; at the end of input th-say finishes what is being said
 * and ends. SIGINT and SIGTERM (file or live) send EOS: the file is finalized with
 * what was said up to then; a second one ends at once without a file. */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

typedef struct {
  GstElement *pipeline;
  GstElement *head;          /* the talkinghead bin */
  gboolean live;             /* read utterances from stdin */
  gboolean progress;         /* print the position to stderr */
  gboolean speaking;         /* live: the head has an utterance (the first text) */
  GPtrArray *later;          /* live: the sentences after the first, may be NULL */
} ThSayRun;

/* Runs RUN's pipeline until EOS, an error or a signal. Returns 0 when it ended
 * with EOS (a signal's EOS too: *SIGNALLED then says which one), 1 on an error
 * (printed). */
int th_say_run (ThSayRun *run, int *signalled);

G_END_DECLS
