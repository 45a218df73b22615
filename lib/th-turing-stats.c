/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-turing-stats.c: the Turing test's table from its answers (see th-turing-stats.h). */
#include <math.h>

#include "th-classifier.h"
#include "th-turing-stats.h"

static void
viewer_free (ThTuringViewer *v)
{
  g_free (v->session);
  g_free (v);
}

void
th_turing_stats_free (ThTuringStats *stats)
{
  if (!stats)
    return;
  g_ptr_array_unref (stats->viewers);
  g_free (stats);
}

ThTuringStats *
th_turing_stats_compute (ThTuringAnswer *const *answers, guint n)
{
  ThTuringStats *s = g_new0 (ThTuringStats, 1);
  g_autoptr (GHashTable) by_session = g_hash_table_new (g_str_hash, g_str_equal);
  s->viewers = g_ptr_array_new_with_free_func ((GDestroyNotify) viewer_free);
  s->n_answers = n;
  for (guint i = 0; i < n; i++) {
    const ThTuringAnswer *a = answers[i];
    ThTuringViewer *v = g_hash_table_lookup (by_session, a->session);
    guint c = a->truth == TH_TURING_SYNTHETIC;
    if (!v) {
      v = g_new0 (ThTuringViewer, 1);
      v->session = g_strdup (a->session);
      v->first_us = a->time_us;
      g_ptr_array_add (s->viewers, v);
      g_hash_table_insert (by_session, v->session, v);
    }
    v->first_us = MIN (v->first_us, a->time_us);
    v->last_us = MAX (v->last_us, a->time_us);
    v->shown[c]++;
    v->judged_real[c] += a->answer == TH_TURING_REAL;
    v->correct[c] += a->answer == a->truth;
    s->cls[c].shown++;
    s->cls[c].judged_real += a->answer == TH_TURING_REAL;
    s->cls[c].correct += a->answer == a->truth;
  }
  for (guint c = 0; c < 2; c++) {
    ThTuringClassStats *k = &s->cls[c];
    double sum = 0, sum2 = 0;
    k->cir = k->shown ? (double) k->correct / k->shown : NAN;
    th_wilson_interval (k->correct, k->shown, &k->cir_lo, &k->cir_hi);
    for (guint i = 0; i < s->viewers->len; i++) {
      const ThTuringViewer *v = g_ptr_array_index (s->viewers, i);
      if (!v->shown[c])
        continue;
      k->viewers++;
      sum += v->correct[c];
    }
    k->mean_correct = k->viewers ? sum / k->viewers : NAN;
    for (guint i = 0; i < s->viewers->len; i++) {
      const ThTuringViewer *v = g_ptr_array_index (s->viewers, i);
      if (v->shown[c])
        sum2 += (v->correct[c] - k->mean_correct) * (v->correct[c] - k->mean_correct);
    }
    k->sd_correct = k->viewers >= 2 ? sqrt (sum2 / (k->viewers - 1)) : NAN;
  }
  return s;
}
