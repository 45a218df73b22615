/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-recordings.h: a recordings folder (DESIGN.md, "Recordings"), as th-build-db
 * and th-align read it:
 *
 *   DIR/ID.<media> or DIR/video/ID.<media>   the recording (video or audio)
 *   DIR/transcripts.tsv                      id<TAB>text, an "id<TAB>..." header allowed
 *   DIR/align/ID.<ext>                       optional timings (TextGrid first)
 *   DIR/truth/ID.json                        optional truth (the synthetic speaker)
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct {
  char *id;
  char *media;       /* path of the recording, NULL: none */
  char *align;       /* path of the timings, NULL: none */
  char *truth;       /* path of the truth, NULL: none */
  char *transcript;  /* NULL: none */
} ThRecording;

typedef struct {
  char *dir;
  GPtrArray *items;          /* ThRecording *, sorted by id */
  char *transcripts_error;   /* why transcripts.tsv could not be read, NULL when read */
} ThRecordings;

/* Every ID with a recording in DIR or DIR/video, plus the transcripts' ids without
 * one (they fail later, by name). Fails only when DIR is no directory; a missing
 * transcripts.tsv is in transcripts_error. */
ThRecordings *th_recordings_open (const char *dir, GError **error);
void th_recordings_free (ThRecordings *r);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThRecordings, th_recordings_free)

/* id -> text of a transcripts file (owned strings); ids in file order appended to
 * ORDER (may be NULL). Lines without a tab and '#' lines are skipped. */
GHashTable *th_recordings_read_transcripts (const char *path, GPtrArray *order,
                                            GError **error);

/* Whether NAME has the extension of a recording (mkv mpg mp4 webm ... wav flac). */
gboolean th_recordings_is_media (const char *name);

G_END_DECLS
