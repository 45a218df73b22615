/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-random.c: random speaker databases with procedurally drawn mouths. */
#include "th-db.h"

#include <math.h>

#include "th-units-random.h"

void
th_db_random_options_init (ThDbRandomOptions *options, guint n_units, guint32 seed)
{
  *options = (ThDbRandomOptions) {
    .n_units = n_units,
    .seed = seed,
    .mouth_width = 64,
    .mouth_height = 48,
    .held_out_every = 10,
    .n_background = 25,
    .background_width = 160,
    .background_height = 120,
  };
}

static guint8
clamp_u8 (float v)
{
  return (guint8) CLAMP (lrintf (v), 0, 255);
}

/* A frontal mouth of articulation A: skin, lips (an ellipse whose height follows
 * the opening), the dark inner mouth, upper teeth, the tongue. VARY (about -1..1)
 * moves the opening and width a little, as a recording varies. */
static void
draw_mouth (const ThArticulation *a, float vary_open, float vary_width, guint w, guint h,
            GRand *rand, guint8 *rgb, float geometry[TH_DB_N_GEOMETRY])
{
  float open = CLAMP (a->opening * (1.f - a->closure) + 0.06f * vary_open, 0.f, 1.f);
  float outer_hw = w * (0.30f + 0.10f * a->spreading - 0.08f * a->rounding + 0.01f * vary_width);
  float inner_hh = open * h * 0.26f;
  float outer_hh = inner_hh + h * 0.12f;
  float inner_hw = outer_hw * (0.85f - 0.25f * a->rounding);
  float teeth_h = inner_hh * 2.f * (0.15f + 0.35f * a->teeth);
  float cx = w / 2.f, cy = h / 2.f;
  guint inner = 0, teeth = 0;

  for (guint y = 0; y < h; y++) {
    for (guint x = 0; x < w; x++) {
      float px = x + 0.5f - cx, py = y + 0.5f - cy;
      float ro = (px / outer_hw) * (px / outer_hw) + (py / outer_hh) * (py / outer_hh);
      float ri = inner_hh > 0.5f
                 ? (px / inner_hw) * (px / inner_hw) + (py / inner_hh) * (py / inner_hh) : 2.f;
      float r = 205.f - 0.25f * y, g = 150.f - 0.2f * y, b = 130.f - 0.2f * y; /* skin */
      guint8 *p = rgb + ((gsize) y * w + x) * 3;
      if (ri <= 1.f) {
        inner++;
        if (py < -inner_hh + teeth_h) {
          teeth++;
          r = 235.f, g = 232.f, b = 220.f;
        } else if (a->tongue > 0.3f && py > inner_hh * 0.2f) {
          r = 175.f, g = 85.f, b = 95.f;
        } else {
          r = 45.f, g = 15.f, b = 20.f;
        }
      } else if (ro <= 1.f) {
        r = 170.f, g = 80.f, b = 85.f; /* lips */
      }
      p[0] = clamp_u8 (r + g_rand_int_range (rand, -2, 3));
      p[1] = clamp_u8 (g + g_rand_int_range (rand, -2, 3));
      p[2] = clamp_u8 (b + g_rand_int_range (rand, -2, 3));
    }
  }
  geometry[TH_DB_GEOMETRY_OPENING] = inner_hh > 0.5f ? 2.f * inner_hh : 0.f;
  geometry[TH_DB_GEOMETRY_WIDTH] = 2.f * outer_hw;
  geometry[TH_DB_GEOMETRY_INNER_AREA] = inner;
  geometry[TH_DB_GEOMETRY_TEETH_AREA] = teeth;
}

ThDbWriter *
th_db_writer_new_random (const ThDbRandomOptions *options)
{
  g_autoptr (ThUnitTable) table = NULL;
  guint groups[TH_MAX_FEATURE_GROUPS], n_groups, mw, mh, dim;
  g_autofree guint8 *rgb = NULL;
  ThDbWriter *w;
  GRand *rand;
  gint64 last_seq = -1;
  guint seq = 0;

  g_return_val_if_fail (options != NULL && options->n_units > 0, NULL);

  table = th_unit_table_new_random (options->n_units, options->seed);
  n_groups = th_unit_table_n_groups (table);
  dim = th_unit_table_dim (table);
  for (guint g = 0; g < n_groups; g++)
    groups[g] = th_unit_table_group_size (table, g);
  mw = options->mouth_width ? options->mouth_width : 64;
  mh = options->mouth_height ? options->mouth_height : 48;
  w = th_db_writer_new (25, 1, mw, mh, n_groups, groups);
  rand = g_rand_new_with_seed (options->seed ^ 0x5eed);
  rgb = g_malloc ((gsize) mw * mh * 3);

  for (guint u = 0; u < th_unit_table_size (table); u++) {
    const ThUnit *unit = th_unit_table_unit (table, u);
    const float *x = th_unit_table_features (table, u);
    float geometry[TH_DB_N_GEOMETRY];
    if (unit->sequence != last_seq) {
      g_autofree char *name = g_strdup_printf ("rnd%04u", unit->sequence);
      gboolean held_out = options->held_out_every > 0
                          && (unit->sequence + 1) % options->held_out_every == 0;
      seq = th_db_writer_add_sequence (w, name, held_out);
      last_seq = unit->sequence;
    }
    draw_mouth (th_phoneme_articulation (unit->phoneme), dim > 16 ? x[16] : 0.f,
                dim > 17 ? x[17] : 0.f, mw, mh, rand, rgb, geometry);
    th_db_writer_add_unit (w, seq, unit->frame, unit->phoneme, x, geometry, rgb, NULL);
  }

  if (options->n_background > 0) {
    guint bw = options->background_width ? options->background_width : 160;
    guint bh = options->background_height ? options->background_height : 120;
    g_autofree guint8 *bg = g_malloc ((gsize) bw * bh * 3);
    float s = bw * 0.3f / mw, cx = bw / 2.f, cy = bh * 0.72f;
    const float placement[6] = { s, 0.f, cx - s * mw / 2.f, 0.f, s, cy - s * mh / 2.f };
    for (guint y = 0; y < bh; y++)
      for (guint x = 0; x < bw; x++) {
        guint8 *p = bg + ((gsize) y * bw + x) * 3;
        gboolean hair = y < bh / 6;
        p[0] = hair ? 60 : (guint8) (200 - 40 * y / bh);
        p[1] = hair ? 40 : (guint8) (150 - 30 * y / bh);
        p[2] = hair ? 30 : (guint8) (128 - 30 * y / bh);
      }
    for (guint i = 0; i < options->n_background; i++)
      th_db_writer_add_background_frame (w, bw, bh, bg, placement, NULL);
  }
  g_rand_free (rand);
  return w;
}

gboolean
th_db_write_random (const char *path, guint n_units, guint32 seed, GError **error)
{
  ThDbRandomOptions options;
  g_autoptr (ThDbWriter) w = NULL;

  g_return_val_if_fail (path != NULL && n_units > 0, FALSE);
  th_db_random_options_init (&options, n_units, seed);
  w = th_db_writer_new_random (&options);
  return th_db_writer_write (w, path, error);
}
