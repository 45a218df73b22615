/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-stream.c: checked reading of the element streams' payloads. */
#include "th-stream.h"

#include "th-phoneme.h"

#include <string.h>

G_DEFINE_QUARK (th-stream-error-quark, th_stream_error)

gboolean
th_phoneme_record_read (const void *data, gsize size, ThPhonemeRecord *rec, GError **error)
{
  g_return_val_if_fail (data != NULL || size == 0, FALSE);
  g_return_val_if_fail (rec != NULL, FALSE);

  if (size != sizeof *rec) {
    g_set_error (error, TH_STREAM_ERROR, TH_STREAM_ERROR_MALFORMED,
                 "A phoneme record is %" G_GSIZE_FORMAT " bytes, this one %" G_GSIZE_FORMAT,
                 sizeof *rec, size);
    return FALSE;
  }
  memcpy (rec, data, sizeof *rec);
  if (memchr (rec->symbol, '\0', sizeof rec->symbol) == NULL) {
    g_set_error (error, TH_STREAM_ERROR, TH_STREAM_ERROR_MALFORMED,
                 "Phoneme symbol not NUL-terminated within its %d bytes",
                 TH_PHONEME_SYMBOL_MAX + 1);
    return FALSE;
  }
  if (!g_utf8_validate (rec->symbol, -1, NULL)) {
    g_set_error_literal (error, TH_STREAM_ERROR, TH_STREAM_ERROR_MALFORMED,
                         "Phoneme symbol is not UTF-8");
    return FALSE;
  }
  return TRUE;
}

gboolean
th_mouth_unit_record_read (const void *data, gsize size, guint n_units, ThMouthUnitRecord *rec,
                           GError **error)
{
  g_return_val_if_fail (data != NULL || size == 0, FALSE);
  g_return_val_if_fail (rec != NULL, FALSE);

  if (size != sizeof *rec) {
    g_set_error (error, TH_STREAM_ERROR, TH_STREAM_ERROR_MALFORMED,
                 "A mouth-unit record is %" G_GSIZE_FORMAT " bytes, this one %" G_GSIZE_FORMAT,
                 sizeof *rec, size);
    return FALSE;
  }
  memcpy (rec, data, sizeof *rec);
  if (rec->unit != TH_UNIT_REST && rec->unit >= n_units) {
    g_set_error (error, TH_STREAM_ERROR, TH_STREAM_ERROR_MALFORMED,
                 "Unit %u is not in the speaker database (%u units): unitselect and "
                 "mouthcompositor need the same database", rec->unit, n_units);
    return FALSE;
  }
  if (rec->phoneme >= TH_N_PHONEMES) {
    g_set_error (error, TH_STREAM_ERROR, TH_STREAM_ERROR_MALFORMED,
                 "Phoneme %u is not in the phoneme set (%d phonemes)", rec->phoneme,
                 TH_N_PHONEMES);
    return FALSE;
  }
  return TRUE;
}
