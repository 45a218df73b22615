/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-writer.c: collecting a speaker database and writing the file. */
#include "th-db.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "th-db-image.h"
#include "th-db-private.h"

typedef struct {
  guint32 frame;
  guint8 phoneme;
  guint32 blob_offset, blob_size, crc;
  float outline[TH_OUTLINE_N_VALUES]; /* NaN: unknown */
} WUnit;

typedef struct {
  char *name;
  gboolean held_out;
  guint32 n_frames; /* th_db_writer_set_sequence_frames, or 0 */
  GArray *units;    /* WUnit */
  GArray *features; /* float, dim per unit */
  GArray *geometry; /* float, TH_DB_N_GEOMETRY per unit */
  GByteArray *blobs;
} WSeq;

typedef struct {
  GBytes *blob;
  guint32 crc;
  float placement[6];
  float outline[TH_OUTLINE_N_VALUES]; /* NaN: unknown */
} WBackground;

struct _ThDbWriter {
  GMutex lock;
  guint fps_n, fps_d, mouth_w, mouth_h, n_groups, dim;
  guint group_sizes[TH_DB_MAX_GROUPS];
  int level;
  GPtrArray *seqs;     /* WSeq */
  GArray *background;  /* WBackground */
  guint bg_w, bg_h;
  guint64 n_units;
  gboolean k_set, params_set;
  float k[TH_DB_MAX_GROUPS];
  ThCostParams params;
};

static void
wseq_free (gpointer data)
{
  WSeq *s = data;
  g_free (s->name);
  g_array_unref (s->units);
  g_array_unref (s->features);
  g_array_unref (s->geometry);
  g_byte_array_unref (s->blobs);
  g_free (s);
}

static void
wbackground_clear (gpointer data)
{
  g_bytes_unref (((WBackground *) data)->blob);
}

ThDbWriter *
th_db_writer_new (guint fps_n, guint fps_d, guint mouth_width, guint mouth_height,
                  guint n_groups, const guint *group_sizes)
{
  ThDbWriter *w;

  g_return_val_if_fail (fps_n > 0 && fps_d > 0, NULL);
  g_return_val_if_fail (mouth_width > 0 && mouth_width <= TH_DB_MAX_IMAGE_SIDE, NULL);
  g_return_val_if_fail (mouth_height > 0 && mouth_height <= TH_DB_MAX_IMAGE_SIDE, NULL);
  g_return_val_if_fail (n_groups <= TH_DB_MAX_GROUPS && (n_groups == 0 || group_sizes != NULL), NULL);

  w = g_new0 (ThDbWriter, 1);
  g_mutex_init (&w->lock);
  w->fps_n = fps_n;
  w->fps_d = fps_d;
  w->mouth_w = mouth_width;
  w->mouth_h = mouth_height;
  w->n_groups = n_groups;
  for (guint g = 0; g < n_groups; g++) {
    w->group_sizes[g] = group_sizes[g];
    w->dim += group_sizes[g];
  }
  if (w->dim > TH_DB_MAX_DIM) {
    g_critical ("th_db_writer_new: feature dimension %u exceeds %u", w->dim, TH_DB_MAX_DIM);
    g_free (w);
    return NULL;
  }
  w->level = 4;
  w->seqs = g_ptr_array_new_with_free_func (wseq_free);
  w->background = g_array_new (FALSE, FALSE, sizeof (WBackground));
  g_array_set_clear_func (w->background, wbackground_clear);
  return w;
}

void
th_db_writer_free (ThDbWriter *writer)
{
  if (writer == NULL)
    return;
  g_ptr_array_unref (writer->seqs);
  g_array_unref (writer->background);
  g_mutex_clear (&writer->lock);
  g_free (writer);
}

void
th_db_writer_set_compression (ThDbWriter *writer, int level)
{
  g_return_if_fail (writer != NULL && level >= -1 && level <= 9);
  writer->level = level;
}

guint
th_db_writer_add_sequence (ThDbWriter *writer, const char *name, gboolean held_out)
{
  WSeq *s;
  guint index;

  g_return_val_if_fail (writer != NULL, G_MAXUINT);
  g_return_val_if_fail (name != NULL && *name != '\0' && g_utf8_validate (name, -1, NULL), G_MAXUINT);

  s = g_new0 (WSeq, 1);
  s->name = g_strdup (name);
  s->held_out = held_out;
  s->units = g_array_new (FALSE, FALSE, sizeof (WUnit));
  s->features = g_array_new (FALSE, FALSE, sizeof (float));
  s->geometry = g_array_new (FALSE, FALSE, sizeof (float));
  s->blobs = g_byte_array_new ();
  g_mutex_lock (&writer->lock);
  index = writer->seqs->len;
  g_ptr_array_add (writer->seqs, s);
  g_mutex_unlock (&writer->lock);
  return index;
}

void
th_db_writer_set_sequence_frames (ThDbWriter *writer, guint seq, guint32 n_frames)
{
  g_return_if_fail (writer != NULL);
  g_mutex_lock (&writer->lock);
  if (seq < writer->seqs->len)
    ((WSeq *) g_ptr_array_index (writer->seqs, seq))->n_frames = n_frames;
  g_mutex_unlock (&writer->lock);
  g_return_if_fail (seq < writer->seqs->len);
}

static gboolean
all_finite (const float *x, guint n)
{
  for (guint i = 0; i < n; i++)
    if (!isfinite (x[i]))
      return FALSE;
  return TRUE;
}

gboolean
th_db_writer_add_unit (ThDbWriter *writer, guint seq, guint32 frame, ThPhoneme phoneme,
                       const float *features, const float geometry[TH_DB_N_GEOMETRY],
                       const guint8 *mouth_rgb, GError **error)
{
  g_autoptr (GBytes) blob = NULL;
  const guint8 *data;
  gsize size;
  WUnit unit = { .frame = frame, .phoneme = (guint8) phoneme };
  WSeq *s;
  gboolean ok = TRUE;

  g_return_val_if_fail (writer != NULL && mouth_rgb != NULL && geometry != NULL, FALSE);
  g_return_val_if_fail (features != NULL || writer->dim == 0, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if ((guint) phoneme >= TH_N_PHONEMES || !all_finite (features, writer->dim)
      || !all_finite (geometry, TH_DB_N_GEOMETRY)) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID,
                 "Unit at frame %u: phoneme out of range or features/geometry not finite", frame);
    return FALSE;
  }
  /* the expensive part, outside the lock */
  blob = th_db_image_compress (mouth_rgb, writer->mouth_w, writer->mouth_h, writer->level);
  data = g_bytes_get_data (blob, &size);
  unit.blob_size = (guint32) size;
  unit.crc = th_db_crc32 (0, data, size);

  g_mutex_lock (&writer->lock);
  if (seq >= writer->seqs->len) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID, "No sequence %u", seq);
    ok = FALSE;
    goto out;
  }
  s = g_ptr_array_index (writer->seqs, seq);
  if (s->units->len > 0 && frame <= g_array_index (s->units, WUnit, s->units->len - 1).frame) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID,
                 "Sequence “%s”: frame %u does not follow frame %u", s->name, frame,
                 g_array_index (s->units, WUnit, s->units->len - 1).frame);
    ok = FALSE;
    goto out;
  }
  if (writer->n_units >= G_MAXUINT32 || s->blobs->len > G_MAXUINT32 - size) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID, "Sequence “%s”: too many units", s->name);
    ok = FALSE;
    goto out;
  }
  for (guint j = 0; j < TH_OUTLINE_N_VALUES; j++)
    unit.outline[j] = NAN;
  unit.blob_offset = s->blobs->len;
  g_byte_array_append (s->blobs, data, size);
  g_array_append_val (s->units, unit);
  g_array_append_vals (s->features, features, writer->dim);
  g_array_append_vals (s->geometry, geometry, TH_DB_N_GEOMETRY);
  writer->n_units++;
out:
  g_mutex_unlock (&writer->lock);
  return ok;
}

static gint
cmp_unit_frame (gconstpointer key, gconstpointer elem)
{
  guint32 f = *(const guint32 *) key, g = ((const WUnit *) elem)->frame;
  return (f > g) - (f < g);
}

void
th_db_writer_set_unit_outline (ThDbWriter *writer, guint seq, guint32 frame,
                               const ThOutline *outline)
{
  WUnit *unit = NULL;

  g_return_if_fail (writer != NULL && outline != NULL);
  g_mutex_lock (&writer->lock);
  if (seq < writer->seqs->len) {
    WSeq *s = g_ptr_array_index (writer->seqs, seq);
    /* frames grow within a sequence */
    unit = bsearch (&frame, s->units->data, s->units->len, sizeof (WUnit), cmp_unit_frame);
    if (unit != NULL)
      th_outline_to_values (outline, unit->outline);
  }
  g_mutex_unlock (&writer->lock);
  g_return_if_fail (unit != NULL);
}

void
th_db_writer_set_background_outline (ThDbWriter *writer, guint i, const ThOutline *outline)
{
  g_return_if_fail (writer != NULL && outline != NULL);
  g_mutex_lock (&writer->lock);
  if (i < writer->background->len)
    th_outline_to_values (outline, g_array_index (writer->background, WBackground, i).outline);
  g_mutex_unlock (&writer->lock);
  g_return_if_fail (i < writer->background->len);
}

gboolean
th_db_writer_add_background_frame (ThDbWriter *writer, guint width, guint height, const guint8 *rgb,
                                   const float placement[6], GError **error)
{
  WBackground bg;
  gboolean ok = TRUE;
  const guint8 *data;
  gsize size;

  g_return_val_if_fail (writer != NULL && rgb != NULL && placement != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  if (width == 0 || height == 0 || width > TH_DB_MAX_IMAGE_SIDE || height > TH_DB_MAX_IMAGE_SIDE
      || !all_finite (placement, 6)) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID,
                 "Background frame of %ux%u pixels or its placement is invalid", width, height);
    return FALSE;
  }
  bg.blob = th_db_image_compress (rgb, width, height, writer->level);
  data = g_bytes_get_data (bg.blob, &size);
  bg.crc = th_db_crc32 (0, data, size);
  memcpy (bg.placement, placement, sizeof bg.placement);
  for (guint j = 0; j < TH_OUTLINE_N_VALUES; j++)
    bg.outline[j] = NAN;

  g_mutex_lock (&writer->lock);
  if (writer->background->len > 0 && (width != writer->bg_w || height != writer->bg_h)) {
    g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID,
                 "Background frame of %ux%u pixels; the others have %ux%u", width, height,
                 writer->bg_w, writer->bg_h);
    g_bytes_unref (bg.blob);
    ok = FALSE;
  } else if (writer->background->len >= G_MAXUINT32 - 1) {
    g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_INVALID, "Too many background frames");
    g_bytes_unref (bg.blob);
    ok = FALSE;
  } else {
    writer->bg_w = width;
    writer->bg_h = height;
    g_array_append_val (writer->background, bg);
  }
  g_mutex_unlock (&writer->lock);
  return ok;
}

void
th_db_writer_set_feature_weights (ThDbWriter *writer, const float *k)
{
  g_return_if_fail (writer != NULL && (k != NULL || writer->n_groups == 0));
  for (guint g = 0; g < writer->n_groups; g++)
    g_return_if_fail (isfinite (k[g]) && k[g] >= 0.f);
  memcpy (writer->k, k, writer->n_groups * sizeof (float));
  writer->k_set = TRUE;
}

void
th_db_writer_set_weights (ThDbWriter *writer, const ThCostParams *params)
{
  g_return_if_fail (writer != NULL);
  writer->params_set = params != NULL;
  if (params)
    writer->params = *params;
}

guint
th_db_writer_n_units (ThDbWriter *writer)
{
  guint n;
  g_mutex_lock (&writer->lock);
  n = (guint) writer->n_units;
  g_mutex_unlock (&writer->lock);
  return n;
}

void
th_db_encode_cost_params (guint8 *out, const ThCostParams *p)
{
  memset (out, 0, TH_DB_COST_SIZE);
  if (p == NULL)
    return;
  th_db_put_u32 (out + TH_DB_COST_FLAGS, TH_DB_COST_PRESENT);
  th_db_put_u32 (out + TH_DB_COST_N, p->n);
  th_db_put_u32 (out + TH_DB_COST_P, p->p);
  th_db_put_u32 (out + TH_DB_COST_N_GROUPS, p->n_groups);
  th_db_put_f32 (out + TH_DB_COST_BETA1, p->beta1);
  th_db_put_f32 (out + TH_DB_COST_BETA1 + 4, p->beta2);
  th_db_put_f32 (out + TH_DB_COST_BETA1 + 8, p->wtc);
  th_db_put_f32 (out + TH_DB_COST_BETA1 + 12, p->wcc);
  th_db_put_f32 (out + TH_DB_COST_BETA1 + 16, p->wccf);
  th_db_put_f32 (out + TH_DB_COST_BETA1 + 20, p->wccg);
  for (guint g = 0; g < p->n_groups && g < TH_DB_MAX_GROUPS; g++)
    th_db_put_f32 (out + TH_DB_COST_K + 4 * g, p->k[g]);
}

void
th_db_encode_trajectory (guint8 *out, const ThCostParams *p)
{
  memset (out, 0, TH_DB_TRAJ_SIZE);
  if (p == NULL)
    return;
  th_db_put_u32 (out + TH_DB_TRAJ_FLAGS, TH_DB_COST_PRESENT);
  th_db_put_f32 (out + TH_DB_TRAJ_WEIGHT, p->wtraj);
}

static guint32
add_string (GByteArray *strings, const char *s)
{
  guint32 offset = strings->len;
  g_byte_array_append (strings, (const guint8 *) s, strlen (s) + 1);
  return offset;
}

static void
append_u32 (GByteArray *a, guint32 v)
{
  guint8 b[4];
  th_db_put_u32 (b, v);
  g_byte_array_append (a, b, 4);
}

static void
append_u64 (GByteArray *a, guint64 v)
{
  guint8 b[8];
  th_db_put_u64 (b, v);
  g_byte_array_append (a, b, 8);
}

static void
append_f32s (GByteArray *a, const float *x, gsize n)
{
#if G_BYTE_ORDER == G_LITTLE_ENDIAN
  g_byte_array_append (a, (const guint8 *) x, n * 4);
#else
  for (gsize i = 0; i < n; i++) {
    guint8 b[4];
    th_db_put_f32 (b, x[i]);
    g_byte_array_append (a, b, 4);
  }
#endif
}

/* k_d of the selectable units, as a reader would derive them. */
static void
discrimination_weights (ThDbWriter *w, const guint *order, guint n_seqs, float *k)
{
  g_autoptr (ThUnitTable) table = th_unit_table_new (w->n_groups, w->group_sizes);
  for (guint i = 0; i < n_seqs; i++) {
    WSeq *s = g_ptr_array_index (w->seqs, order[i]);
    if (s->held_out)
      break;
    for (guint j = 0; j < s->units->len; j++) {
      WUnit *unit = &g_array_index (s->units, WUnit, j);
      th_unit_table_add (table, i, unit->frame, unit->phoneme,
                         &g_array_index (s->features, float, (gsize) j * w->dim), NULL);
    }
  }
  th_unit_table_finish (table, NULL);
  th_unit_table_discrimination_weights (table, k);
}

/* Writes to PATH, or into *BYTES when PATH is NULL. */
static gboolean
write_database (ThDbWriter *w, const char *path, GBytes **bytes, GError **error)
{
  enum { N = TH_DB_N_SECTION_TYPES };
  g_autofree guint *order = NULL;
  GByteArray *sec[N] = { NULL };
  guint64 sec_offset[N] = { 0 }, sec_size[N] = { 0 };
  guint32 sec_crc[N] = { 0 };
  guint8 header[TH_DB_HEADER_SIZE] = { 0 };
  guint8 table[(N - 1) * TH_DB_SECTION_ENTRY_SIZE] = { 0 };
  guint n_seqs = w->seqs->len, n_order = 0;
  guint64 n_selectable = 0, unit_index = 0, image_offset = 0, pos;
  float k[TH_DB_MAX_GROUPS] = { 0 };
  guint8 cost[TH_DB_COST_SIZE], traj[TH_DB_TRAJ_SIZE];
  ThDbOut *out;
  gboolean ok = FALSE;

  /* held-out sequences last: the selectable units are then a prefix */
  order = g_new (guint, MAX (n_seqs, 1));
  for (int pass = 0; pass < 2; pass++)
    for (guint s = 0; s < n_seqs; s++) {
      WSeq *seq = g_ptr_array_index (w->seqs, s);
      if (seq->held_out == (pass == 1))
        order[n_order++] = s;
      if (pass == 0 && !seq->held_out)
        n_selectable += seq->units->len;
    }
  if (n_selectable == 0) {
    g_set_error_literal (error, TH_DB_ERROR, TH_DB_ERROR_INVALID,
                         "No units outside held-out sequences: nothing to write");
    return FALSE;
  }
  if (w->params_set) {
    g_autoptr (GError) local = NULL;
    if (!th_db_check_cost_params (&w->params, w->n_groups, &local)) {
      g_set_error (error, TH_DB_ERROR, TH_DB_ERROR_INVALID, "%s", local->message);
      return FALSE;
    }
  }
  if (w->k_set)
    memcpy (k, w->k, sizeof k);
  else if (w->n_groups > 0)
    discrimination_weights (w, order, n_seqs, k);
  th_db_encode_cost_params (cost, w->params_set ? &w->params : NULL);
  th_db_encode_trajectory (traj, w->params_set ? &w->params : NULL);

  for (guint t = 1; t < N; t++)
    sec[t] = g_byte_array_new ();

  /* the phoneme and viseme sets, as this program knows them */
  for (guint v = 0; v < TH_N_VISEMES; v++)
    append_u32 (sec[TH_DB_SEC_VISEMES], add_string (sec[TH_DB_SEC_STRINGS], th_viseme_name (v)));
  for (guint p = 0; p < TH_N_PHONEMES; p++) {
    append_u32 (sec[TH_DB_SEC_PHONEMES], add_string (sec[TH_DB_SEC_STRINGS], th_phoneme_name (p)));
    append_u32 (sec[TH_DB_SEC_PHONEMES], th_phoneme_viseme (p));
  }
  for (guint g = 0; g < TH_DB_N_GEOMETRY; g++)
    append_u32 (sec[TH_DB_SEC_TRACK_NAMES],
                add_string (sec[TH_DB_SEC_STRINGS], th_db_geometry_name (g)));

  for (guint i = 0; i < n_seqs; i++) {
    WSeq *s = g_ptr_array_index (w->seqs, order[i]);
    guint n = s->units->len;
    append_u32 (sec[TH_DB_SEC_SEQUENCES], add_string (sec[TH_DB_SEC_STRINGS], s->name));
    append_u32 (sec[TH_DB_SEC_SEQUENCES], s->held_out ? TH_DB_SEQ_HELD_OUT : 0);
    append_u32 (sec[TH_DB_SEC_SEQUENCES],
                MAX (s->n_frames, n ? g_array_index (s->units, WUnit, n - 1).frame + 1 : 0));
    append_u32 (sec[TH_DB_SEC_SEQUENCES], (guint32) unit_index);
    append_u32 (sec[TH_DB_SEC_SEQUENCES], n);
    append_u32 (sec[TH_DB_SEC_SEQUENCES], 0);
    for (guint j = 0; j < n; j++) {
      const WUnit *unit = &g_array_index (s->units, WUnit, j);
      guint8 rest[4] = { unit->phoneme, (guint8) th_phoneme_viseme (unit->phoneme), 0, 0 };
      append_u32 (sec[TH_DB_SEC_UNITS], i);
      append_u32 (sec[TH_DB_SEC_UNITS], unit->frame);
      g_byte_array_append (sec[TH_DB_SEC_UNITS], rest, 4);
      append_u64 (sec[TH_DB_SEC_IMAGE_INDEX], image_offset + unit->blob_offset);
      append_u32 (sec[TH_DB_SEC_IMAGE_INDEX], unit->blob_size);
      append_u32 (sec[TH_DB_SEC_IMAGE_INDEX], unit->crc);
      append_f32s (sec[TH_DB_SEC_UNIT_OUTLINE], unit->outline, TH_OUTLINE_N_VALUES);
    }
    append_f32s (sec[TH_DB_SEC_FEATURES], (const float *) s->features->data, s->features->len);
    append_f32s (sec[TH_DB_SEC_TRACKS], (const float *) s->geometry->data, s->geometry->len);
    sec_crc[TH_DB_SEC_IMAGE_DATA] = th_db_crc32 (sec_crc[TH_DB_SEC_IMAGE_DATA], s->blobs->data, s->blobs->len);
    image_offset += s->blobs->len;
    unit_index += n;
  }
  sec_size[TH_DB_SEC_IMAGE_DATA] = image_offset;

  image_offset = 0;
  for (guint i = 0; i < w->background->len; i++) {
    const WBackground *bg = &g_array_index (w->background, WBackground, i);
    gsize size;
    const guint8 *data = g_bytes_get_data (bg->blob, &size);
    append_u64 (sec[TH_DB_SEC_BG_INDEX], image_offset);
    append_u32 (sec[TH_DB_SEC_BG_INDEX], (guint32) size);
    append_u32 (sec[TH_DB_SEC_BG_INDEX], bg->crc);
    append_f32s (sec[TH_DB_SEC_BG_INDEX], bg->placement, 6);
    append_f32s (sec[TH_DB_SEC_BG_OUTLINE], bg->outline, TH_OUTLINE_N_VALUES);
    sec_crc[TH_DB_SEC_BG_DATA] = th_db_crc32 (sec_crc[TH_DB_SEC_BG_DATA], data, size);
    image_offset += size;
  }
  sec_size[TH_DB_SEC_BG_DATA] = image_offset;

  append_f32s (sec[TH_DB_SEC_FEATURE_WEIGHTS], k, w->n_groups);
  g_byte_array_append (sec[TH_DB_SEC_COST_PARAMS], cost, sizeof cost);
  g_byte_array_append (sec[TH_DB_SEC_TRAJECTORY], traj, sizeof traj);

  /* layout: header, table, sections in type order, 8-aligned */
  pos = TH_DB_HEADER_SIZE + sizeof table;
  for (guint t = 1; t < N; t++) {
    guint8 *e = table + (t - 1) * TH_DB_SECTION_ENTRY_SIZE;
    if (t != TH_DB_SEC_IMAGE_DATA && t != TH_DB_SEC_BG_DATA) {
      sec_size[t] = sec[t]->len;
      sec_crc[t] = th_db_crc32 (0, sec[t]->data, sec[t]->len);
    }
    pos = (pos + TH_DB_ALIGN - 1) / TH_DB_ALIGN * TH_DB_ALIGN;
    sec_offset[t] = pos;
    pos += sec_size[t];
    th_db_put_u32 (e + TH_DB_S_TYPE, t);
    th_db_put_u64 (e + TH_DB_S_OFFSET, sec_offset[t]);
    th_db_put_u64 (e + TH_DB_S_SIZE, sec_size[t]);
    th_db_put_u32 (e + TH_DB_S_CRC, sec_crc[t]);
  }

  memcpy (header + TH_DB_H_MAGIC, TH_DB_MAGIC, 4);
  th_db_put_u32 (header + TH_DB_H_VERSION, TH_DB_VERSION);
  th_db_put_u32 (header + TH_DB_H_HEADER_SIZE, TH_DB_HEADER_SIZE);
  th_db_put_u64 (header + TH_DB_H_FILE_SIZE, pos);
  th_db_put_u32 (header + TH_DB_H_N_UNITS, (guint32) unit_index);
  th_db_put_u32 (header + TH_DB_H_N_SEQUENCES, n_seqs);
  th_db_put_u32 (header + TH_DB_H_N_BACKGROUND, w->background->len);
  th_db_put_u32 (header + TH_DB_H_N_PHONEMES, TH_N_PHONEMES);
  th_db_put_u32 (header + TH_DB_H_N_VISEMES, TH_N_VISEMES);
  th_db_put_u32 (header + TH_DB_H_DIM, w->dim);
  th_db_put_u32 (header + TH_DB_H_N_GROUPS, w->n_groups);
  for (guint g = 0; g < w->n_groups; g++)
    th_db_put_u32 (header + TH_DB_H_GROUP_SIZES + 4 * g, w->group_sizes[g]);
  th_db_put_u32 (header + TH_DB_H_FPS_N, w->fps_n);
  th_db_put_u32 (header + TH_DB_H_FPS_D, w->fps_d);
  th_db_put_u32 (header + TH_DB_H_MOUTH_WIDTH, w->mouth_w);
  th_db_put_u32 (header + TH_DB_H_MOUTH_HEIGHT, w->mouth_h);
  th_db_put_u32 (header + TH_DB_H_MOUTH_FORMAT, TH_DB_PIXEL_RGB24);
  if (w->background->len > 0) {
    th_db_put_u32 (header + TH_DB_H_BG_WIDTH, w->bg_w);
    th_db_put_u32 (header + TH_DB_H_BG_HEIGHT, w->bg_h);
    th_db_put_u32 (header + TH_DB_H_BG_FORMAT, TH_DB_PIXEL_RGB24);
  }
  th_db_put_u32 (header + TH_DB_H_N_TRACKS, TH_DB_N_GEOMETRY);
  th_db_put_u32 (header + TH_DB_H_N_SECTIONS, N - 1);
  th_db_put_u32 (header + TH_DB_H_TABLE_CRC, th_db_crc32 (0, table, sizeof table));
  th_db_put_u32 (header + TH_DB_H_HEADER_CRC, th_db_crc32 (0, header, TH_DB_H_HEADER_CRC));

  out = path ? th_db_out_open (path, error) : th_db_out_new_memory ();
  if (out != NULL) {
    guint64 at = TH_DB_HEADER_SIZE + sizeof table;
    th_db_out_write (out, header, sizeof header);
    th_db_out_write (out, table, sizeof table);
    for (guint t = 1; t < N; t++) {
      th_db_out_zeros (out, sec_offset[t] - at);
      if (t == TH_DB_SEC_IMAGE_DATA) {
        for (guint i = 0; i < n_seqs; i++) {
          WSeq *s = g_ptr_array_index (w->seqs, order[i]);
          th_db_out_write (out, s->blobs->data, s->blobs->len);
        }
      } else if (t == TH_DB_SEC_BG_DATA) {
        for (guint i = 0; i < w->background->len; i++) {
          gsize size;
          const guint8 *data = g_bytes_get_data (g_array_index (w->background, WBackground, i).blob, &size);
          th_db_out_write (out, data, size);
        }
      } else {
        th_db_out_write (out, sec[t]->data, sec[t]->len);
      }
      at = sec_offset[t] + sec_size[t];
    }
    if (path) {
      ok = th_db_out_commit (out, error);
    } else {
      *bytes = th_db_out_steal_bytes (out);
      ok = TRUE;
    }
  }
  for (guint t = 1; t < N; t++)
    g_byte_array_unref (sec[t]);
  return ok;
}

gboolean
th_db_writer_write (ThDbWriter *w, const char *path, GError **error)
{
  g_return_val_if_fail (w != NULL && path != NULL, FALSE);
  g_return_val_if_fail (error == NULL || *error == NULL, FALSE);

  return write_database (w, path, NULL, error);
}

GBytes *
th_db_writer_to_bytes (ThDbWriter *w, GError **error)
{
  GBytes *bytes = NULL;

  g_return_val_if_fail (w != NULL, NULL);
  g_return_val_if_fail (error == NULL || *error == NULL, NULL);

  return write_database (w, NULL, &bytes, error) ? bytes : NULL;
}
