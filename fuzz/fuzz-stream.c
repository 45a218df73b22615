/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* fuzz-stream.c: the element streams' payload readers (lib/th-stream.h) on arbitrary
 * bytes, and what unitselect does with a phoneme record's symbol (the lookup in
 * every alphabet). The first byte picks the record type and the database size. */
#include <string.h>

#include "th-fuzz.h"
#include "th-phoneme.h"
#include "th-stream.h"

int
LLVMFuzzerTestOneInput (const guint8 *data, size_t size)
{
  g_autoptr (GError) error = NULL;

  th_fuzz_init ();
  if (size == 0)
    return 0;
  if (data[0] & 1) {
    ThPhonemeRecord rec;
    if (!th_phoneme_record_read (data + 1, size - 1, &rec, &error))
      return error && error->message[0] ? 0 : (abort (), 0);
    for (guint a = 0; a < TH_N_ALPHABETS; a++) {
      gboolean known;
      ThPhoneme ph = th_phoneme_lookup_fallback (a, rec.symbol, &known);
      if (ph >= TH_N_PHONEMES)
        abort ();
    }
  } else {
    ThMouthUnitRecord rec;
    guint n_units = data[0] >> 1; /* 0 .. 127 */
    if (!th_mouth_unit_record_read (data + 1, size - 1, n_units, &rec, &error))
      return error && error->message[0] ? 0 : (abort (), 0);
    if ((rec.unit != TH_UNIT_REST && rec.unit >= n_units) || rec.phoneme >= TH_N_PHONEMES)
      abort ();
  }
  return 0;
}
