/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-format.h: the byte layout of a speaker database file, version 1.
 *
 * Private to lib/ (and the tests that forge files): docs/database-format.md is
 * the description for everyone else. All integers and floats are little-endian;
 * every field is read through the helpers below, never by casting a struct onto
 * the mapped file, so the reader is correct on any host and at any alignment.
 *
 *   [header 192 bytes][section table: n_sections x 32 bytes][sections, 8-aligned]
 *
 * Every byte of the file is accounted for: the header and the section table carry
 * CRC-32s, every section carries one, and the bytes between sections (alignment
 * padding only, fewer than 8) must be zero.
 */
#pragma once

#include <glib.h>
#include <string.h>

G_BEGIN_DECLS

#define TH_DB_MAGIC "THDB"
#define TH_DB_VERSION 1u

/* --- header --- */
#define TH_DB_HEADER_SIZE 192u
#define TH_DB_H_MAGIC 0          /* "THDB" */
#define TH_DB_H_VERSION 4        /* u32: TH_DB_VERSION */
#define TH_DB_H_HEADER_SIZE 8    /* u32: TH_DB_HEADER_SIZE */
#define TH_DB_H_FLAGS 12         /* u32: 0 (no flags defined in version 1) */
#define TH_DB_H_FILE_SIZE 16     /* u64: size of the whole file */
#define TH_DB_H_N_UNITS 24       /* u32 */
#define TH_DB_H_N_SEQUENCES 28   /* u32 */
#define TH_DB_H_N_BACKGROUND 32  /* u32: background frames */
#define TH_DB_H_N_PHONEMES 36    /* u32: phonemes of the file's phoneme set */
#define TH_DB_H_N_VISEMES 40     /* u32: visemes of the file's viseme set */
#define TH_DB_H_DIM 44           /* u32: feature dimension D */
#define TH_DB_H_N_GROUPS 48      /* u32: feature groups, <= 16 */
#define TH_DB_H_GROUP_SIZES 52   /* u32[16]: dimensions per group, unused ones 0 */
#define TH_DB_H_FPS_N 116        /* u32 */
#define TH_DB_H_FPS_D 120        /* u32 */
#define TH_DB_H_MOUTH_WIDTH 124  /* u32 */
#define TH_DB_H_MOUTH_HEIGHT 128 /* u32 */
#define TH_DB_H_MOUTH_FORMAT 132 /* u32: TH_DB_PIXEL_RGB24 */
#define TH_DB_H_BG_WIDTH 136     /* u32: 0 when there are no background frames */
#define TH_DB_H_BG_HEIGHT 140    /* u32 */
#define TH_DB_H_BG_FORMAT 144    /* u32: TH_DB_PIXEL_RGB24, or 0 without frames */
#define TH_DB_H_N_TRACKS 148     /* u32: named per-unit scalar tracks */
#define TH_DB_H_N_SECTIONS 152   /* u32 */
#define TH_DB_H_TABLE_CRC 156    /* u32: CRC-32 of the section table */
#define TH_DB_H_RESERVED 160     /* 28 zero bytes */
#define TH_DB_H_HEADER_CRC 188   /* u32: CRC-32 of bytes 0..187 */

#define TH_DB_MAX_GROUPS 16u
#define TH_DB_PIXEL_RGB24 1u

/* --- section table --- */
#define TH_DB_SECTION_ENTRY_SIZE 32u
#define TH_DB_S_TYPE 0       /* u32: ThDbSectionType */
#define TH_DB_S_FLAGS 4      /* u32: 0 */
#define TH_DB_S_OFFSET 8     /* u64: from the start of the file, multiple of 8 */
#define TH_DB_S_SIZE 16      /* u64 */
#define TH_DB_S_CRC 24       /* u32: CRC-32 of the section's bytes */
#define TH_DB_S_RESERVED 28  /* u32: 0 */
#define TH_DB_ALIGN 8u
#define TH_DB_MAX_SECTIONS 64u

typedef enum {
  TH_DB_SEC_STRINGS = 1,      /* NUL-terminated UTF-8 strings, referenced by offset */
  TH_DB_SEC_PHONEMES = 2,     /* n_phonemes x { u32 name, u32 viseme } */
  TH_DB_SEC_VISEMES = 3,      /* n_visemes x { u32 name } */
  TH_DB_SEC_SEQUENCES = 4,    /* n_sequences x 24 bytes, see below */
  TH_DB_SEC_UNITS = 5,        /* n_units x 12 bytes, see below */
  TH_DB_SEC_FEATURES = 6,     /* n_units x dim x f32 */
  TH_DB_SEC_TRACK_NAMES = 7,  /* n_tracks x { u32 name } */
  TH_DB_SEC_TRACKS = 8,       /* n_units x n_tracks x f32, unit-major */
  TH_DB_SEC_FEATURE_WEIGHTS = 9, /* n_groups x f32: k_d */
  TH_DB_SEC_COST_PARAMS = 10, /* 104 bytes, see below */
  TH_DB_SEC_IMAGE_INDEX = 11, /* n_units x 16 bytes: { u64 offset, u32 size, u32 crc } */
  TH_DB_SEC_IMAGE_DATA = 12,  /* compressed mouth images (checksum checked lazily) */
  TH_DB_SEC_BG_INDEX = 13,    /* n_background x 40 bytes: index entry + f32 placement[6] */
  TH_DB_SEC_BG_DATA = 14,     /* compressed background frames (checksum checked lazily) */
  TH_DB_SEC_TRAJECTORY = 15,  /* 8 bytes, see below; optional (files written before it lack it) */
  TH_DB_SEC_BG_OUTLINE = 16,  /* n_background x TH_OUTLINE_N_VALUES x f32: the face outline
                               * of each background frame (th-outline.h, NaN: unknown);
                               * optional (files written before it lack it) */
  TH_DB_SEC_UNIT_OUTLINE = 17, /* n_units x TH_OUTLINE_N_VALUES x f32: the face outline of
                                * each unit's frame, the same way; optional */
  TH_DB_N_SECTION_TYPES = 18
} ThDbSectionType;

/* Sections a file may lack: their contents then default (see the section). */
#define TH_DB_SECTION_OPTIONAL(type) ((type) == TH_DB_SEC_TRAJECTORY || (type) == TH_DB_SEC_BG_OUTLINE \
                                      || (type) == TH_DB_SEC_UNIT_OUTLINE)

/* sequence record */
#define TH_DB_SEQ_SIZE 24u
#define TH_DB_SEQ_NAME 0        /* u32 string offset */
#define TH_DB_SEQ_FLAGS 4       /* u32: TH_DB_SEQ_HELD_OUT */
#define TH_DB_SEQ_N_FRAMES 8    /* u32: frames recorded */
#define TH_DB_SEQ_FIRST_UNIT 12 /* u32 */
#define TH_DB_SEQ_N_UNITS 16    /* u32 */
#define TH_DB_SEQ_RESERVED 20   /* u32: 0 */
#define TH_DB_SEQ_HELD_OUT 1u

/* unit record */
#define TH_DB_UNIT_SIZE 12u
#define TH_DB_UNIT_SEQUENCE 0 /* u32 */
#define TH_DB_UNIT_FRAME 4    /* u32 */
#define TH_DB_UNIT_PHONEME 8  /* u8: index into the file's phoneme set */
#define TH_DB_UNIT_VISEME 9   /* u8: index into the file's viseme set */
#define TH_DB_UNIT_RESERVED 10 /* u16: 0 */

#define TH_DB_PHONEME_SIZE 8u
#define TH_DB_NAME_SIZE 4u

/* image / background index entries */
#define TH_DB_INDEX_SIZE 16u
#define TH_DB_BG_INDEX_SIZE 40u
#define TH_DB_IX_OFFSET 0  /* u64: from the start of the data section */
#define TH_DB_IX_SIZE 8    /* u32 */
#define TH_DB_IX_CRC 12    /* u32: CRC-32 of the compressed bytes */
#define TH_DB_IX_PLACEMENT 16 /* f32[6] (background entries only) */

/* cost parameters (ThCostParams) */
#define TH_DB_COST_SIZE 104u
#define TH_DB_COST_FLAGS 0    /* u32: TH_DB_COST_PRESENT */
#define TH_DB_COST_N 4        /* u32 */
#define TH_DB_COST_P 8        /* u32 */
#define TH_DB_COST_N_GROUPS 12 /* u32 */
#define TH_DB_COST_BETA1 16   /* f32 beta1, beta2, wtc, wcc, wccf, wccg */
#define TH_DB_COST_K 40       /* f32[16] */
#define TH_DB_COST_PRESENT 1u

/* the trajectory weight of the trained parameters (ThCostParams.wtraj): absent
 * section = wtraj 0 */
#define TH_DB_TRAJ_SIZE 8u
#define TH_DB_TRAJ_FLAGS 0    /* u32: TH_DB_COST_PRESENT exactly when the cost record has it */
#define TH_DB_TRAJ_WEIGHT 4   /* f32 wtraj, 0 when absent */

/* limits that keep every product well inside 64 bits and every image sane */
#define TH_DB_MAX_DIM 65536u
#define TH_DB_MAX_IMAGE_SIDE 16384u
#define TH_DB_MAX_PHONEMES 256u  /* unit records keep the phoneme in a byte */
#define TH_DB_MAX_VISEMES 256u
#define TH_DB_MAX_TRACKS 1024u

static inline guint32
th_db_get_u32 (const guint8 *p)
{
  guint32 v;
  memcpy (&v, p, 4);
  return GUINT32_FROM_LE (v);
}

static inline guint64
th_db_get_u64 (const guint8 *p)
{
  guint64 v;
  memcpy (&v, p, 8);
  return GUINT64_FROM_LE (v);
}

static inline float
th_db_get_f32 (const guint8 *p)
{
  guint32 v = th_db_get_u32 (p);
  float f;
  memcpy (&f, &v, 4);
  return f;
}

static inline void
th_db_put_u32 (guint8 *p, guint32 v)
{
  v = GUINT32_TO_LE (v);
  memcpy (p, &v, 4);
}

static inline void
th_db_put_u64 (guint8 *p, guint64 v)
{
  v = GUINT64_TO_LE (v);
  memcpy (p, &v, 8);
}

static inline void
th_db_put_f32 (guint8 *p, float f)
{
  guint32 v;
  memcpy (&v, &f, 4);
  th_db_put_u32 (p, v);
}

/* CRC-32 (zlib's, the one of PNG and gzip) of LEN bytes, continuing CRC. */
guint32 th_db_crc32 (guint32 crc, const guint8 *data, gsize len);

G_END_DECLS
