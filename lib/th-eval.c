/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-eval.c: FIDM on held-out sentences (paper section 3). */
#include "th-eval.h"
#include "th-metrics.h"
#include "th-trajectory.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

G_DEFINE_QUARK (th-eval-error-quark, th_eval_error)

#define MAX_WEIGHT 1e6

typedef struct {
  char *name;
  guint sequence;
  guint n_frames;
  guint8 *targets;     /* [n_frames] */
  float *real;         /* [n_frames * TH_EVAL_N_PARAMS] */
  float *real_opening; /* [n_frames] */
  /* precomputed for the base n and beta1 */
  ThCandidate *top;    /* [n_frames * k_eff] the K best by TC (or the whole viseme) */
  guint *n_top;        /* [n_frames] */
  guint8 *pruned;      /* [n_frames] continuations are added (the viseme has more than K) */
  guint8 *vis;         /* [n_frames] the viseme the candidates come from */
  guint8 *closure;     /* [n_frames] the target is /p b m/ */
  guint n_closure;
  float *predicted_opening; /* [n_frames] the predictor's, NULL without one */
  double predicted_corr, jerk_real, jump_rate_real;
} Sentence;

struct _ThEvaluator {
  ThDb *db;
  ThUnitTable *table;
  ThCostParams base;   /* resolved, default weights */
  guint k;
  guint capacity;      /* most candidates per column */
  guint stride;        /* room per frame in Sentence.top */
  float v[TH_CONTEXT_LEN];
  float *unit_params;  /* [selectable units * TH_EVAL_N_PARAMS] */
  guint n_texture;
  double closed_lo, closed_hi, closed_threshold;
  double jump_threshold;  /* the 95th percentile of |d opening| of the real sentences */
  GPtrArray *sentences;
};

static const char *const set_names[] = { "held-out", "training", "validation" };

const char *
th_eval_set_name (ThEvalSet set)
{
  return (guint) set < G_N_ELEMENTS (set_names) ? set_names[set] : "?";
}

int
th_eval_set_from_name (const char *name)
{
  for (guint i = 0; name && i < G_N_ELEMENTS (set_names); i++)
    if (strcmp (name, set_names[i]) == 0)
      return i;
  return -1;
}

void
th_eval_options_init (ThEvalOptions *options)
{
  memset (options, 0, sizeof *options);
  options->set = TH_EVAL_SET_HELD_OUT;
  options->validation_every = TH_EVAL_DEFAULT_VALIDATION_EVERY;
  options->k = TH_EVAL_DEFAULT_K;
}

static void
sentence_free (gpointer data)
{
  Sentence *s = data;
  g_free (s->name);
  g_free (s->targets);
  g_free (s->real);
  g_free (s->real_opening);
  g_free (s->top);
  g_free (s->n_top);
  g_free (s->pruned);
  g_free (s->vis);
  g_free (s->closure);
  g_free (s->predicted_opening);
  g_free (s);
}

void
th_evaluator_free (ThEvaluator *ev)
{
  if (!ev)
    return;
  if (ev->sentences)
    g_ptr_array_unref (ev->sentences);
  g_free (ev->unit_params);
  if (ev->table)
    th_unit_table_unref (ev->table);
  if (ev->db)
    th_db_unref (ev->db);
  g_free (ev);
}

/* The TH_EVAL_N_PARAMS visual parameters of database unit U. */
static void
unit_params (const ThEvaluator *ev, guint u, float *feat, float *out)
{
  float geometry[TH_DB_N_GEOMETRY];

  th_db_unit_geometry (ev->db, u, geometry);
  th_db_unit_features (ev->db, u, feat);
  out[0] = isfinite (geometry[TH_DB_GEOMETRY_OPENING]) ? geometry[TH_DB_GEOMETRY_OPENING] : 0.f;
  for (guint d = 0; d < TH_EVAL_N_TEXTURE; d++)
    out[1 + d] = d < ev->n_texture ? feat[d] : 0.f;
}

static int
compare_float (const void *a, const void *b)
{
  float x = *(const float *) a, y = *(const float *) b;
  return x < y ? -1 : x > y;
}

/* Mean |third difference| of X (N values), 0 below 4 values. */
static double
jerk_of (const float *x, guint n)
{
  double sum = 0.0;
  for (guint f = 3; f < n; f++)
    sum += fabs ((double) x[f] - 3.0 * x[f - 1] + 3.0 * x[f - 2] - x[f - 3]);
  return n > 3 ? sum / (n - 3) : 0.0;
}

/* Share of the N-1 changes of X larger than THRESHOLD. */
static double
jump_rate_of (const float *x, guint n, double threshold)
{
  guint jumps = 0;
  for (guint f = 1; f < n; f++)
    jumps += fabs ((double) x[f] - x[f - 1]) > threshold;
  return n > 1 ? (double) jumps / (n - 1) : 0.0;
}

static double
pearson_f (const float *a, const float *b, guint n)
{
  g_autofree double *x = g_new (double, MAX (n, 1));
  g_autofree double *y = g_new (double, MAX (n, 1));
  for (guint i = 0; i < n; i++) {
    x[i] = a[i];
    y[i] = b[i];
  }
  return th_pearson (x, y, n);
}

/* The 95th percentile of |d opening| over every held-out sequence of the database. */
static double
jump_threshold (const ThEvaluator *ev)
{
  GArray *d = g_array_new (FALSE, FALSE, sizeof (float));
  float geometry[TH_DB_N_GEOMETRY], prev = 0.f, t;

  for (guint s = 0; s < th_db_n_sequences (ev->db); s++) {
    guint first, n;
    if (!th_db_sequence_held_out (ev->db, s))
      continue;
    th_db_sequence_units (ev->db, s, &first, &n);
    for (guint i = 0; i < n; i++) {
      float o;
      th_db_unit_geometry (ev->db, first + i, geometry);
      o = isfinite (geometry[TH_DB_GEOMETRY_OPENING]) ? geometry[TH_DB_GEOMETRY_OPENING] : 0.f;
      if (i > 0) {
        float e = fabsf (o - prev);
        g_array_append_val (d, e);
      }
      prev = o;
    }
  }
  if (d->len > 0)
    qsort (d->data, d->len, sizeof (float), compare_float);
  t = d->len ? g_array_index (d, float, (gsize) (0.95 * (d->len - 1))) : 0.f;
  g_array_unref (d);
  return t;
}

static void
precompute (ThEvaluator *ev, Sentence *sen, ThCandidateSelector *selector)
{
  guint8 window[TH_CONTEXT_LEN];

  sen->top = g_new (ThCandidate, (gsize) MAX (sen->n_frames, 1) * ev->stride);
  sen->n_top = g_new0 (guint, MAX (sen->n_frames, 1));
  sen->pruned = g_new0 (guint8, MAX (sen->n_frames, 1));
  sen->vis = g_new0 (guint8, MAX (sen->n_frames, 1));
  for (guint i = 0; i < sen->n_frames; i++) {
    ThViseme vis;
    guint n_vis;
    th_target_window (sen->targets, sen->n_frames, i, ev->base.n, window);
    vis = th_candidates_viseme (ev->table, th_phoneme_viseme (window[ev->base.n]));
    sen->vis[i] = vis;
    sen->n_top[i] = th_candidate_selector_select (selector, window, NULL, NULL,
                                                  sen->top + (gsize) i * ev->stride);
    if (vis != TH_N_VISEMES) {
      th_unit_table_viseme_units (ev->table, vis, &n_vis);
      sen->pruned[i] = sen->n_top[i] < n_vis;
    }
  }
}

ThEvaluator *
th_evaluator_new (ThDb *db, const ThEvalOptions *options, GError **error)
{
  g_autoptr (ThEvaluator) ev = NULL;
  ThEvalOptions defaults;
  ThCandidateSelector *selector;
  g_autofree float *feat = NULL;
  g_autofree float *openings = NULL;
  guint db_fps_n, db_fps_d, n_sel, every, n_held = 0, j = 0;

  g_return_val_if_fail (db != NULL, NULL);
  if (!options) {
    th_eval_options_init (&defaults);
    options = &defaults;
  }
  every = options->validation_every ? options->validation_every : TH_EVAL_DEFAULT_VALIDATION_EVERY;
  if ((guint) options->set > TH_EVAL_SET_VALIDATION) {
    g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_INVALID, "Unknown sentence set %d",
                 (int) options->set);
    return NULL;
  }
  if (every < 2) {
    g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_INVALID,
                 "The validation split needs every >= 2 (got %u)", every);
    return NULL;
  }
  th_db_fps (db, &db_fps_n, &db_fps_d);
  if (options->fps_n || options->fps_d) {
    if (options->fps_n == 0 || options->fps_d == 0
        || (guint64) options->fps_n * db_fps_d != (guint64) db_fps_n * options->fps_d) {
      g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_FPS,
                   "Frame rate mismatch: the database is recorded at %u/%u fps, the evaluation "
                   "expects %u/%u fps (targets and units must share one frame grid)",
                   db_fps_n, db_fps_d, options->fps_n, options->fps_d);
      return NULL;
    }
  }
  if (th_db_find_track (db, th_db_geometry_name (TH_DB_GEOMETRY_OPENING)) < 0) {
    g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_INVALID,
                 "The database has no mouth-opening track");
    return NULL;
  }

  ev = g_new0 (ThEvaluator, 1);
  ev->db = th_db_ref (db);
  ev->table = th_db_unit_table (db);
  if (options->base) {
    ev->base = *options->base;
  } else {
    th_db_get_weights (db, &ev->base);
  }
  ev->base.wtc = TH_COST_DEFAULT_WTC;
  ev->base.wcc = ev->base.wccf = ev->base.wccg = TH_COST_DEFAULT_WEIGHT;
  /* the precomputed candidates are the K best by TC: the trajectory term off */
  ev->base.wtraj = 0.f;
  th_cost_params_resolve (&ev->base, ev->table);
  if (!th_cost_params_validate (&ev->base, ev->table, error))
    return NULL;
  ev->k = options->k ? options->k : TH_EVAL_DEFAULT_K;
  ev->n_texture = th_db_n_groups (db) > 0 ? MIN (th_db_group_size (db, 0), TH_EVAL_N_TEXTURE) : 0;
  th_target_weights (&ev->base, ev->v);

  /* the selectable units' visual parameters and the opening range */
  n_sel = th_db_n_selectable_units (db);
  feat = g_new (float, MAX (th_db_dim (db), 1));
  ev->unit_params = g_new (float, (gsize) MAX (n_sel, 1) * TH_EVAL_N_PARAMS);
  openings = g_new (float, MAX (n_sel, 1));
  for (guint u = 0; u < n_sel; u++) {
    unit_params (ev, u, feat, ev->unit_params + (gsize) u * TH_EVAL_N_PARAMS);
    openings[u] = ev->unit_params[(gsize) u * TH_EVAL_N_PARAMS];
  }
  qsort (openings, n_sel, sizeof (float), compare_float);
  ev->jump_threshold = jump_threshold (ev);
  ev->closed_lo = n_sel ? openings[(gsize) (0.05 * (n_sel - 1))] : 0.0;
  ev->closed_hi = n_sel ? openings[(gsize) (0.95 * (n_sel - 1))] : 0.0;
  ev->closed_threshold = ev->closed_lo + TH_EVAL_CLOSED_FRACTION * (ev->closed_hi - ev->closed_lo);

  selector = th_candidate_selector_new (ev->table, &ev->base, ev->k);
  /* fast_search applies it after its continuations, as the selector does */
  th_candidate_selector_set_mouth_rule (selector, FALSE);
  ev->capacity = th_candidate_selector_capacity (selector);
  ev->stride = MAX (ev->capacity, 1);
  ev->sentences = g_ptr_array_new_with_free_func (sentence_free);
  for (guint s = 0; s < th_db_n_sequences (db); s++) {
    gboolean validation;
    guint first, n;
    Sentence *sen;
    if (!th_db_sequence_held_out (db, s))
      continue;
    n_held++;
    validation = j++ % every == every - 1;
    if ((options->set == TH_EVAL_SET_TRAINING && validation)
        || (options->set == TH_EVAL_SET_VALIDATION && !validation))
      continue;
    if (options->max_sentences && ev->sentences->len >= options->max_sentences)
      continue;
    th_db_sequence_units (db, s, &first, &n);
    if (n == 0)
      continue;
    sen = g_new0 (Sentence, 1);
    sen->name = g_strdup (th_db_sequence_name (db, s));
    sen->sequence = s;
    sen->n_frames = n;
    sen->targets = g_new (guint8, n);
    sen->real = g_new (float, (gsize) n * TH_EVAL_N_PARAMS);
    sen->real_opening = g_new (float, n);
    sen->closure = g_new0 (guint8, n);
    for (guint i = 0; i < n; i++) {
      ThDbUnit unit;
      th_db_get_unit (db, first + i, &unit);
      sen->targets[i] = unit.phoneme;
      sen->closure[i] = th_phoneme_viseme (unit.phoneme) == TH_VIS_PBM;
      sen->n_closure += sen->closure[i];
      unit_params (ev, first + i, feat, sen->real + (gsize) i * TH_EVAL_N_PARAMS);
      sen->real_opening[i] = sen->real[(gsize) i * TH_EVAL_N_PARAMS];
    }
    sen->jerk_real = jerk_of (sen->real_opening, n);
    sen->jump_rate_real = jump_rate_of (sen->real_opening, n, ev->jump_threshold);
    sen->predicted_corr = NAN;
    if (th_unit_table_trajectory (ev->table)) {
      /* parameter 0 of a database's predictor is the opening (th_db_unit_table) */
      const ThTrajectory *traj = th_unit_table_trajectory (ev->table);
      guint np = th_trajectory_n_params (traj);
      g_autofree float *pred = g_new (float, (gsize) n * np);
      th_trajectory_predict (traj, sen->targets, n, pred);
      th_trajectory_denormalize (traj, pred, n);
      sen->predicted_opening = g_new (float, n);
      for (guint i = 0; i < n; i++)
        sen->predicted_opening[i] = pred[(gsize) i * np];
      sen->predicted_corr = pearson_f (sen->predicted_opening, sen->real_opening, n);
    }
    if (ev->capacity > 0)
      precompute (ev, sen, selector);
    g_ptr_array_add (ev->sentences, sen);
  }
  th_candidate_selector_free (selector);

  if (ev->sentences->len == 0) {
    if (n_held == 0)
      g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_NO_SENTENCES,
                   "The database has no held-out sentences to evaluate on (build it with "
                   "th-build-db --held-out N)");
    else
      g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_NO_SENTENCES,
                   "None of the database's %u held-out sentences is a %s sentence (every %uth "
                   "is for validation)", n_held, th_eval_set_name (options->set), every);
    return NULL;
  }
  if (ev->capacity == 0) {
    g_set_error_literal (error, TH_SEARCH_ERROR, TH_SEARCH_ERROR_NO_UNITS,
                         "The database has no selectable units");
    return NULL;
  }
  return g_steal_pointer (&ev);
}

ThDb *
th_evaluator_db (const ThEvaluator *ev)
{
  return ev->db;
}

void
th_evaluator_base_params (const ThEvaluator *ev, ThCostParams *params)
{
  *params = ev->base;
}

void
th_evaluator_params_with_weights (const ThEvaluator *ev, double wtc, double wcc, double wccf,
                                  double wccg, ThCostParams *params)
{
  *params = ev->base;
  params->wtc = wtc;
  params->wcc = wcc;
  params->wccf = wccf;
  params->wccg = wccg;
}

guint
th_evaluator_k (const ThEvaluator *ev)
{
  return ev->k;
}

double
th_evaluator_jump_threshold (const ThEvaluator *ev)
{
  return ev->jump_threshold;
}

double
th_evaluator_closed_threshold (const ThEvaluator *ev, double *lo, double *hi)
{
  if (lo)
    *lo = ev->closed_lo;
  if (hi)
    *hi = ev->closed_hi;
  return ev->closed_threshold;
}

guint
th_evaluator_n_sentences (const ThEvaluator *ev)
{
  return ev->sentences->len;
}

static const Sentence *
sentence (const ThEvaluator *ev, guint i)
{
  g_return_val_if_fail (i < ev->sentences->len, NULL);
  return g_ptr_array_index (ev->sentences, i);
}

const char *
th_evaluator_sentence_name (const ThEvaluator *ev, guint i)
{
  return sentence (ev, i)->name;
}

guint
th_evaluator_sentence_frames (const ThEvaluator *ev, guint i)
{
  return sentence (ev, i)->n_frames;
}

guint
th_evaluator_sentence_sequence (const ThEvaluator *ev, guint i)
{
  return sentence (ev, i)->sequence;
}

const guint8 *
th_evaluator_sentence_targets (const ThEvaluator *ev, guint i)
{
  return sentence (ev, i)->targets;
}

const float *
th_evaluator_sentence_opening (const ThEvaluator *ev, guint i)
{
  return sentence (ev, i)->real_opening;
}

const float *
th_evaluator_sentence_predicted_opening (const ThEvaluator *ev, guint i)
{
  return sentence (ev, i)->predicted_opening;
}

gboolean
th_eval_check_weights (const ThCostParams *params, GError **error)
{
  const double w[4] = { params->wtc, params->wcc, params->wccf, params->wccg };
  static const char *const names[4] = { "wtc", "wcc", "wccf", "wccg" };

  for (guint i = 0; i < 4; i++) {
    if (!isfinite (w[i]) || w[i] < 0 || w[i] > MAX_WEIGHT) {
      g_set_error (error, TH_EVAL_ERROR, TH_EVAL_ERROR_PARAMS,
                   "Weight %s = %g is out of range (finite, 0 .. %g)", names[i], w[i], MAX_WEIGHT);
      return FALSE;
    }
  }
  if (!(w[0] > 0)) {
    g_set_error_literal (error, TH_EVAL_ERROR, TH_EVAL_ERROR_PARAMS,
                         "Weight wtc must be > 0 (without the target cost nothing is lip-synchronous)");
    return FALSE;
  }
  if (!(w[1] * w[2] > 0 || w[1] * w[3] > 0)) {
    g_set_error_literal (error, TH_EVAL_ERROR, TH_EVAL_ERROR_PARAMS,
                         "Weights wcc * wccf and wcc * wccg are both 0: nothing is traded against "
                         "the target cost");
    return FALSE;
  }
  return TRUE;
}

/* The batch search over the precomputed candidates: th_viterbi_search's columns
 * exactly (the same K best in the same order, the same continuations). */
static ThPath *
fast_search (const ThEvaluator *ev, const Sentence *sen, const ThCostParams *params)
{
  const guint n_frames = sen->n_frames, max = ev->capacity;
  g_autofree ThColumn *cols = g_new0 (ThColumn, n_frames);
  g_autofree ThCandidate *cand = g_new (ThCandidate, (gsize) n_frames * max);
  g_autofree double *acc = g_new (double, (gsize) n_frames * max);
  g_autofree gint32 *back = g_new (gint32, (gsize) n_frames * max);
  g_autofree guint32 *order = g_new (guint32, (gsize) n_frames * max);
  g_autofree guint32 *heap = g_new (guint32, (gsize) n_frames * max);
  g_autofree ThContinuation *work = g_new (ThContinuation, MAX (max, 1));
  g_autofree guint8 *marked = g_new0 (guint8, MAX (th_unit_table_size (ev->table), 1));
  ThStepScratch *scratch = th_step_scratch_new (ev->table, max);
  guint8 window[TH_CONTEXT_LEN];
  ThPath *path = th_path_new (n_frames);
  gint32 j;

  for (guint i = 0; i < n_frames; i++) {
    ThColumn *col = &cols[i];
    const ThColumn *prev = i > 0 ? &cols[i - 1] : NULL;
    guint n;
    col->cand = cand + (gsize) i * max;
    col->acc = acc + (gsize) i * max;
    col->back = back + (gsize) i * max;
    col->order = order + (gsize) i * max;
    col->heap = heap + (gsize) i * max;
    n = sen->n_top[i];
    memcpy (col->cand, sen->top + (gsize) i * ev->stride, n * sizeof (ThCandidate));
    th_target_window (sen->targets, n_frames, i, ev->base.n, window);
    if (sen->pruned[i] && prev) {
      /* th_candidate_selector_select's continuations */
      for (guint c = 0; c < n; c++)
        marked[col->cand[c].unit] = 1;
      n = th_candidates_add_continuations (ev->table, &ev->base, ev->v, window, NULL, sen->vis[i],
                                           prev, ev->k, marked, work, col->cand, n);
      for (guint c = 0; c < n; c++)
        marked[col->cand[c].unit] = 0;
    }
    n = th_candidates_keep_mouth (ev->table, &ev->base, ev->v, window, NULL, max, col->cand, n);
    col->n = n;
    th_viterbi_step (ev->table, params, prev, col, scratch);
  }
  th_step_scratch_free (scratch);

  j = th_column_ranked (&cols[n_frames - 1], 0);
  for (guint i = n_frames; i-- > 0;) {
    path->units[i] = cols[i].cand[j].unit;
    j = cols[i].back[j];
  }
  th_path_score (path, ev->table, params, sen->targets);
  return path;
}

gboolean
th_evaluator_run_sentence (const ThEvaluator *ev, guint i, const ThCostParams *params_in,
                           ThEvalResult *r, ThPath **path_out, float *animated_opening,
                           GError **error)
{
  const Sentence *sen;
  g_autoptr (ThPath) path = NULL;
  g_autofree float *anim = NULL;
  ThCostParams params;
  double se = 0.0;
  guint closed = 0, closed_real = 0;

  g_return_val_if_fail (ev != NULL && params_in != NULL && r != NULL, FALSE);
  g_return_val_if_fail (i < ev->sentences->len, FALSE);
  sen = g_ptr_array_index (ev->sentences, i);
  params = *params_in;
  th_cost_params_resolve (&params, ev->table);
  if (!th_eval_check_weights (&params, error) || !th_cost_params_validate (&params, ev->table, error))
    return FALSE;

  /* the precomputed candidates hold for the base n and beta1 without the trajectory
   * term (which changes the K best) */
  if (params.n == ev->base.n && params.beta1 == ev->base.beta1
      && th_cost_trajectory (&params, ev->table) == NULL) {
    path = fast_search (ev, sen, &params);
  } else {
    path = th_viterbi_search (ev->table, &params, sen->targets, sen->n_frames, ev->k, error);
    if (!path)
      return FALSE;
  }

  memset (r, 0, sizeof *r);
  r->n_frames = sen->n_frames;
  r->n_closure_frames = sen->n_closure;
  r->tc_avg = th_metric_tc_avg (path);
  r->vc_avg = th_metric_vc_avg (path);
  r->sl_avg = th_metric_sl_avg (ev->table, path->units, path->n_frames);
  r->pc = path->pc;

  anim = g_new (float, (gsize) sen->n_frames * TH_EVAL_N_PARAMS);
  for (guint f = 0; f < sen->n_frames; f++) {
    const float *p = ev->unit_params + (gsize) path->units[f] * TH_EVAL_N_PARAMS;
    double d = (double) p[0] - sen->real_opening[f];
    memcpy (anim + (gsize) f * TH_EVAL_N_PARAMS, p, TH_EVAL_N_PARAMS * sizeof (float));
    se += d * d;
    if (animated_opening)
      animated_opening[f] = p[0];
    if (sen->closure[f]) {
      closed += p[0] <= ev->closed_threshold;
      closed_real += sen->real_opening[f] <= ev->closed_threshold;
    }
  }
  /* animated first: a positive lag means the recording lags the animation */
  r->similarity = th_ncc_multi (anim, sen->real, sen->n_frames, TH_EVAL_N_PARAMS, TH_EVAL_MAX_LAG,
                                &r->lag);
  {
    g_autofree float *opening = g_new (float, sen->n_frames);
    for (guint f = 0; f < sen->n_frames; f++)
      opening[f] = anim[(gsize) f * TH_EVAL_N_PARAMS];
    r->opening_corr = pearson_f (opening, sen->real_opening, sen->n_frames);
    r->jerk = jerk_of (opening, sen->n_frames);
    r->jump_rate = jump_rate_of (opening, sen->n_frames, ev->jump_threshold);
  }
  r->jerk_real = sen->jerk_real;
  r->jump_rate_real = sen->jump_rate_real;
  r->tj_avg = path->c4 / MAX (sen->n_frames, 1);
  r->predicted_corr = sen->predicted_corr;
  r->opening_rmse = sqrt (se / sen->n_frames);
  r->closed_share = sen->n_closure ? (double) closed / sen->n_closure : NAN;
  r->closed_share_real = sen->n_closure ? (double) closed_real / sen->n_closure : NAN;
  if (path_out)
    *path_out = g_steal_pointer (&path);
  return TRUE;
}

void
th_eval_results_mean (const ThEvalResult *rs, guint n, ThEvalResult *mean)
{
  ThEvalResult sum = { 0 };
  guint n_closure = 0;

  for (guint i = 0; i < n; i++) {
    const ThEvalResult *r = &rs[i];
    sum.tc_avg += r->tc_avg;
    sum.vc_avg += r->vc_avg;
    sum.sl_avg += r->sl_avg;
    sum.similarity += r->similarity;
    sum.opening_rmse += r->opening_rmse;
    sum.pc += r->pc;
    sum.opening_corr += r->opening_corr;
    sum.jerk += r->jerk;
    sum.jerk_real += r->jerk_real;
    sum.jump_rate += r->jump_rate;
    sum.jump_rate_real += r->jump_rate_real;
    sum.tj_avg += r->tj_avg;
    sum.predicted_corr += r->predicted_corr;
    sum.n_frames += r->n_frames;
    sum.n_closure_frames += r->n_closure_frames;
    if (r->n_closure_frames) {
      sum.closed_share += r->closed_share;
      sum.closed_share_real += r->closed_share_real;
      n_closure++;
    }
  }
  *mean = sum;
  if (n) {
    mean->tc_avg /= n;
    mean->vc_avg /= n;
    mean->sl_avg /= n;
    mean->similarity /= n;
    mean->opening_rmse /= n;
    mean->pc /= n;
    mean->opening_corr /= n;
    mean->jerk /= n;
    mean->jerk_real /= n;
    mean->jump_rate /= n;
    mean->jump_rate_real /= n;
    mean->tj_avg /= n;
    mean->predicted_corr /= n;
  }
  mean->closed_share = n_closure ? sum.closed_share / n_closure : NAN;
  mean->closed_share_real = n_closure ? sum.closed_share_real / n_closure : NAN;
}

gboolean
th_evaluator_run (const ThEvaluator *ev, const ThCostParams *params, ThEvalResult *per_sentence,
                  ThEvalResult *mean, GError **error)
{
  guint n = ev->sentences->len;
  g_autofree ThEvalResult *rs = g_new0 (ThEvalResult, MAX (n, 1));

  for (guint i = 0; i < n; i++)
    if (!th_evaluator_run_sentence (ev, i, params, &rs[i], NULL, NULL, error))
      return FALSE;
  if (per_sentence)
    memcpy (per_sentence, rs, n * sizeof (ThEvalResult));
  if (mean)
    th_eval_results_mean (rs, n, mean);
  return TRUE;
}
