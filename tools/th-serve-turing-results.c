/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-serve-turing-results.c: the Turing test's table as JSON and HTML. */
#include <json-glib/json-glib.h>
#include <math.h>

#include "th-json-number.h"
#include "th-serve-turing-results.h"

static void
add_int (JsonBuilder *b, const char *name, gint64 v)
{
  json_builder_set_member_name (b, name);
  json_builder_add_int_value (b, v);
}

static void
add_class (JsonBuilder *b, const ThTuringClassStats *k)
{
  json_builder_begin_object (b);
  add_int (b, "shown", k->shown);
  add_int (b, "judged_real", k->judged_real);
  add_int (b, "correct", k->correct);
  th_json_add_number (b, "cir", k->cir);
  th_json_add_number (b, "cir_low", k->cir_lo);
  th_json_add_number (b, "cir_high", k->cir_hi);
  add_int (b, "viewers", k->viewers);
  th_json_add_number (b, "mean_correct", k->mean_correct);
  th_json_add_number (b, "sd_correct", k->sd_correct);
  json_builder_end_object (b);
}

static guint
count_truth (const ThTuringManifest *m, ThTuringClass c)
{
  guint n = 0;
  for (guint i = 0; i < m->clips->len; i++)
    n += ((const ThTuringClip *) g_ptr_array_index (m->clips, i))->truth == c;
  return n;
}

char *
th_serve_turing_results_json (const ThTuringStats *s, GPtrArray *answers,
                              const ThTuringManifest *m)
{
  g_autoptr (JsonBuilder) b = json_builder_new ();
  g_autoptr (JsonGenerator) gen = json_generator_new ();
  g_autoptr (JsonNode) root = NULL;
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "clips");
  json_builder_begin_object (b);
  add_int (b, "real", count_truth (m, TH_TURING_REAL));
  add_int (b, "synthetic", count_truth (m, TH_TURING_SYNTHETIC));
  json_builder_end_object (b);
  add_int (b, "answers", s->n_answers);
  json_builder_set_member_name (b, "classes");
  json_builder_begin_object (b);
  json_builder_set_member_name (b, "synthetic");
  add_class (b, &s->cls[TH_TURING_SYNTHETIC]);
  json_builder_set_member_name (b, "real");
  add_class (b, &s->cls[TH_TURING_REAL]);
  json_builder_end_object (b);
  json_builder_set_member_name (b, "viewers");
  json_builder_begin_array (b);
  for (guint i = 0; i < s->viewers->len; i++) {
    const ThTuringViewer *v = g_ptr_array_index (s->viewers, i);
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "session");
    json_builder_add_string_value (b, v->session);
    for (guint c = 0; c < 2; c++) {
      json_builder_set_member_name (b, th_turing_class_name (c));
      json_builder_begin_object (b);
      add_int (b, "shown", v->shown[c]);
      add_int (b, "judged_real", v->judged_real[c]);
      add_int (b, "correct", v->correct[c]);
      json_builder_end_object (b);
    }
    add_int (b, "first_us", v->first_us);
    add_int (b, "last_us", v->last_us);
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_set_member_name (b, "answer_list");
  json_builder_begin_array (b);
  for (guint i = 0; i < answers->len; i++) {
    const ThTuringAnswer *a = g_ptr_array_index (answers, i);
    const ThTuringClip *clip = th_turing_manifest_find (m, a->clip);
    json_builder_begin_object (b);
    json_builder_set_member_name (b, "session");
    json_builder_add_string_value (b, a->session);
    json_builder_set_member_name (b, "clip");
    json_builder_add_string_value (b, a->clip);
    json_builder_set_member_name (b, "sentence");
    if (clip && clip->sentence)
      json_builder_add_string_value (b, clip->sentence);
    else
      json_builder_add_null_value (b);
    json_builder_set_member_name (b, "truth");
    json_builder_add_string_value (b, th_turing_class_name (a->truth));
    json_builder_set_member_name (b, "answer");
    json_builder_add_string_value (b, th_turing_class_name (a->answer));
    add_int (b, "time_us", a->time_us);
    json_builder_end_object (b);
  }
  json_builder_end_array (b);
  json_builder_end_object (b);
  root = json_builder_get_root (b);
  json_generator_set_root (gen, root);
  json_generator_set_pretty (gen, TRUE);
  return json_generator_to_data (gen, NULL);
}

static void
percent (GString *s, double v)
{
  if (isfinite (v))
    g_string_append_printf (s, "%.0f%%", 100 * v);
  else
    g_string_append (s, "–");
}

static void
number (GString *s, double v)
{
  if (isfinite (v))
    g_string_append_printf (s, "%.2f", v);
  else
    g_string_append (s, "–");
}

char *
th_serve_turing_results_html (const ThTuringStats *s, const ThTuringManifest *m,
                              const char *token)
{
  GString *h = g_string_new (NULL);
  g_autofree char *tok = g_uri_escape_string (token, NULL, FALSE);
  g_string_append_printf (h,
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"referrer\" content=\"no-referrer\">\n"
      "<title>Turing test: results</title><link rel=\"stylesheet\" href=\"/turing.css\"></head>\n"
      "<body class=\"results\"><h1>Turing test: results</h1>\n"
      "<p>%u answers from %u viewers; the set has %u real and %u synthetic clips. "
      "CIR: the share of a class identified correctly (50%% for the synthetic class: viewers "
      "cannot tell); the interval is the 95%% Wilson interval; x and s: mean and standard "
      "deviation over viewers of the number each identified correctly. "
      "<a href=\"/turing/results.json?token=%s\">JSON</a></p>\n"
      "<table id=\"classes\"><tr><th>sequences</th><th>shown</th><th>judged real</th>"
      "<th>correct</th><th>CIR</th><th>95%% interval</th><th>x</th><th>s</th></tr>\n",
      s->n_answers, s->viewers->len, count_truth (m, TH_TURING_REAL),
      count_truth (m, TH_TURING_SYNTHETIC), tok);
  for (int c = TH_TURING_SYNTHETIC; c >= TH_TURING_REAL; c--) {
    const ThTuringClassStats *k = &s->cls[c];
    g_string_append_printf (h, "<tr><td>%s</td><td>%u</td><td>%u</td><td>%u</td><td>",
                            th_turing_class_name (c), k->shown, k->judged_real, k->correct);
    percent (h, k->cir);
    g_string_append (h, "</td><td>");
    percent (h, k->cir_lo);
    g_string_append (h, " – ");
    percent (h, k->cir_hi);
    g_string_append (h, "</td><td>");
    number (h, k->mean_correct);
    g_string_append (h, "</td><td>");
    number (h, k->sd_correct);
    g_string_append (h, "</td></tr>\n");
  }
  g_string_append (h, "</table>\n<h2>Per viewer</h2>\n<table id=\"viewers\"><tr><th>viewer</th>"
                      "<th>synthetic shown</th><th>judged real</th><th>real shown</th>"
                      "<th>judged real</th><th>correct</th><th>first answer (UTC)</th></tr>\n");
  for (guint i = 0; i < s->viewers->len; i++) {
    const ThTuringViewer *v = g_ptr_array_index (s->viewers, i);
    g_autoptr (GDateTime) t = g_date_time_new_from_unix_utc (v->first_us / G_USEC_PER_SEC);
    g_autofree char *when = t ? g_date_time_format (t, "%F %T") : g_strdup ("");
    /* the session id is only letters and digits (th_turing_id_valid): no escaping needed,
     * and a prefix names a viewer well enough */
    g_string_append_printf (h, "<tr><td>%.8s</td><td>%u</td><td>%u</td><td>%u</td><td>%u</td>"
                               "<td>%u</td><td>%s</td></tr>\n",
                            v->session, v->shown[TH_TURING_SYNTHETIC],
                            v->judged_real[TH_TURING_SYNTHETIC], v->shown[TH_TURING_REAL],
                            v->judged_real[TH_TURING_REAL],
                            v->correct[TH_TURING_SYNTHETIC] + v->correct[TH_TURING_REAL], when);
  }
  g_string_append (h, "</table>\n</body></html>\n");
  return g_string_free (h, FALSE);
}
