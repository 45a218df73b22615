/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-db-image.h: the lossless image coding of speaker databases (private to lib/).
 *
 * An RGB24 image of W x H pixels (rows of 3 W bytes, no padding) is stored as one
 * zlib stream (RFC 1950, deflate) of H filtered rows, each a filter byte and 3 W
 * bytes, exactly as PNG filters them (filter types 0-4: none, sub, up, average,
 * Paeth, with 3 bytes per pixel); the encoder picks per row the filter with the
 * smallest sum of absolute differences, as libpng does.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

/* The compressed image; LEVEL is zlib's 0-9 (or -1 for its default). */
GBytes *th_db_image_compress (const guint8 *rgb, guint width, guint height, int level);

/* Decodes SIZE bytes of DATA into RGB_OUT (3 W H bytes). Anything but exactly one
 * complete stream of the right length with valid filter bytes is an error
 * (TH_DB_ERROR_CORRUPT); RGB_OUT may then hold garbage. Thread-safe. */
gboolean th_db_image_decode (const guint8 *data, gsize size, guint width, guint height,
                             guint8 *rgb_out, GError **error);

G_END_DECLS
