/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db.c: opening a speaker database and validating all of it. */
#include "th-db.h"

#include <math.h>
#include <string.h>

#include "th-db-private.h"

G_DEFINE_QUARK (th-db-error-quark, th_db_error)

static const char *const geometry_names[TH_DB_N_GEOMETRY] = {
  "opening", "width", "inner-area", "teeth-area",
};

const char *const th_db_section_names[TH_DB_N_SECTION_TYPES] = {
  [TH_DB_SEC_STRINGS] = "strings",
  [TH_DB_SEC_PHONEMES] = "phoneme set",
  [TH_DB_SEC_VISEMES] = "viseme set",
  [TH_DB_SEC_SEQUENCES] = "sequences",
  [TH_DB_SEC_UNITS] = "units",
  [TH_DB_SEC_FEATURES] = "features",
  [TH_DB_SEC_TRACK_NAMES] = "track names",
  [TH_DB_SEC_TRACKS] = "tracks",
  [TH_DB_SEC_FEATURE_WEIGHTS] = "feature weights",
  [TH_DB_SEC_COST_PARAMS] = "unit-selection weights",
  [TH_DB_SEC_IMAGE_INDEX] = "image index",
  [TH_DB_SEC_IMAGE_DATA] = "image data",
  [TH_DB_SEC_BG_INDEX] = "background index",
  [TH_DB_SEC_BG_DATA] = "background data",
  [TH_DB_SEC_TRAJECTORY] = "trajectory weight",
  [TH_DB_SEC_BG_OUTLINE] = "background outline",
  [TH_DB_SEC_UNIT_OUTLINE] = "unit outline",
};

const char *
th_db_geometry_name (ThDbGeometry g)
{
  g_return_val_if_fail (g < TH_DB_N_GEOMETRY, NULL);
  return geometry_names[g];
}

#define CORRUPT(...) (g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT, __VA_ARGS__), FALSE)

/* Section TYPE must hold exactly COUNT records of SIZE bytes. */
static gboolean
check_count (ThDb *db, ThDbSectionType type, guint64 count, guint64 size, const char *what,
             GError **error)
{
  guint64 need;
  if (!g_uint64_checked_mul (&need, count, size) || need != db->sec[type].size)
    return CORRUPT ("The %s section has %" G_GUINT64_FORMAT " bytes, but %" G_GUINT64_FORMAT
                    " %s need %" G_GUINT64_FORMAT " x %" G_GUINT64_FORMAT,
                    th_db_section_names[type], db->sec[type].size, count, what, count, size);
  return TRUE;
}

/* An optional outline section: absent, or COUNT records of the rows and the chin
 * (th-outline.h), or of the rows alone (files written before the chin). */
static gboolean
check_outlines (ThDb *db, ThDbSectionType type, guint64 count, const char *what, GError **error)
{
  if (!db->sec[type].present
      || (count > 0 && db->sec[type].size == count * 4 * TH_OUTLINE_N_ROW_VALUES))
    return TRUE;
  return check_count (db, type, count, 4 * TH_OUTLINE_N_VALUES, what, error);
}

/* A string of the strings section: within it, NUL-terminated, UTF-8, not empty. */
static gboolean
get_string (ThDb *db, guint32 offset, const char **out, const char *what, guint index,
            GError **error)
{
  const ThDbSection *s = &db->sec[TH_DB_SEC_STRINGS];
  const char *str, *nul;

  if (offset >= s->size)
    return CORRUPT ("The name of %s %u lies outside the strings section (offset %u of %"
                    G_GUINT64_FORMAT ")", what, index, offset, s->size);
  str = (const char *) s->data + offset;
  nul = memchr (str, '\0', s->size - offset);
  if (nul == NULL)
    return CORRUPT ("The name of %s %u is not NUL-terminated", what, index);
  if (nul == str || !g_utf8_validate (str, nul - str, NULL))
    return CORRUPT ("The name of %s %u is empty or not UTF-8", what, index);
  *out = str;
  return TRUE;
}

static gboolean
parse_header (ThDb *db, GError **error)
{
  const guint8 *h = db->data;
  guint64 file_size, dim_sum = 0;

  if (db->size < 4 ? memcmp (h, TH_DB_MAGIC, db->size) != 0 : memcmp (h, TH_DB_MAGIC, 4) != 0)
    return CORRUPT ("Not a speaker database (no “THDB” magic)");
  if (db->size < TH_DB_HEADER_SIZE) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_TRUNCATED,
                 "Truncated: %" G_GSIZE_FORMAT " bytes, shorter than the %u-byte header "
                 "(an interrupted copy or write: copy or build the database again)",
                 db->size, TH_DB_HEADER_SIZE);
    return FALSE;
  }
  db->version = th_db_get_u32 (h + TH_DB_H_VERSION);
  if (db->version != TH_DB_VERSION) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_VERSION,
                 "Format version %u; this program reads version %u", db->version, TH_DB_VERSION);
    return FALSE;
  }
  if (th_db_crc32 (0, h, TH_DB_H_HEADER_CRC) != th_db_get_u32 (h + TH_DB_H_HEADER_CRC)) {
    g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_CHECKSUM, "The header checksum does not match");
    return FALSE;
  }
  if (th_db_get_u32 (h + TH_DB_H_HEADER_SIZE) != TH_DB_HEADER_SIZE || th_db_get_u32 (h + TH_DB_H_FLAGS) != 0)
    return CORRUPT ("Unknown header size or flags");
  for (guint i = TH_DB_H_RESERVED; i < TH_DB_H_HEADER_CRC; i++)
    if (h[i] != 0)
      return CORRUPT ("Reserved header byte %u is not zero", i);

  file_size = th_db_get_u64 (h + TH_DB_H_FILE_SIZE);
  if (db->size < file_size) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_TRUNCATED,
                 "Truncated: %" G_GSIZE_FORMAT " of %" G_GUINT64_FORMAT " bytes (an interrupted "
                 "copy or write: copy or build the database again)", db->size, file_size);
    return FALSE;
  }
  if (db->size > file_size)
    return CORRUPT ("%" G_GUINT64_FORMAT " bytes after the end of the database",
                    (guint64) db->size - file_size);

  db->n_units = th_db_get_u32 (h + TH_DB_H_N_UNITS);
  db->n_sequences = th_db_get_u32 (h + TH_DB_H_N_SEQUENCES);
  db->n_background = th_db_get_u32 (h + TH_DB_H_N_BACKGROUND);
  db->n_phonemes = th_db_get_u32 (h + TH_DB_H_N_PHONEMES);
  db->n_visemes = th_db_get_u32 (h + TH_DB_H_N_VISEMES);
  db->dim = th_db_get_u32 (h + TH_DB_H_DIM);
  db->n_groups = th_db_get_u32 (h + TH_DB_H_N_GROUPS);
  db->fps_n = th_db_get_u32 (h + TH_DB_H_FPS_N);
  db->fps_d = th_db_get_u32 (h + TH_DB_H_FPS_D);
  db->mouth_w = th_db_get_u32 (h + TH_DB_H_MOUTH_WIDTH);
  db->mouth_h = th_db_get_u32 (h + TH_DB_H_MOUTH_HEIGHT);
  db->bg_w = th_db_get_u32 (h + TH_DB_H_BG_WIDTH);
  db->bg_h = th_db_get_u32 (h + TH_DB_H_BG_HEIGHT);
  db->n_tracks = th_db_get_u32 (h + TH_DB_H_N_TRACKS);

  if (db->n_units == 0 || db->n_sequences == 0)
    return CORRUPT ("The database has no units or no sequences");
  if (db->n_phonemes == 0 || db->n_phonemes > TH_DB_MAX_PHONEMES || db->n_visemes == 0
      || db->n_visemes > TH_DB_MAX_VISEMES)
    return CORRUPT ("%u phonemes and %u visemes (1-256 each allowed)", db->n_phonemes, db->n_visemes);
  if (db->n_groups > TH_DB_MAX_GROUPS || db->dim > TH_DB_MAX_DIM)
    return CORRUPT ("%u feature groups of %u dimensions (at most %u and %u)", db->n_groups, db->dim,
                    TH_DB_MAX_GROUPS, TH_DB_MAX_DIM);
  for (guint g = 0; g < TH_DB_MAX_GROUPS; g++) {
    guint32 s = th_db_get_u32 (h + TH_DB_H_GROUP_SIZES + 4 * g);
    if (g >= db->n_groups && s != 0)
      return CORRUPT ("Unused feature group %u has a size", g);
    db->group_sizes[g] = s;
    dim_sum += s;
  }
  if (dim_sum != db->dim)
    return CORRUPT ("The feature group sizes add up to %" G_GUINT64_FORMAT ", not the dimension %u",
                    dim_sum, db->dim);
  if (db->fps_n == 0 || db->fps_d == 0)
    return CORRUPT ("Frame rate %u/%u", db->fps_n, db->fps_d);
  if (db->mouth_w == 0 || db->mouth_h == 0 || db->mouth_w > TH_DB_MAX_IMAGE_SIDE
      || db->mouth_h > TH_DB_MAX_IMAGE_SIDE || th_db_get_u32 (h + TH_DB_H_MOUTH_FORMAT) != TH_DB_PIXEL_RGB24)
    return CORRUPT ("Mouth images of %ux%u pixels, format %u", db->mouth_w, db->mouth_h,
                    th_db_get_u32 (h + TH_DB_H_MOUTH_FORMAT));
  if (db->n_background == 0
      ? (db->bg_w != 0 || db->bg_h != 0 || th_db_get_u32 (h + TH_DB_H_BG_FORMAT) != 0)
      : (db->bg_w == 0 || db->bg_h == 0 || db->bg_w > TH_DB_MAX_IMAGE_SIDE
         || db->bg_h > TH_DB_MAX_IMAGE_SIDE || th_db_get_u32 (h + TH_DB_H_BG_FORMAT) != TH_DB_PIXEL_RGB24))
    return CORRUPT ("%u background frames of %ux%u pixels, format %u", db->n_background, db->bg_w,
                    db->bg_h, th_db_get_u32 (h + TH_DB_H_BG_FORMAT));
  if (db->n_tracks > TH_DB_MAX_TRACKS)
    return CORRUPT ("%u per-unit tracks (at most %u)", db->n_tracks, TH_DB_MAX_TRACKS);
  return TRUE;
}

static gboolean
zero_bytes (const guint8 *p, guint64 n)
{
  for (guint64 i = 0; i < n; i++)
    if (p[i] != 0)
      return FALSE;
  return TRUE;
}

static gboolean
parse_sections (ThDb *db, GError **error)
{
  const guint8 *h = db->data;
  guint n_sections = th_db_get_u32 (h + TH_DB_H_N_SECTIONS);
  guint64 table_end = TH_DB_HEADER_SIZE + (guint64) n_sections * TH_DB_SECTION_ENTRY_SIZE;
  guint64 prev_end = table_end;

  if (n_sections > TH_DB_MAX_SECTIONS)
    return CORRUPT ("%u sections (at most %u)", n_sections, TH_DB_MAX_SECTIONS);
  if (table_end > db->size) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CORRUPT,
                 "The section table (%u entries) runs past the end of the file", n_sections);
    return FALSE;
  }
  if (th_db_crc32 (0, h + TH_DB_HEADER_SIZE, table_end - TH_DB_HEADER_SIZE)
      != th_db_get_u32 (h + TH_DB_H_TABLE_CRC)) {
    g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_CHECKSUM,
                         "The section table checksum does not match");
    return FALSE;
  }
  for (guint i = 0; i < n_sections; i++) {
    const guint8 *e = h + TH_DB_HEADER_SIZE + i * TH_DB_SECTION_ENTRY_SIZE;
    guint32 type = th_db_get_u32 (e + TH_DB_S_TYPE);
    guint64 offset = th_db_get_u64 (e + TH_DB_S_OFFSET), size = th_db_get_u64 (e + TH_DB_S_SIZE);
    guint32 crc = th_db_get_u32 (e + TH_DB_S_CRC);

    if (th_db_get_u32 (e + TH_DB_S_FLAGS) != 0 || th_db_get_u32 (e + TH_DB_S_RESERVED) != 0)
      return CORRUPT ("Section %u (type %u) has unknown flags", i, type);
    if (offset % TH_DB_ALIGN != 0 || offset < prev_end || offset > db->size || size > db->size - offset)
      return CORRUPT ("Section %u (type %u) at %" G_GUINT64_FORMAT ", %" G_GUINT64_FORMAT
                      " bytes, is misaligned, out of order, overlapping or outside the file of %"
                      G_GSIZE_FORMAT " bytes", i, type, offset, size, db->size);
    /* between sections only alignment padding, and it is zero */
    if (offset - prev_end >= TH_DB_ALIGN || !zero_bytes (h + prev_end, offset - prev_end))
      return CORRUPT ("Unaccounted bytes before section %u (type %u)", i, type);
    prev_end = offset + size;
    if (type > 0 && type < TH_DB_N_SECTION_TYPES) {
      ThDbSection *s = &db->sec[type];
      if (s->present)
        return CORRUPT ("Two %s sections", th_db_section_names[type]);
      *s = (ThDbSection) { TRUE, offset, size, crc, h + offset };
      if (type == TH_DB_SEC_IMAGE_DATA || type == TH_DB_SEC_BG_DATA)
        continue; /* large: checked per image when decoded, and by th_db_verify */
    }
    /* sections of later minor versions are skipped, but still checked */
    if (th_db_crc32 (0, h + offset, size) != crc) {
      g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CHECKSUM, "The checksum of the %s section does not match",
                   type > 0 && type < TH_DB_N_SECTION_TYPES ? th_db_section_names[type] : "unknown");
      return FALSE;
    }
  }
  if (db->size - prev_end >= TH_DB_ALIGN || !zero_bytes (h + prev_end, db->size - prev_end))
    return CORRUPT ("Unaccounted bytes after the last section");
  for (guint t = 1; t < TH_DB_N_SECTION_TYPES; t++)
    if (!db->sec[t].present && !TH_DB_SECTION_OPTIONAL (t))
      return CORRUPT ("No %s section", th_db_section_names[t]);

  return check_count (db, TH_DB_SEC_PHONEMES, db->n_phonemes, TH_DB_PHONEME_SIZE, "phonemes", error)
         && check_count (db, TH_DB_SEC_VISEMES, db->n_visemes, TH_DB_NAME_SIZE, "visemes", error)
         && check_count (db, TH_DB_SEC_SEQUENCES, db->n_sequences, TH_DB_SEQ_SIZE, "sequences", error)
         && check_count (db, TH_DB_SEC_UNITS, db->n_units, TH_DB_UNIT_SIZE, "units", error)
         && check_count (db, TH_DB_SEC_FEATURES, (guint64) db->n_units * db->dim, 4, "feature values", error)
         && check_count (db, TH_DB_SEC_TRACK_NAMES, db->n_tracks, TH_DB_NAME_SIZE, "tracks", error)
         && check_count (db, TH_DB_SEC_TRACKS, (guint64) db->n_units * db->n_tracks, 4, "track values", error)
         && check_count (db, TH_DB_SEC_FEATURE_WEIGHTS, db->n_groups, 4, "feature weights", error)
         && check_count (db, TH_DB_SEC_COST_PARAMS, 1, TH_DB_COST_SIZE, "parameter sets", error)
         && (!db->sec[TH_DB_SEC_TRAJECTORY].present
             || check_count (db, TH_DB_SEC_TRAJECTORY, 1, TH_DB_TRAJ_SIZE, "trajectory weights", error))
         && check_count (db, TH_DB_SEC_IMAGE_INDEX, db->n_units, TH_DB_INDEX_SIZE, "images", error)
         && check_count (db, TH_DB_SEC_BG_INDEX, db->n_background, TH_DB_BG_INDEX_SIZE,
                         "background frames", error)
         && check_outlines (db, TH_DB_SEC_BG_OUTLINE, db->n_background, "background outlines", error)
         && check_outlines (db, TH_DB_SEC_UNIT_OUTLINE, db->n_units, "unit outlines", error);
}

static gboolean
parse_phonemes (ThDb *db, GError **error)
{
  const guint8 *vis = db->sec[TH_DB_SEC_VISEMES].data, *ph = db->sec[TH_DB_SEC_PHONEMES].data;
  g_autofree gint *vis_map = g_new (gint, db->n_visemes);
  g_autofree const char **vis_names = g_new (const char *, db->n_visemes);
  g_autoptr (GHashTable) seen = g_hash_table_new (g_str_hash, g_str_equal);

  for (guint v = 0; v < db->n_visemes; v++) {
    const char *name;
    if (!get_string (db, th_db_get_u32 (vis + v * TH_DB_NAME_SIZE), &name, "viseme", v, error))
      return FALSE;
    vis_names[v] = name;
    if (!g_hash_table_add (seen, (gpointer) name))
      return CORRUPT ("Viseme “%s” appears twice", name);
    vis_map[v] = -1;
    for (guint w = 0; w < TH_N_VISEMES; w++)
      if (strcmp (name, th_viseme_name (w)) == 0)
        vis_map[v] = w;
  }
  g_hash_table_remove_all (seen);
  db->phoneme_names = g_new (const char *, db->n_phonemes);
  for (guint p = 0; p < db->n_phonemes; p++) {
    const guint8 *rec = ph + p * TH_DB_PHONEME_SIZE;
    guint32 v = th_db_get_u32 (rec + 4);
    const char *name;
    gint internal = -1;

    if (!get_string (db, th_db_get_u32 (rec), &name, "phoneme", p, error))
      return FALSE;
    if (!g_hash_table_add (seen, (gpointer) name))
      return CORRUPT ("Phoneme “%s” appears twice", name);
    if (v >= db->n_visemes)
      return CORRUPT ("Phoneme “%s” has viseme %u of %u", name, v, db->n_visemes);
    db->phoneme_names[p] = name;
    for (guint q = 0; q < TH_N_PHONEMES; q++)
      if (strcmp (name, th_phoneme_name (q)) == 0)
        internal = q;
    /* a phoneme of a newer set: its viseme's representative still looks right */
    if (internal < 0 && vis_map[v] >= 0)
      internal = th_viseme_representative (vis_map[v]);
    if (internal < 0) {
      g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_VERSION,
                   "Phoneme “%s” of unknown viseme “%s”", name, vis_names[v]);
      return FALSE;
    }
    db->phoneme_map[p] = (guint8) internal;
  }
  return TRUE;
}

static gboolean
parse_sequences (ThDb *db, GError **error)
{
  const guint8 *rec = db->sec[TH_DB_SEC_SEQUENCES].data;
  g_autoptr (GHashTable) seen = g_hash_table_new (g_str_hash, g_str_equal);
  guint64 next_unit = 0;
  gboolean in_held_out = FALSE;

  db->sequences = g_new0 (ThDbSequence, db->n_sequences);
  for (guint s = 0; s < db->n_sequences; s++, rec += TH_DB_SEQ_SIZE) {
    ThDbSequence *seq = &db->sequences[s];
    if (!get_string (db, th_db_get_u32 (rec + TH_DB_SEQ_NAME), &seq->name, "sequence", s, error))
      return FALSE;
    if (!g_hash_table_add (seen, (gpointer) seq->name))
      return CORRUPT ("Sequence “%s” appears twice", seq->name);
    seq->flags = th_db_get_u32 (rec + TH_DB_SEQ_FLAGS);
    seq->n_frames = th_db_get_u32 (rec + TH_DB_SEQ_N_FRAMES);
    seq->first_unit = th_db_get_u32 (rec + TH_DB_SEQ_FIRST_UNIT);
    seq->n_units = th_db_get_u32 (rec + TH_DB_SEQ_N_UNITS);
    if ((seq->flags & ~TH_DB_SEQ_HELD_OUT) != 0 || th_db_get_u32 (rec + TH_DB_SEQ_RESERVED) != 0)
      return CORRUPT ("Sequence “%s” has unknown flags", seq->name);
    if (seq->first_unit != next_unit || seq->n_units > db->n_units - next_unit)
      return CORRUPT ("Sequence “%s” claims units %u + %u, expected from %" G_GUINT64_FORMAT
                      " within %u", seq->name, seq->first_unit, seq->n_units, next_unit, db->n_units);
    next_unit += seq->n_units;
    if (seq->flags & TH_DB_SEQ_HELD_OUT)
      in_held_out = TRUE;
    else if (in_held_out)
      return CORRUPT ("Sequence “%s” is not held out but follows held-out sequences", seq->name);
    else
      db->n_selectable += seq->n_units;
  }
  if (next_unit != db->n_units)
    return CORRUPT ("The sequences hold %" G_GUINT64_FORMAT " units of %u", next_unit, db->n_units);
  if (db->n_selectable == 0)
    return CORRUPT ("No units outside held-out sequences");
  return TRUE;
}

static gboolean
parse_units (ThDb *db, GError **error)
{
  const guint8 *rec = db->sec[TH_DB_SEC_UNITS].data;
  const guint8 *ph = db->sec[TH_DB_SEC_PHONEMES].data;
  const guint8 *x = db->sec[TH_DB_SEC_FEATURES].data;
  guint s = 0;
  gint64 last_frame = -1;

  for (guint u = 0; u < db->n_units; u++, rec += TH_DB_UNIT_SIZE) {
    guint32 seq = th_db_get_u32 (rec + TH_DB_UNIT_SEQUENCE), frame = th_db_get_u32 (rec + TH_DB_UNIT_FRAME);
    guint8 p = rec[TH_DB_UNIT_PHONEME], v = rec[TH_DB_UNIT_VISEME];

    while (s < db->n_sequences && u >= db->sequences[s].first_unit + db->sequences[s].n_units) {
      s++;
      last_frame = -1;
    }
    g_assert (s < db->n_sequences); /* the sequences cover all units (parse_sequences) */
    if (seq != s)
      return CORRUPT ("Unit %u belongs to sequence %u, not %u", u, s, seq);
    if ((gint64) frame <= last_frame || frame >= db->sequences[s].n_frames)
      return CORRUPT ("Unit %u: frame %u out of order or beyond the %u frames of “%s”", u, frame,
                      db->sequences[s].n_frames, db->sequences[s].name);
    last_frame = frame;
    if (p >= db->n_phonemes || v != th_db_get_u32 (ph + p * TH_DB_PHONEME_SIZE + 4))
      return CORRUPT ("Unit %u: phoneme %u / viseme %u out of range or not matching", u, p, v);
    if (th_db_get_u32 (rec + 8) >> 16 != 0) /* the reserved u16 */
      return CORRUPT ("Unit %u: reserved bytes not zero", u);
  }
  for (guint64 i = 0, n = (guint64) db->n_units * db->dim; i < n; i++)
    if (!isfinite (th_db_get_f32 (x + 4 * i)))
      return CORRUPT ("Unit %" G_GUINT64_FORMAT ": feature %" G_GUINT64_FORMAT " is not finite",
                      i / db->dim, i % db->dim);
  return TRUE;
}

static gboolean
parse_tracks (ThDb *db, GError **error)
{
  const guint8 *names = db->sec[TH_DB_SEC_TRACK_NAMES].data, *x = db->sec[TH_DB_SEC_TRACKS].data;
  g_autoptr (GHashTable) seen = g_hash_table_new (g_str_hash, g_str_equal);

  db->track_names = g_new (const char *, MAX (db->n_tracks, 1));
  for (guint g = 0; g < TH_DB_N_GEOMETRY; g++)
    db->geometry_track[g] = -1;
  for (guint t = 0; t < db->n_tracks; t++) {
    if (!get_string (db, th_db_get_u32 (names + 4 * t), &db->track_names[t], "track", t, error))
      return FALSE;
    if (!g_hash_table_add (seen, (gpointer) db->track_names[t]))
      return CORRUPT ("Track “%s” appears twice", db->track_names[t]);
    for (guint g = 0; g < TH_DB_N_GEOMETRY; g++)
      if (strcmp (db->track_names[t], geometry_names[g]) == 0)
        db->geometry_track[g] = t;
  }
  for (guint64 i = 0, n = (guint64) db->n_units * db->n_tracks; i < n; i++)
    if (!isfinite (th_db_get_f32 (x + 4 * i)))
      return CORRUPT ("Unit %" G_GUINT64_FORMAT ": track “%s” is not finite", i / db->n_tracks,
                      db->track_names[i % db->n_tracks]);
  return TRUE;
}

gboolean
th_db_check_cost_params (const ThCostParams *params, guint n_groups, GError **error)
{
  g_autoptr (GError) local = NULL;
  if (params->n_groups != 0 && params->n_groups != n_groups)
    return CORRUPT ("The unit-selection weights have %u feature weights for %u feature groups",
                    params->n_groups, n_groups);
  if (!th_cost_params_validate (params, NULL, &local))
    return CORRUPT ("%s", local->message);
  return TRUE;
}

static gboolean
parse_weights (ThDb *db, GError **error)
{
  const guint8 *k = db->sec[TH_DB_SEC_FEATURE_WEIGHTS].data, *c = db->sec[TH_DB_SEC_COST_PARAMS].data;
  guint32 flags = th_db_get_u32 (c + TH_DB_COST_FLAGS);
  ThCostParams *p = &db->params;

  for (guint g = 0; g < db->n_groups; g++) {
    db->k[g] = th_db_get_f32 (k + 4 * g);
    if (!isfinite (db->k[g]) || db->k[g] < 0.f)
      return CORRUPT ("Feature weight k[%u] = %g", g, db->k[g]);
  }
  if ((flags & ~TH_DB_COST_PRESENT) != 0)
    return CORRUPT ("Unknown flags of the unit-selection weights");
  db->params_present = flags & TH_DB_COST_PRESENT;
  if (db->sec[TH_DB_SEC_TRAJECTORY].present) {
    const guint8 *t = db->sec[TH_DB_SEC_TRAJECTORY].data;
    if (th_db_get_u32 (t + TH_DB_TRAJ_FLAGS) != (db->params_present ? TH_DB_COST_PRESENT : 0))
      return CORRUPT ("The trajectory weight's flags disagree with the unit-selection weights'");
    p->wtraj = th_db_get_f32 (t + TH_DB_TRAJ_WEIGHT);
    if (!db->params_present && p->wtraj != 0.f)
      return CORRUPT ("An absent trajectory weight is not zero");
  }
  if (!db->params_present)
    return zero_bytes (c, TH_DB_COST_SIZE) ? TRUE : CORRUPT ("Absent unit-selection weights are not zero");
  p->n = th_db_get_u32 (c + TH_DB_COST_N);
  p->p = th_db_get_u32 (c + TH_DB_COST_P);
  p->n_groups = th_db_get_u32 (c + TH_DB_COST_N_GROUPS);
  p->beta1 = th_db_get_f32 (c + TH_DB_COST_BETA1);
  p->beta2 = th_db_get_f32 (c + TH_DB_COST_BETA1 + 4);
  p->wtc = th_db_get_f32 (c + TH_DB_COST_BETA1 + 8);
  p->wcc = th_db_get_f32 (c + TH_DB_COST_BETA1 + 12);
  p->wccf = th_db_get_f32 (c + TH_DB_COST_BETA1 + 16);
  p->wccg = th_db_get_f32 (c + TH_DB_COST_BETA1 + 20);
  if (p->n_groups > TH_DB_MAX_GROUPS)
    return CORRUPT ("The unit-selection weights have %u feature weights", p->n_groups);
  for (guint g = 0; g < TH_DB_MAX_GROUPS; g++) {
    p->k[g] = th_db_get_f32 (c + TH_DB_COST_K + 4 * g);
    if (g >= p->n_groups && p->k[g] != 0.f)
      return CORRUPT ("Unused feature weight %u of the unit-selection weights is not zero", g);
  }
  return th_db_check_cost_params (p, db->n_groups, error);
}

/* Entries are contiguous: entry i starts where entry i-1 ends, the last ends with
 * the data section, and none is empty. */
static gboolean
parse_index (ThDb *db, ThDbSectionType index, ThDbSectionType data, guint n, guint entry_size,
             const char *what, GError **error)
{
  const guint8 *e = db->sec[index].data;
  guint64 next = 0, data_size = db->sec[data].size;

  for (guint i = 0; i < n; i++, e += entry_size) {
    guint64 offset = th_db_get_u64 (e + TH_DB_IX_OFFSET);
    guint32 size = th_db_get_u32 (e + TH_DB_IX_SIZE);
    if (offset != next || size == 0 || size > data_size - next)
      return CORRUPT ("%s %u: %u bytes at %" G_GUINT64_FORMAT " do not follow the previous one at %"
                      G_GUINT64_FORMAT " within the %" G_GUINT64_FORMAT "-byte data section",
                      what, i, size, offset, next, data_size);
    next += size;
    if (entry_size == TH_DB_BG_INDEX_SIZE)
      for (guint j = 0; j < 6; j++)
        if (!isfinite (th_db_get_f32 (e + TH_DB_IX_PLACEMENT + 4 * j)))
          return CORRUPT ("%s %u: placement is not finite", what, i);
  }
  if (next != data_size)
    return CORRUPT ("%" G_GUINT64_FORMAT " bytes of the %s data are not indexed", data_size - next, what);
  return TRUE;
}

ThDb *
th_db_open_bytes (GBytes *bytes, GError **error)
{
  ThDb *db;

  g_return_val_if_fail (bytes != NULL, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  db = g_new0 (ThDb, 1);
  db->ref_count = 1;
  db->bytes = g_bytes_ref (bytes);
  db->data = g_bytes_get_data (bytes, &db->size);
  if (db->data == NULL)
    db->data = (const guint8 *) "";
  if (!parse_header (db, error) || !parse_sections (db, error) || !parse_phonemes (db, error)
      || !parse_sequences (db, error) || !parse_units (db, error) || !parse_tracks (db, error)
      || !parse_weights (db, error)
      || !parse_index (db, TH_DB_SEC_IMAGE_INDEX, TH_DB_SEC_IMAGE_DATA, db->n_units,
                       TH_DB_INDEX_SIZE, "Image", error)
      || !parse_index (db, TH_DB_SEC_BG_INDEX, TH_DB_SEC_BG_DATA, db->n_background,
                       TH_DB_BG_INDEX_SIZE, "Background frame", error)) {
    th_db_unref (db);
    return NULL;
  }
  return db;
}

ThDb *
th_db_open (const char *path, GError **error)
{
  g_autoptr (GError) local = NULL;
  g_autoptr (GMappedFile) map = NULL;
  g_autoptr (GBytes) bytes = NULL;
  ThDb *db;

  g_return_val_if_fail (path != NULL, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  map = g_mapped_file_new (path, FALSE, &local);
  if (map == NULL) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_IO, "%s", local->message);
    return NULL;
  }
  bytes = g_mapped_file_get_bytes (map);
  db = th_db_open_bytes (bytes, error);
  if (db == NULL)
    g_prefix_error (error, "Database “%s”: ", path);
  return db;
}

ThDb *
th_db_ref (ThDb *db)
{
  g_return_val_if_fail (db != NULL, NULL);
  g_atomic_int_inc (&db->ref_count);
  return db;
}

void
th_db_unref (ThDb *db)
{
  if (db == NULL || !g_atomic_int_dec_and_test (&db->ref_count))
    return;
  g_clear_pointer (&db->table, th_unit_table_unref);
  g_free (db->sequences);
  g_free (db->phoneme_names);
  g_free (db->track_names);
  g_bytes_unref (db->bytes);
  g_free (db);
}
