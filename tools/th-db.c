/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db: looking inside a speaker database.
 *
 *   th-db info DB                  counts, sizes, weights, per-viseme units
 *   th-db verify DB                the complete check, every image decoded
 *   th-db export DB UNIT OUT.png   one unit's normalized mouth image
 *   th-db contact-sheet DB OUT.png sample mouths per viseme, one row each
 *   th-db bench DB                 open and unit-table times, image decode rate
 *   th-db make-random OUT --units N   a random database (tests, demos)
 */
#include <locale.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "th-db.h"
#include "th-atomic-file.h"
#include "th-db-png.h"

#define USAGE                                                                          \
  "Usage: th-db COMMAND ARGS...\n"                                                     \
  "Look inside a speaker database (docs/database-format.md).\n"                        \
  "\n"                                                                                 \
  "  info DB                     units, sequences, held-out, per-viseme counts, feature\n" \
  "                              groups and k_d, stored weights, sizes, bytes per unit\n" \
  "  verify DB                   check everything, decoding every image (exit 0 or 1)\n" \
  "  export DB UNIT OUT.png      one unit's normalized mouth image as PNG\n"          \
  "  contact-sheet DB OUT.png [--columns N]\n"                                         \
  "                              sample mouths per viseme, a labelled row each\n"      \
  "                              (a legend on stdout); also “info DB --contact-sheet\n" \
  "                              OUT.png” or “DB --contact-sheet OUT.png”\n"           \
  "  bench DB [--repeat N]       open time, unit-table build time, decode rate\n"      \
  "  make-random OUT [--units N] [--seed S] [--mouth WxH] [--held-out-every K]\n"      \
  "                  [--background N]\n"                                              \
  "                              a random database (default 2000 units, 64x48)\n"      \
  "  --help                      this text\n"                                          \
  "\n"                                                                                 \
  "Exit status: 0 success, 1 a database or file error, 2 bad usage.\n"

static int
usage_error (const char *fmt, ...) G_GNUC_PRINTF (1, 2);

static int
usage_error (const char *fmt, ...)
{
  va_list ap;
  va_start (ap, fmt);
  fputs ("th-db: ", stderr);
  vfprintf (stderr, fmt, ap);
  fputs ("\nTry “th-db --help”.\n", stderr);
  va_end (ap);
  return 2;
}

static int
fail (const GError *error)
{
  fprintf (stderr, "th-db: %s\n", error->message);
  return 1;
}

static ThDb *
open_db (const char *path, GError **error)
{
  return th_db_open (path, error);
}

static int
cmd_info (const char *path)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = open_db (path, &error);
  guint fps_n, fps_d, mw, mh, bw, bh, held_seqs = 0;
  guint n = 0, sel = 0, per_vis[TH_N_VISEMES][2] = { { 0 } };
  guint64 image_bytes = 0;
  float k[TH_MAX_FEATURE_GROUPS];
  ThCostParams p;

  if (db == NULL)
    return fail (error);
  n = th_db_n_units (db);
  sel = th_db_n_selectable_units (db);
  th_db_fps (db, &fps_n, &fps_d);
  th_db_mouth_size (db, &mw, &mh);
  th_db_background_size (db, &bw, &bh);
  for (guint s = 0; s < th_db_n_sequences (db); s++)
    held_seqs += th_db_sequence_held_out (db, s);
  for (guint u = 0; u < n; u++) {
    ThDbUnit unit;
    th_db_get_unit (db, u, &unit);
    per_vis[unit.viseme][u >= sel]++;
    image_bytes += th_db_mouth_image_size (db, u);
  }

  printf ("%s: speaker database, format version %u\n", path, th_db_version (db));
  printf ("  file size        %" G_GUINT64_FORMAT " bytes (%.1f MiB), %.0f bytes per unit\n",
          th_db_file_size (db), th_db_file_size (db) / 1048576.0, (double) th_db_file_size (db) / n);
  printf ("  frame rate       %u/%u fps\n", fps_n, fps_d);
  printf ("  units            %u: %u selectable, %u in held-out sequences\n", n, sel, n - sel);
  printf ("  sequences        %u, %u held out\n", th_db_n_sequences (db), held_seqs);
  printf ("  mouth images     %ux%u RGB24, %.0f bytes per unit compressed (%u raw, %.1fx)\n",
          mw, mh, (double) image_bytes / n, mw * mh * 3, (double) mw * mh * 3 * n / image_bytes);
  if (th_db_n_background_frames (db) > 0) {
    guint n_outlined = 0, n_chin = 0, n_bg = th_db_n_background_frames (db);
    ThOutline outline;
    for (guint i = 0; i < n_bg; i++) {
      n_outlined += th_db_background_outline (db, i, &outline);
      n_chin += th_outline_has_chin (&outline);
    }
    printf ("  background       %u frames of %ux%u, the face outline known on %u, the chin on %u\n",
            n_bg, bw, bh, n_outlined, n_chin);
    if (n_outlined > 0 && th_db_background_outline (db, 0, &outline)) {
      printf ("  outline, frame 0 (mouth image columns, left .. right, per row):");
      for (guint row = 0; row < TH_OUTLINE_ROWS; row++)
        printf (" %.0f..%.0f", outline.left[row], outline.right[row]);
      if (th_outline_has_chin (&outline))
        printf (", chin at %.1f, %.1f", outline.chin_u, outline.chin_v);
      printf ("\n");
    }
  }
  else
    printf ("  background       none\n");
  {
    guint n_outlined = 0, n_chin = 0;
    ThOutline outline;
    for (guint u = 0; u < th_db_n_units (db); u++) {
      n_outlined += th_db_unit_outline (db, u, &outline);
      n_chin += th_outline_has_chin (&outline);
    }
    printf ("  unit outlines    the face outline known on %u of %u units, the chin on %u\n",
            n_outlined, th_db_n_units (db), n_chin);
  }
  printf ("  features         %u dimensions in %u groups (", th_db_dim (db), th_db_n_groups (db));
  for (guint g = 0; g < th_db_n_groups (db); g++)
    printf ("%s%u", g ? ", " : "", th_db_group_size (db, g));
  printf (")\n  weights k_d      ");
  th_db_feature_weights (db, k);
  for (guint g = 0; g < th_db_n_groups (db); g++)
    printf ("%s%.4g", g ? " " : "", k[g]);
  printf ("\n  tracks           ");
  for (guint t = 0; t < th_db_n_tracks (db); t++)
    printf ("%s%s", t ? ", " : "", th_db_track_name (db, t));
  printf ("\n  unit selection   ");
  if (th_db_get_weights (db, &p)) {
    printf ("trained: n=%u beta1=%g beta2=%g p=%u wtc=%g wcc=%g wccf=%g wccg=%g wtraj=%g", p.n,
            p.beta1, p.beta2, p.p, p.wtc, p.wcc, p.wccf, p.wccg, p.wtraj);
    if (p.n_groups > 0) {
      printf (" k=");
      for (guint g = 0; g < p.n_groups; g++)
        printf ("%s%.4g", g ? "," : "", p.k[g]);
    }
    printf ("\n");
  } else {
    printf ("no trained weights stored (defaults apply)\n");
  }
  printf ("  phoneme set      %u phonemes\n", th_db_n_file_phonemes (db));
  printf ("  units per viseme (selectable, held out):\n");
  for (guint v = 0; v < TH_N_VISEMES; v++)
    printf ("    %-6s %7u %7u\n", th_viseme_name (v), per_vis[v][0], per_vis[v][1]);
  return 0;
}

static int
cmd_verify (const char *path)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = open_db (path, &error);
  g_autoptr (ThUnitTable) table = NULL;

  if (db == NULL || !th_db_verify (db, &error)) {
    fprintf (stderr, "th-db: %s: FAILED: %s\n", path, error->message);
    return 1;
  }
  table = th_db_unit_table (db);
  printf ("%s: OK (%u units, %u mouth images and %u background frames decoded, all checksums match)\n",
          path, th_db_n_units (db), th_db_n_units (db), th_db_n_background_frames (db));
  return 0;
}

static int
cmd_export (const char *path, const char *unit_str, const char *out)
{
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = open_db (path, &error);
  g_autofree guint8 *rgb = NULL;
  guint64 u;
  guint w, h;

  if (db == NULL)
    return fail (error);
  if (!g_ascii_string_to_unsigned (unit_str, 10, 0, th_db_n_units (db) - 1, &u, NULL))
    return usage_error ("unit “%s” is not a number in 0 .. %u", unit_str, th_db_n_units (db) - 1);
  th_db_mouth_size (db, &w, &h);
  rgb = g_malloc ((gsize) w * h * 3);
  if (!th_db_mouth_image (db, (guint) u, rgb, &error) || !th_db_png_write (out, rgb, w, h, &error))
    return fail (error);
  return 0;
}

static int
cmd_contact_sheet (const char *path, const char *out, guint columns)
{
  static const guint8 white[3] = { 235, 235, 235 };
  const guint scale = 2, gap = 2;
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDb) db = open_db (path, &error);
  g_autoptr (ThUnitTable) table = NULL;
  g_autofree guint8 *sheet = NULL, *mouth = NULL;
  guint w, h, label_w = 0, rows = 0, sw, sh, row = 0;

  if (db == NULL)
    return fail (error);
  table = th_db_unit_table (db);
  th_db_mouth_size (db, &w, &h);
  for (guint v = 0; v < TH_N_VISEMES; v++) {
    guint n;
    th_unit_table_viseme_units (table, v, &n);
    if (n > 0) {
      rows++;
      label_w = MAX (label_w, th_db_text_width (th_viseme_name (v), scale));
    }
  }
  label_w += 2 * gap + 2;
  sw = label_w + columns * (w + gap) + gap;
  sh = rows * (MAX (h, 5 * scale) + gap) + gap;
  sheet = g_malloc0 ((gsize) sw * sh * 3);
  mouth = g_malloc ((gsize) w * h * 3);
  for (gsize i = 0; i < (gsize) sw * sh * 3; i++)
    sheet[i] = 40;

  printf ("%s: %u rows of up to %u mouths (%ux%u), selectable units evenly spread\n", out, rows,
          columns, w, h);
  for (guint v = 0; v < TH_N_VISEMES; v++) {
    guint n;
    const guint32 *units = th_unit_table_viseme_units (table, v, &n);
    guint y0 = gap + row * (MAX (h, 5 * scale) + gap);
    if (n == 0)
      continue;
    th_db_draw_text (sheet, sw, sh, gap, y0 + (h > 5 * scale ? (h - 5 * scale) / 2 : 0), scale,
                     th_viseme_name (v), white);
    printf ("  row %2u  %-6s %6u units:", row, th_viseme_name (v), n);
    for (guint c = 0; c < MIN (columns, n); c++) {
      guint u = units[(guint64) c * n / MIN (columns, n)];
      guint x0 = label_w + c * (w + gap);
      if (!th_db_mouth_image (db, u, mouth, &error))
        return fail (error);
      for (guint y = 0; y < h; y++)
        memcpy (sheet + ((gsize) (y0 + y) * sw + x0) * 3, mouth + (gsize) y * w * 3, (gsize) w * 3);
      printf (" %u", u);
    }
    printf ("\n");
    row++;
  }
  if (!th_db_png_write (out, sheet, sw, sh, &error))
    return fail (error);
  return 0;
}

static int
compare_double (const void *a, const void *b)
{
  double x = *(const double *) a, y = *(const double *) b;
  return x < y ? -1 : x > y;
}

static int
cmd_bench (const char *path, guint repeat)
{
  g_autoptr (GError) error = NULL;
  g_autofree double *open_ms = g_new (double, repeat), *table_ms = g_new (double, repeat);
  g_autofree guint8 *mouth = NULL;
  g_autoptr (ThDb) db = NULL;
  guint w, h, n_decode;
  gint64 t0;
  double first_open = 0, decode_s;

  for (guint r = 0; r < repeat; r++) {
    g_autoptr (ThDb) d = NULL;
    g_autoptr (ThUnitTable) t = NULL;
    gint64 a = g_get_monotonic_time (), b, c;
    d = open_db (path, &error);
    if (d == NULL)
      return fail (error);
    b = g_get_monotonic_time ();
    t = th_db_unit_table (d);
    c = g_get_monotonic_time ();
    open_ms[r] = (b - a) / 1000.0;
    table_ms[r] = (c - b) / 1000.0;
    if (r == 0)
      first_open = open_ms[0] + table_ms[0];
  }
  db = open_db (path, &error);
  th_db_mouth_size (db, &w, &h);
  mouth = g_malloc ((gsize) w * h * 3);
  n_decode = MIN (th_db_n_units (db), 20000);
  t0 = g_get_monotonic_time ();
  for (guint u = 0; u < n_decode; u++)
    if (!th_db_mouth_image (db, u * (th_db_n_units (db) / n_decode), mouth, &error))
      return fail (error);
  decode_s = (g_get_monotonic_time () - t0) / 1e6;
  qsort (open_ms, repeat, sizeof (double), compare_double);
  qsort (table_ms, repeat, sizeof (double), compare_double);

  printf ("%s: %u units, %" G_GUINT64_FORMAT " bytes (%.0f bytes per unit)\n", path,
          th_db_n_units (db), th_db_file_size (db), (double) th_db_file_size (db) / th_db_n_units (db));
  printf ("  open (map + validate)   median %.2f ms, min %.2f ms (%u runs)\n", open_ms[repeat / 2],
          open_ms[0], repeat);
  printf ("  unit table build        median %.2f ms, min %.2f ms\n", table_ms[repeat / 2], table_ms[0]);
  printf ("  open + unit table       median %.2f ms (first run %.2f ms)\n",
          open_ms[repeat / 2] + table_ms[repeat / 2], first_open);
  printf ("  mouth image decode      %.0f images/s (%ux%u, %u images, one thread)\n",
          n_decode / decode_s, w, h, n_decode);
  return 0;
}

static gboolean
parse_size (const char *s, guint *w, guint *h)
{
  g_auto (GStrv) parts = g_strsplit (s, "x", 2);
  guint64 a, b;
  if (g_strv_length (parts) != 2 || !g_ascii_string_to_unsigned (parts[0], 10, 1, 4096, &a, NULL)
      || !g_ascii_string_to_unsigned (parts[1], 10, 1, 4096, &b, NULL))
    return FALSE;
  *w = (guint) a;
  *h = (guint) b;
  return TRUE;
}

static int
cmd_make_random (int argc, char **argv)
{
  gint units = 2000, seed = 1, held_out_every = 10, background = 25;
  g_autofree char *mouth = NULL;
  GOptionEntry entries[] = {
    { "units", 0, 0, G_OPTION_ARG_INT, &units, "Units (default 2000)", "N" },
    { "seed", 0, 0, G_OPTION_ARG_INT, &seed, "Random seed (default 1)", "S" },
    { "mouth", 0, 0, G_OPTION_ARG_STRING, &mouth, "Mouth image size (default 64x48)", "WxH" },
    { "held-out-every", 0, 0, G_OPTION_ARG_INT, &held_out_every,
      "Hold out every Kth sequence (default 10, 0 none)", "K" },
    { "background", 0, 0, G_OPTION_ARG_INT, &background, "Background frames (default 25)", "N" },
    { NULL },
  };
  g_autoptr (GOptionContext) ctx = g_option_context_new ("OUT.thdb - a random speaker database");
  g_autoptr (GError) error = NULL;
  g_autoptr (ThDbWriter) w = NULL;
  ThDbRandomOptions options;
  gint64 t0;

  g_option_context_add_main_entries (ctx, entries, NULL);
  if (!g_option_context_parse (ctx, &argc, &argv, &error))
    return usage_error ("%s", error->message);
  if (argc != 2)
    return usage_error ("make-random needs one output file");
  if (units < 1 || units > 10000000 || seed < 0 || held_out_every < 0 || held_out_every == 1
      || background < 0 || background > 100000)
    return usage_error ("--units must be 1..10^7, --seed >= 0, --held-out-every 0 or >= 2, "
                        "--background 0..100000");
  th_db_random_options_init (&options, units, seed);
  options.held_out_every = held_out_every;
  options.n_background = background;
  if (mouth && !parse_size (mouth, &options.mouth_width, &options.mouth_height))
    return usage_error ("--mouth “%s” is not WxH (1-4096 each)", mouth);
  t0 = g_get_monotonic_time ();
  w = th_db_writer_new_random (&options);
  if (!th_db_writer_write (w, argv[1], &error))
    return fail (error);
  printf ("%s: %d random units written in %.2f s\n", argv[1], units,
          (g_get_monotonic_time () - t0) / 1e6);
  return 0;
}

/* "--columns N" / "--repeat N" after the positional arguments. */
static gboolean
take_uint_option (int *argc, char **argv, const char *name, guint *value, guint max)
{
  for (int i = 2; i < *argc; i++) {
    guint64 v;
    if (strcmp (argv[i], name) != 0)
      continue;
    if (i + 1 >= *argc || !g_ascii_string_to_unsigned (argv[i + 1], 10, 1, max, &v, NULL))
      return FALSE;
    *value = (guint) v;
    memmove (argv + i, argv + i + 2, (*argc - i - 2) * sizeof (char *));
    *argc -= 2;
    return TRUE;
  }
  return TRUE;
}

/* "--contact-sheet OUT" anywhere: removed from ARGV, OUT returned. */
static const char *
take_contact_sheet (int *argc, char **argv, gboolean *bad)
{
  for (int i = 1; i < *argc; i++) {
    const char *out;
    if (strcmp (argv[i], "--contact-sheet") != 0)
      continue;
    if (i + 1 >= *argc) {
      *bad = TRUE;
      return NULL;
    }
    out = argv[i + 1];
    memmove (argv + i, argv + i + 2, (*argc - i - 2) * sizeof (char *));
    *argc -= 2;
    return out;
  }
  return NULL;
}

int
main (int argc, char **argv)
{
  const char *cmd, *sheet;
  guint columns = 8, repeat = 20;
  gboolean bad = FALSE;

  setlocale (LC_ALL, "");
  /* an interrupted make-random, export or contact-sheet leaves no partial file */
  th_atomic_file_cleanup_on_signals ();
  if (argc < 2)
    return usage_error ("no command given");
  cmd = argv[1];
  if (strcmp (cmd, "--help") == 0 || strcmp (cmd, "-h") == 0 || strcmp (cmd, "help") == 0) {
    fputs (USAGE, stdout);
    return 0;
  }
  if (strcmp (cmd, "make-random") == 0)
    return cmd_make_random (argc - 1, argv + 1);
  sheet = take_contact_sheet (&argc, argv, &bad);
  if (bad || argc < 2)
    return usage_error ("--contact-sheet needs an output file and a database");
  cmd = argv[1];
  if (!take_uint_option (&argc, argv, "--columns", &columns, 64))
    return usage_error ("--columns needs a number 1..64");
  if (!take_uint_option (&argc, argv, "--repeat", &repeat, 10000))
    return usage_error ("--repeat needs a number 1..10000");
  for (int i = 2; i < argc; i++)
    if (argv[i][0] == '-' && argv[i][1] != '\0')
      return usage_error ("unknown option “%s” for %s", argv[i], cmd);

  if (sheet != NULL && argc == 2)
    return cmd_contact_sheet (argv[1], sheet, columns);
  if (sheet != NULL && strcmp (cmd, "info") == 0 && argc == 3) {
    int rc = cmd_info (argv[2]);
    return rc != 0 ? rc : cmd_contact_sheet (argv[2], sheet, columns);
  }
  if (sheet != NULL)
    return usage_error ("--contact-sheet goes with “info DB” or a database alone");
  if (strcmp (cmd, "info") == 0 && argc == 3)
    return cmd_info (argv[2]);
  if (strcmp (cmd, "verify") == 0 && argc == 3)
    return cmd_verify (argv[2]);
  if (strcmp (cmd, "export") == 0 && argc == 5)
    return cmd_export (argv[2], argv[3], argv[4]);
  if (strcmp (cmd, "contact-sheet") == 0 && argc == 4)
    return cmd_contact_sheet (argv[2], argv[3], columns);
  if (strcmp (cmd, "bench") == 0 && argc == 3)
    return cmd_bench (argv[2], repeat);
  if (strcmp (cmd, "info") == 0 || strcmp (cmd, "verify") == 0 || strcmp (cmd, "export") == 0
      || strcmp (cmd, "contact-sheet") == 0 || strcmp (cmd, "bench") == 0)
    return usage_error ("wrong number of arguments for %s", cmd);
  return usage_error ("unknown command “%s”", cmd);
}
