/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-access.c: reading an open speaker database: units, sequences, tracks,
 * images, weights, and the complete check. */
#include "th-db.h"

#include <math.h>
#include <string.h>

#include "th-db-image.h"
#include "th-db-private.h"
#include "th-rest-unit.h"
#include "th-trajectory.h"

const guint8 *
th_db_data (const ThDb *db, gsize *size)
{
  *size = db->size;
  return db->data;
}

void
th_db_section_range (const ThDb *db, ThDbSectionType type, guint64 *offset, guint64 *size)
{
  g_return_if_fail (type > 0 && type < TH_DB_N_SECTION_TYPES);
  *offset = db->sec[type].offset;
  *size = db->sec[type].size;
}

guint
th_db_version (const ThDb *db)
{
  return db->version;
}

guint64
th_db_file_size (const ThDb *db)
{
  return db->size;
}

void
th_db_fps (const ThDb *db, guint *fps_n, guint *fps_d)
{
  if (fps_n)
    *fps_n = db->fps_n;
  if (fps_d)
    *fps_d = db->fps_d;
}

guint
th_db_n_units (const ThDb *db)
{
  return db->n_units;
}

guint
th_db_n_selectable_units (const ThDb *db)
{
  return db->n_selectable;
}

void
th_db_get_unit (const ThDb *db, guint u, ThDbUnit *unit)
{
  const guint8 *rec;
  g_return_if_fail (u < db->n_units);
  rec = db->sec[TH_DB_SEC_UNITS].data + (gsize) u * TH_DB_UNIT_SIZE;
  unit->sequence = th_db_get_u32 (rec + TH_DB_UNIT_SEQUENCE);
  unit->frame = th_db_get_u32 (rec + TH_DB_UNIT_FRAME);
  unit->phoneme = db->phoneme_map[rec[TH_DB_UNIT_PHONEME]];
  unit->viseme = th_phoneme_viseme (unit->phoneme);
}

gboolean
th_db_units_consecutive (const ThDb *db, guint a, guint b)
{
  ThDbUnit ua, ub;
  if (a >= db->n_units || b >= db->n_units)
    return FALSE;
  th_db_get_unit (db, a, &ua);
  th_db_get_unit (db, b, &ub);
  return ua.sequence == ub.sequence && ub.frame == ua.frame + 1;
}

guint
th_db_dim (const ThDb *db)
{
  return db->dim;
}

guint
th_db_n_groups (const ThDb *db)
{
  return db->n_groups;
}

guint
th_db_group_size (const ThDb *db, guint g)
{
  g_return_val_if_fail (g < db->n_groups, 0);
  return db->group_sizes[g];
}

void
th_db_unit_features (const ThDb *db, guint u, float *out)
{
  const guint8 *x;
  g_return_if_fail (u < db->n_units);
  x = db->sec[TH_DB_SEC_FEATURES].data + (gsize) u * db->dim * 4;
#if G_BYTE_ORDER == G_LITTLE_ENDIAN
  memcpy (out, x, (gsize) db->dim * 4);
#else
  for (guint d = 0; d < db->dim; d++)
    out[d] = th_db_get_f32 (x + 4 * d);
#endif
}

/* The predictor of trajectory-guided selection over the selectable units' opening,
 * width and first texture parameters (up to three of feature group 0), in this
 * order: th-eval reads parameter 0 as the opening. */
#define TRAJECTORY_TEXTURE 3

static void
attach_trajectory (ThDb *db, ThUnitTable *table)
{
  guint n_tex = db->n_groups > 0 ? MIN (db->group_sizes[0], TRAJECTORY_TEXTURE) : 0;
  guint np = 2 + n_tex, n = db->n_selectable;
  g_autofree float *params = g_new (float, (gsize) MAX (n, 1) * np);
  g_autofree float *x = g_new (float, MAX (db->dim, 1));
  g_autoptr (ThTrajectory) traj = NULL;
  float geometry[TH_DB_N_GEOMETRY];

  for (guint u = 0; u < n; u++) {
    float *p = params + (gsize) u * np;
    th_db_unit_geometry (db, u, geometry);
    th_db_unit_features (db, u, x);
    p[0] = isfinite (geometry[TH_DB_GEOMETRY_OPENING]) ? geometry[TH_DB_GEOMETRY_OPENING] : 0.f;
    p[1] = isfinite (geometry[TH_DB_GEOMETRY_WIDTH]) ? geometry[TH_DB_GEOMETRY_WIDTH] : 0.f;
    for (guint d = 0; d < n_tex; d++)
      p[2 + d] = x[d];
  }
  /* finite parameters of at least one unit: this cannot fail */
  traj = th_trajectory_new (table, np, params, NULL);
  if (traj)
    th_unit_table_set_trajectory (table, traj);
}

static ThUnitTable *
build_table (ThDb *db)
{
  ThUnitTable *table = th_unit_table_new (db->n_groups, db->group_sizes);
  g_autofree float *x = g_new (float, MAX (db->dim, 1));
  g_autoptr (GError) error = NULL;

  for (guint u = 0; u < db->n_selectable; u++) {
    ThDbUnit unit;
    th_db_get_unit (db, u, &unit);
    th_db_unit_features (db, u, x);
    if (!th_unit_table_add (table, unit.sequence, unit.frame, unit.phoneme, x, &error))
      break;
  }
  /* th_db_open checked order, phonemes and features: this cannot fail */
  if (error == NULL)
    th_unit_table_finish (table, &error);
  if (error != NULL)
    g_error ("th_db_unit_table: %s", error->message);
  attach_trajectory (db, table);
  {
    g_autofree guint8 *flags = g_new0 (guint8, MAX (db->n_selectable, 1));
    if (th_db_mouth_flags (db, flags) > 0)
      th_unit_table_set_mouth_flags (table, flags);
  }
  return table;
}

ThUnitTable *
th_db_unit_table (ThDb *db)
{
  g_return_val_if_fail (db != NULL, NULL);
  if (g_once_init_enter (&db->table))
    g_once_init_leave (&db->table, build_table (db));
  return th_unit_table_ref (db->table);
}

guint
th_db_n_sequences (const ThDb *db)
{
  return db->n_sequences;
}

const char *
th_db_sequence_name (const ThDb *db, guint s)
{
  g_return_val_if_fail (s < db->n_sequences, NULL);
  return db->sequences[s].name;
}

gboolean
th_db_sequence_held_out (const ThDb *db, guint s)
{
  g_return_val_if_fail (s < db->n_sequences, FALSE);
  return (db->sequences[s].flags & TH_DB_SEQ_HELD_OUT) != 0;
}

guint
th_db_sequence_n_frames (const ThDb *db, guint s)
{
  g_return_val_if_fail (s < db->n_sequences, 0);
  return db->sequences[s].n_frames;
}

void
th_db_sequence_units (const ThDb *db, guint s, guint *first, guint *n)
{
  g_return_if_fail (s < db->n_sequences);
  if (first)
    *first = db->sequences[s].first_unit;
  if (n)
    *n = db->sequences[s].n_units;
}

gint
th_db_find_sequence (const ThDb *db, const char *name)
{
  for (guint s = 0; s < db->n_sequences; s++)
    if (strcmp (db->sequences[s].name, name) == 0)
      return s;
  return -1;
}

guint
th_db_n_tracks (const ThDb *db)
{
  return db->n_tracks;
}

const char *
th_db_track_name (const ThDb *db, guint t)
{
  g_return_val_if_fail (t < db->n_tracks, NULL);
  return db->track_names[t];
}

gint
th_db_find_track (const ThDb *db, const char *name)
{
  for (guint t = 0; t < db->n_tracks; t++)
    if (strcmp (db->track_names[t], name) == 0)
      return t;
  return -1;
}

float
th_db_track_value (const ThDb *db, guint t, guint u)
{
  g_return_val_if_fail (t < db->n_tracks && u < db->n_units, NAN);
  return th_db_get_f32 (db->sec[TH_DB_SEC_TRACKS].data + ((gsize) u * db->n_tracks + t) * 4);
}

void
th_db_unit_geometry (const ThDb *db, guint u, float geometry[TH_DB_N_GEOMETRY])
{
  g_return_if_fail (u < db->n_units);
  for (guint g = 0; g < TH_DB_N_GEOMETRY; g++)
    geometry[g] = db->geometry_track[g] < 0 ? NAN : th_db_track_value (db, db->geometry_track[g], u);
}

void
th_db_mouth_size (const ThDb *db, guint *width, guint *height)
{
  if (width)
    *width = db->mouth_w;
  if (height)
    *height = db->mouth_h;
}

/* Entry I of an index: the checked, CRC-verified compressed bytes. */
static const guint8 *
index_blob (const ThDb *db, ThDbSectionType index, ThDbSectionType data, guint i, guint entry_size,
            gsize *size, const char *what, GError **error)
{
  const guint8 *e = db->sec[index].data + (gsize) i * entry_size;
  const guint8 *blob = db->sec[data].data + th_db_get_u64 (e + TH_DB_IX_OFFSET);
  *size = th_db_get_u32 (e + TH_DB_IX_SIZE);
  if (th_db_crc32 (0, blob, *size) != th_db_get_u32 (e + TH_DB_IX_CRC)) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CHECKSUM, "The checksum of %s %u does not match", what, i);
    return NULL;
  }
  return blob;
}

gboolean
th_db_mouth_image (const ThDb *db, guint u, guint8 *rgb_out, GError **error)
{
  const guint8 *blob;
  gsize size;

  g_return_val_if_fail (db != NULL && u < db->n_units && rgb_out != NULL, FALSE);
  blob = index_blob (db, TH_DB_SEC_IMAGE_INDEX, TH_DB_SEC_IMAGE_DATA, u, TH_DB_INDEX_SIZE, &size,
                     "the image of unit", error);
  if (blob == NULL)
    return FALSE;
  if (!th_db_image_decode (blob, size, db->mouth_w, db->mouth_h, rgb_out, error)) {
    g_prefix_error (error, "Unit %u: ", u);
    return FALSE;
  }
  return TRUE;
}

gsize
th_db_mouth_image_size (const ThDb *db, guint u)
{
  g_return_val_if_fail (u < db->n_units, 0);
  return th_db_get_u32 (db->sec[TH_DB_SEC_IMAGE_INDEX].data + (gsize) u * TH_DB_INDEX_SIZE + TH_DB_IX_SIZE);
}

guint
th_db_n_background_frames (const ThDb *db)
{
  return db->n_background;
}

void
th_db_background_size (const ThDb *db, guint *width, guint *height)
{
  if (width)
    *width = db->bg_w;
  if (height)
    *height = db->bg_h;
}

void
th_db_background_placement (const ThDb *db, guint i, float placement[6])
{
  const guint8 *e;
  g_return_if_fail (i < db->n_background);
  e = db->sec[TH_DB_SEC_BG_INDEX].data + (gsize) i * TH_DB_BG_INDEX_SIZE;
  for (guint j = 0; j < 6; j++)
    placement[j] = th_db_get_f32 (e + TH_DB_IX_PLACEMENT + 4 * j);
}

/* Record I of an outline section (present, of COUNT records) into OUTLINE: TRUE
 * when any row is known. Records are TH_OUTLINE_N_VALUES floats, or the rows
 * alone in files written before the chin (th-db.c checks that it is one of the
 * two). */
static gboolean
read_outline (const ThDb *db, ThDbSectionType type, guint count, guint i, ThOutline *outline)
{
  float v[TH_OUTLINE_N_VALUES];
  guint n_values = (guint) (db->sec[type].size / (4 * (guint64) count));
  const guint8 *e = db->sec[type].data + (gsize) i * 4 * n_values;

  for (guint j = 0; j < n_values; j++)
    v[j] = th_db_get_f32 (e + 4 * j);
  th_outline_from_values (v, n_values, outline);
  /* what a file says is data: a row must be two finite edges or unknown */
  for (guint k = 0; k < TH_OUTLINE_ROWS; k++)
    if (!(isfinite (outline->left[k]) && isfinite (outline->right[k])))
      outline->left[k] = outline->right[k] = NAN;
  if (!th_outline_has_chin (outline))
    outline->chin_u = outline->chin_v = NAN;
  return th_outline_known (outline);
}

gboolean
th_db_background_outline (const ThDb *db, guint i, ThOutline *outline)
{
  g_return_val_if_fail (db != NULL && outline != NULL, FALSE);
  th_outline_unknown (outline);
  g_return_val_if_fail (i < db->n_background, FALSE);
  return db->sec[TH_DB_SEC_BG_OUTLINE].present
         && read_outline (db, TH_DB_SEC_BG_OUTLINE, db->n_background, i, outline);
}

gboolean
th_db_unit_outline (const ThDb *db, guint u, ThOutline *outline)
{
  g_return_val_if_fail (db != NULL && outline != NULL, FALSE);
  th_outline_unknown (outline);
  g_return_val_if_fail (u < db->n_units, FALSE);
  return db->sec[TH_DB_SEC_UNIT_OUTLINE].present
         && read_outline (db, TH_DB_SEC_UNIT_OUTLINE, db->n_units, u, outline);
}

gboolean
th_db_background_frame (const ThDb *db, guint i, guint8 *rgb_out, float placement[6], GError **error)
{
  const guint8 *blob;
  gsize size;

  g_return_val_if_fail (db != NULL && i < db->n_background && rgb_out != NULL, FALSE);
  blob = index_blob (db, TH_DB_SEC_BG_INDEX, TH_DB_SEC_BG_DATA, i, TH_DB_BG_INDEX_SIZE, &size,
                     "background frame", error);
  if (blob == NULL)
    return FALSE;
  if (!th_db_image_decode (blob, size, db->bg_w, db->bg_h, rgb_out, error)) {
    g_prefix_error (error, "Background frame %u: ", i);
    return FALSE;
  }
  if (placement)
    th_db_background_placement (db, i, placement);
  return TRUE;
}

void
th_db_feature_weights (const ThDb *db, float *k)
{
  memcpy (k, db->k, db->n_groups * sizeof (float));
}

gboolean
th_db_get_weights (const ThDb *db, ThCostParams *params)
{
  g_return_val_if_fail (db != NULL && params != NULL, FALSE);
  if (db->params_present) {
    *params = db->params;
    return TRUE;
  }
  th_cost_params_init (params);
  params->n_groups = db->n_groups;
  memcpy (params->k, db->k, db->n_groups * sizeof (float));
  return FALSE;
}

guint
th_db_n_file_phonemes (const ThDb *db)
{
  return db->n_phonemes;
}

const char *
th_db_file_phoneme_name (const ThDb *db, guint p)
{
  g_return_val_if_fail (p < db->n_phonemes, NULL);
  return db->phoneme_names[p];
}

gboolean
th_db_verify (const ThDb *db, GError **error)
{
  g_autofree guint8 *mouth = NULL, *bg = NULL;
  static const ThDbSectionType lazy[] = { TH_DB_SEC_IMAGE_DATA, TH_DB_SEC_BG_DATA };

  g_return_val_if_fail (db != NULL, FALSE);

  for (guint i = 0; i < G_N_ELEMENTS (lazy); i++) {
    const ThDbSection *s = &db->sec[lazy[i]];
    if (th_db_crc32 (0, s->data, s->size) != s->crc) {
      g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_CHECKSUM, "The checksum of the %s section does not match",
                   th_db_section_names[lazy[i]]);
      return FALSE;
    }
  }
  mouth = g_malloc ((gsize) db->mouth_w * db->mouth_h * 3);
  for (guint u = 0; u < db->n_units; u++)
    if (!th_db_mouth_image (db, u, mouth, error))
      return FALSE;
  if (db->n_background > 0) {
    bg = g_malloc ((gsize) db->bg_w * db->bg_h * 3);
    for (guint i = 0; i < db->n_background; i++)
      if (!th_db_background_frame (db, i, bg, NULL, error))
        return FALSE;
  }
  return TRUE;
}
