/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db.h: the speaker database file: reader, writer and a random generator.
 *
 * One file per speaker (docs/database-format.md has the byte layout): the unit
 * table (sequence, frame, phoneme, viseme, feature vector), per-unit geometry
 * tracks, the recorded sequences (held-out ones are kept for training and
 * validation but never offered as units), one losslessly compressed normalized
 * mouth image per unit, the background frames with their mouth placement, the
 * phoneme and viseme sets, the feature-group weights k_d and the trained
 * unit-selection weights.
 *
 * Reading: th_db_open() maps the file and validates all of it except the
 * compressed pixel data (offsets, sizes, counts, checksums, strings, ranges,
 * ordering); a bad file is a GError, never a crash. Images are checked when they
 * are decoded (per-image CRC-32, then zlib), or all at once by th_db_verify().
 * A ThDb is immutable: every function taking a const ThDb may be called from any
 * number of threads at once. Files are never changed in place (writers write a new
 * file and rename it), so a mapping stays valid while a new version replaces it.
 *
 * Units: database unit indices 0 .. th_db_n_selectable_units()-1 are exactly the
 * units of th_db_unit_table() (the same indices); the units of held-out sequences
 * follow them (the file keeps held-out sequences last).
 */
#pragma once

#include <glib.h>

#include "th-cost.h"
#include "th-phoneme.h"
#include "th-outline.h"
#include "th-units.h"

G_BEGIN_DECLS

#define TH_DB_ERROR (th_db_error_quark ())
GQuark th_db_error_quark (void);

typedef enum {
  TH_DB_ERROR_IO,        /* the file cannot be read or written */
  TH_DB_ERROR_TRUNCATED, /* the file is shorter than its header says */
  TH_DB_ERROR_CORRUPT,   /* an offset, size, count, string or value is invalid */
  TH_DB_ERROR_VERSION,   /* not a format version (or phoneme set) this reader knows */
  TH_DB_ERROR_CHECKSUM,  /* a CRC-32 does not match */
  TH_DB_ERROR_INVALID,   /* the writer was given invalid data */
} ThDbError;

/* The geometry tracks every database has, in this order in geometry[4]:
 * measured on the normalized mouth image, lengths in its pixels, areas in px^2. */
typedef enum {
  TH_DB_GEOMETRY_OPENING = 0, /* inner lip distance, vertical */
  TH_DB_GEOMETRY_WIDTH,       /* lip corner distance */
  TH_DB_GEOMETRY_INNER_AREA,  /* area of the open inner mouth */
  TH_DB_GEOMETRY_TEETH_AREA,  /* area of visible teeth */
  TH_DB_N_GEOMETRY
} ThDbGeometry;

/* "opening", "width", "inner-area", "teeth-area": the track names in the file. */
const char *th_db_geometry_name (ThDbGeometry g);

/* ---------------------------------------------------------------- reader */

typedef struct _ThDb ThDb;

typedef struct {
  guint32 sequence;  /* index of th_db_sequence_name() */
  guint32 frame;
  ThPhoneme phoneme; /* mapped to this program's phoneme set */
  ThViseme viseme;
} ThDbUnit;

/* Maps PATH (GMappedFile) and validates it. Errors name the path and the fault. */
ThDb *th_db_open (const char *path, GError **error);
/* The same on bytes in memory (tests, embedded databases); keeps a ref of BYTES. */
ThDb *th_db_open_bytes (GBytes *bytes, GError **error);
ThDb *th_db_ref (ThDb *db);
void th_db_unref (ThDb *db);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThDb, th_db_unref)

/* The complete check: what th_db_open checks, plus the checksums of the image and
 * background data sections and the decoding of every image and background frame. */
gboolean th_db_verify (const ThDb *db, GError **error);

guint th_db_version (const ThDb *db);
guint64 th_db_file_size (const ThDb *db);
void th_db_fps (const ThDb *db, guint *fps_n, guint *fps_d);

/* Units of all sequences, and of the sequences not held out (the unit table's). */
guint th_db_n_units (const ThDb *db);
guint th_db_n_selectable_units (const ThDb *db);
void th_db_get_unit (const ThDb *db, guint u, ThDbUnit *unit);
/* Whether unit B is the frame recorded right after unit A (same sequence). */
gboolean th_db_units_consecutive (const ThDb *db, guint a, guint b);
guint th_db_dim (const ThDb *db);
guint th_db_n_groups (const ThDb *db);
guint th_db_group_size (const ThDb *db, guint g);
/* Copies unit U's th_db_dim() features into OUT. */
void th_db_unit_features (const ThDb *db, guint u, float *out);

/* The unit table of the selectable units (built on the first call, thread-safe);
 * a new reference. Never NULL: th_db_open made sure it can be built. */
ThUnitTable *th_db_unit_table (ThDb *db);

guint th_db_n_sequences (const ThDb *db);
const char *th_db_sequence_name (const ThDb *db, guint s);
gboolean th_db_sequence_held_out (const ThDb *db, guint s);
guint th_db_sequence_n_frames (const ThDb *db, guint s);
/* The sequence's units: FIRST .. FIRST + N - 1. */
void th_db_sequence_units (const ThDb *db, guint s, guint *first, guint *n);
/* Index of the sequence called NAME, or -1. */
gint th_db_find_sequence (const ThDb *db, const char *name);

/* Named per-unit scalar tracks (at least the four geometry tracks). */
guint th_db_n_tracks (const ThDb *db);
const char *th_db_track_name (const ThDb *db, guint t);
/* Index of the track called NAME, or -1. */
gint th_db_find_track (const ThDb *db, const char *name);
float th_db_track_value (const ThDb *db, guint t, guint u);
/* The four TH_DB_GEOMETRY values of unit U (NaN for a track the file lacks). */
void th_db_unit_geometry (const ThDb *db, guint u, float geometry[TH_DB_N_GEOMETRY]);

/* Mouth images: W x H RGB24, rows of 3 W bytes. */
void th_db_mouth_size (const ThDb *db, guint *width, guint *height);
/* Decodes unit U's image into RGB_OUT (3 W H bytes); a damaged image is an error
 * (TH_DB_ERROR_CHECKSUM or _CORRUPT). Thread-safe. */
gboolean th_db_mouth_image (const ThDb *db, guint u, guint8 *rgb_out, GError **error);
/* Compressed size of unit U's image, bytes. */
gsize th_db_mouth_image_size (const ThDb *db, guint u);

/* Background frames, all of one size (0 x 0 without frames). */
guint th_db_n_background_frames (const ThDb *db);
void th_db_background_size (const ThDb *db, guint *width, guint *height);
/* Frame I into RGB_OUT (3 W H bytes) and, if PLACEMENT is given, its mouth
 * placement: the 2x3 affine map (x', y') = (p0 x + p1 y + p2, p3 x + p4 y + p5)
 * from normalized mouth image coordinates into the frame (pixel (i, j) covers
 * [i, i+1) x [j, j+1)). */
gboolean th_db_background_frame (const ThDb *db, guint i, guint8 *rgb_out,
                                 float placement[6], GError **error);
/* The placement alone, without decoding the frame. */
void th_db_background_placement (const ThDb *db, guint i, float placement[6]);
/* The face's outline across frame I's mouth window (th-outline.h), in the mouth
 * image coordinates of its placement: where a mask must stop so as not to paste
 * over the jaw line. FALSE, and an unknown outline, when the file has none
 * (databases written before it) or the landmarks failed on that frame. */
gboolean th_db_background_outline (const ThDb *db, guint i, ThOutline *outline);
/* The same for the frame of unit U, in its normalized mouth image: where the
 * recording's own face ends in the mouth image the compositor pastes. */
gboolean th_db_unit_outline (const ThDb *db, guint u, ThOutline *outline);

/* The feature-group weights k_d: writes th_db_n_groups() values into K. */
void th_db_feature_weights (const ThDb *db, float *k);
/* The trained unit-selection weights: TRUE and PARAMS as stored, or FALSE and
 * PARAMS = th_cost_params_init() defaults with the database's k_d. */
gboolean th_db_get_weights (const ThDb *db, ThCostParams *params);

/* The file's own phoneme set (as written; mapped by name on load). */
guint th_db_n_file_phonemes (const ThDb *db);
const char *th_db_file_phoneme_name (const ThDb *db, guint p);

/* Replaces the stored unit-selection weights of the database at PATH: validates
 * the file, writes a copy with the new weights next to it and renames it over
 * PATH (atomic: readers see the old or the new file; an open ThDb keeps mapping
 * the old one). */
gboolean th_db_store_weights (const char *path, const ThCostParams *params, GError **error);

/* ---------------------------------------------------------------- writer */

/* Collects a database in memory and writes it in one go.
 *
 * Thread-safety: th_db_writer_add_sequence, _add_unit and _add_background_frame
 * may be called from several threads at once (an internal lock; the image
 * compression runs outside it, so two analysis threads compress in parallel).
 * The other functions must not run concurrently with any call on the same writer.
 * Units of one sequence must come in increasing frame order (from one thread or
 * serialized by the caller); sequences may interleave freely.
 *
 * Memory: the compressed images stay in memory until written (a few kB per unit). */
typedef struct _ThDbWriter ThDbWriter;

/* N_GROUPS feature groups of GROUP_SIZES dimensions (sum = feature dimension). */
ThDbWriter *th_db_writer_new (guint fps_n, guint fps_d, guint mouth_width, guint mouth_height,
                              guint n_groups, const guint *group_sizes);
void th_db_writer_free (ThDbWriter *writer);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThDbWriter, th_db_writer_free)

/* zlib level 0-9 of the images (default 4: as small as 6 on camera-like images,
 * about three times faster). */
void th_db_writer_set_compression (ThDbWriter *writer, int level);

/* A new sequence (recorded sentence, e.g. GRID "bbaf2n"); returns its index for
 * th_db_writer_add_unit. Held-out sequences are stored after the others (their
 * index in the file differs from this one; names stay). */
guint th_db_writer_add_sequence (ThDbWriter *writer, const char *name, gboolean held_out);

/* The number of frames recorded in SEQ (default, and at least: its last unit's frame
 * + 1), for sequences whose frames are not all units. */
void th_db_writer_set_sequence_frames (ThDbWriter *writer, guint seq, guint32 n_frames);

/* One unit: frame FRAME of sequence SEQ (strictly increasing within SEQ), its
 * phoneme, D features, the TH_DB_N_GEOMETRY geometry values and its W x H RGB24
 * mouth image. All floats must be finite. */
gboolean th_db_writer_add_unit (ThDbWriter *writer, guint seq, guint32 frame, ThPhoneme phoneme,
                                const float *features, const float geometry[TH_DB_N_GEOMETRY],
                                const guint8 *mouth_rgb, GError **error);

/* A background frame (all of one size) and its mouth placement (see
 * th_db_background_frame). */
gboolean th_db_writer_add_background_frame (ThDbWriter *writer, guint width, guint height,
                                            const guint8 *rgb, const float placement[6],
                                            GError **error);
/* The outline of background frame I (added before; see th_db_background_outline).
 * A file gets the outline section when any frame has one; the others' are
 * unknown. */
void th_db_writer_set_background_outline (ThDbWriter *writer, guint i, const ThOutline *outline);
/* The outline of the unit of sequence SEQ at FRAME (added before; see
 * th_db_unit_outline). */
void th_db_writer_set_unit_outline (ThDbWriter *writer, guint seq, guint32 frame,
                                    const ThOutline *outline);

/* k_d, n_groups values (finite, >= 0). Without it th_db_writer_write stores the
 * discrimination weights of the selectable units (th_unit_table_discrimination_weights). */
void th_db_writer_set_feature_weights (ThDbWriter *writer, const float *k);
/* Trained unit-selection weights; without them none are stored. */
void th_db_writer_set_weights (ThDbWriter *writer, const ThCostParams *params);

guint th_db_writer_n_units (ThDbWriter *writer);

/* Writes the database to PATH (a temporary file next to it, then renamed over
 * PATH). Needs at least one unit outside held-out sequences. The writer stays
 * usable (more units may be added and written again). */
gboolean th_db_writer_write (ThDbWriter *writer, const char *path, GError **error);
/* The same file's bytes in memory, for th_db_open_bytes (no file anywhere). */
GBytes *th_db_writer_to_bytes (ThDbWriter *writer, GError **error);

/* ---------------------------------------------------------------- random */

typedef struct {
  guint n_units;        /* >= 1 */
  guint32 seed;
  guint mouth_width;    /* 0: 64 */
  guint mouth_height;   /* 0: 48 */
  guint held_out_every; /* every Nth sequence held out (0: none) */
  guint n_background;   /* background frames */
  guint background_width, background_height; /* 0: 160 x 120 */
} ThDbRandomOptions;

/* Defaults: 64 x 48 mouths, every 10th sequence held out, 25 background frames. */
void th_db_random_options_init (ThDbRandomOptions *options, guint n_units, guint32 seed);

/* A database of th_unit_table_new_random (n_units, seed)'s units (sequences
 * "rnd0000", ...) with mouth images drawn from each phoneme's articulation (lips
 * an ellipse whose height follows the opening, inner mouth, teeth, tongue), the
 * geometry of that drawing, and plain background frames with a fixed placement. */
ThDbWriter *th_db_writer_new_random (const ThDbRandomOptions *options);
gboolean th_db_write_random (const char *path, guint n_units, guint32 seed, GError **error);

G_END_DECLS
