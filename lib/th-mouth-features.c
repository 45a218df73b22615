/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mouth-features.c: PCA texture parameters and measured mouth geometry
 * (see th-mouth-features.h). */
#include "th-mouth-features.h"

#include <math.h>
#include <string.h>

G_DEFINE_QUARK (th-mouth-features-error-quark, th_mouth_features_error)

/* ---- symmetric eigen decomposition --------------------------------------
 *
 * Householder reduction to tridiagonal form and the implicit QL algorithm, as in
 * EISPACK's tred2/tql2 (and their public-domain JAMA translation). The matrix of
 * eigenvectors is kept transposed (T = V^T) so that every O(n^3) inner loop runs
 * along a row. */

#define T(r, c) t[(gsize) (r) * n + (c)]

static void
tred2 (double *t, guint n, double *d, double *e)
{
  for (guint j = 0; j < n; j++)
    d[j] = T (j, n - 1);

  for (guint i = n - 1; i > 0; i--) {
    double scale = 0.0, h = 0.0;
    for (guint k = 0; k < i; k++)
      scale += fabs (d[k]);
    if (scale == 0.0) {
      e[i] = d[i - 1];
      for (guint j = 0; j < i; j++) {
        d[j] = T (j, i - 1);
        T (j, i) = 0.0;
        T (i, j) = 0.0;
      }
    } else {
      double f, g, hh;
      for (guint k = 0; k < i; k++) {
        d[k] /= scale;
        h += d[k] * d[k];
      }
      f = d[i - 1];
      g = sqrt (h);
      if (f > 0)
        g = -g;
      e[i] = scale * g;
      h = h - f * g;
      d[i - 1] = f - g;
      for (guint j = 0; j < i; j++)
        e[j] = 0.0;
      for (guint j = 0; j < i; j++) {
        double *tj = &T (j, 0);
        f = d[j];
        T (i, j) = f;
        g = e[j] + tj[j] * f;
        for (guint k = j + 1; k + 1 <= i; k++) {
          g += tj[k] * d[k];
          e[k] += tj[k] * f;
        }
        e[j] = g;
      }
      f = 0.0;
      for (guint j = 0; j < i; j++) {
        e[j] /= h;
        f += e[j] * d[j];
      }
      hh = f / (h + h);
      for (guint j = 0; j < i; j++)
        e[j] -= hh * d[j];
      for (guint j = 0; j < i; j++) {
        double *tj = &T (j, 0);
        f = d[j];
        g = e[j];
        for (guint k = j; k + 1 <= i; k++)
          tj[k] -= (f * e[k] + g * d[k]);
        d[j] = T (j, i - 1);
        T (j, i) = 0.0;
      }
    }
    d[i] = h;
  }

  /* accumulate the transformations */
  for (guint i = 0; i + 1 < n; i++) {
    double h;
    T (i, n - 1) = T (i, i);
    T (i, i) = 1.0;
    h = d[i + 1];
    if (h != 0.0) {
      const double *ti1 = &T (i + 1, 0);
      for (guint k = 0; k <= i; k++)
        d[k] = ti1[k] / h;
      for (guint j = 0; j <= i; j++) {
        double *tj = &T (j, 0);
        double g = 0.0;
        for (guint k = 0; k <= i; k++)
          g += ti1[k] * tj[k];
        for (guint k = 0; k <= i; k++)
          tj[k] -= g * d[k];
      }
    }
    for (guint k = 0; k <= i; k++)
      T (i + 1, k) = 0.0;
  }
  for (guint j = 0; j < n; j++) {
    d[j] = T (j, n - 1);
    T (j, n - 1) = 0.0;
  }
  T (n - 1, n - 1) = 1.0;
  e[0] = 0.0;
}

static void
tql2 (double *t, guint n, double *d, double *e)
{
  double f = 0.0, tst1 = 0.0;
  const double eps = 0x1p-52;

  for (guint i = 1; i < n; i++)
    e[i - 1] = e[i];
  e[n - 1] = 0.0;

  for (guint l = 0; l < n; l++) {
    guint m = l;
    tst1 = MAX (tst1, fabs (d[l]) + fabs (e[l]));
    while (m < n - 1) {
      if (fabs (e[m]) <= eps * tst1)
        break;
      m++;
    }
    if (m > l) {
      guint iter = 0;
      do {
        double g = d[l], p, r, dl1, h, c = 1.0, c2 = 1.0, c3 = 1.0, el1, s = 0.0, s2 = 0.0;
        iter++;
        p = (d[l + 1] - g) / (2.0 * e[l]);
        r = hypot (p, 1.0);
        if (p < 0)
          r = -r;
        d[l] = e[l] / (p + r);
        d[l + 1] = e[l] * (p + r);
        dl1 = d[l + 1];
        h = g - d[l];
        for (guint i = l + 2; i < n; i++)
          d[i] -= h;
        f += h;

        p = d[m];
        el1 = e[l + 1];
        for (guint ii = m; ii > l; ii--) {
          guint i = ii - 1;
          double *ti = &T (i, 0), *ti1 = &T (i + 1, 0);
          c3 = c2;
          c2 = c;
          s2 = s;
          g = c * e[i];
          h = c * p;
          r = hypot (p, e[i]);
          e[i + 1] = s * r;
          s = e[i] / r;
          c = p / r;
          p = c * d[i] - s * g;
          d[i + 1] = h + s * (c * g + s * d[i]);
          for (guint k = 0; k < n; k++) {
            double hk = ti1[k];
            ti1[k] = s * ti[k] + c * hk;
            ti[k] = c * ti[k] - s * hk;
          }
        }
        p = -s * s2 * c3 * el1 * e[l] / dl1;
        e[l] = s * p;
        d[l] = c * p;
      } while (fabs (e[l]) > eps * tst1 && iter < 64);
    }
    d[l] = d[l] + f;
    e[l] = 0.0;
  }
}

#undef T

void
th_symmetric_eigen (const double *a, guint n, double *eigenvalues, double *vectors)
{
  double *e;
  guint *order;
  double *sorted;

  g_return_if_fail (a != NULL && eigenvalues != NULL && vectors != NULL && n > 0);
  if (vectors != a)
    memcpy (vectors, a, sizeof (double) * n * n);
  if (n == 1) {
    eigenvalues[0] = a[0];
    vectors[0] = 1.0;
    return;
  }
  e = g_new0 (double, n);
  tred2 (vectors, n, eigenvalues, e);
  tql2 (vectors, n, eigenvalues, e);
  g_free (e);

  /* descending, vectors along (selection by index, then one permutation pass) */
  order = g_new (guint, n);
  for (guint i = 0; i < n; i++)
    order[i] = i;
  for (guint i = 1; i < n; i++) {
    guint o = order[i], j = i;
    while (j > 0 && eigenvalues[order[j - 1]] < eigenvalues[o]) {
      order[j] = order[j - 1];
      j--;
    }
    order[j] = o;
  }
  sorted = g_new (double, (gsize) n * n + n);
  for (guint i = 0; i < n; i++) {
    sorted[(gsize) n * n + i] = eigenvalues[order[i]];
    memcpy (sorted + (gsize) i * n, vectors + (gsize) order[i] * n, sizeof (double) * n);
  }
  memcpy (vectors, sorted, sizeof (double) * n * n);
  memcpy (eigenvalues, sorted + (gsize) n * n, sizeof (double) * n);
  g_free (sorted);
  g_free (order);
}

/* ---- PCA ---------------------------------------------------------------- */

#define BLOCK 64

typedef struct {
  const float *data;
  const float *mean;
  guint dim;
  gsize row0, row1;  /* the samples of this worker */
  double *acc;       /* dim x dim, upper triangle */
} CovWork;

/* ACC[i][j] += sum over the worker's samples of xc_i xc_j, j >= i. The samples
 * are taken BLOCK at a time, transposed, so that each pair of dimensions is one
 * contiguous dot product. */
static gpointer
cov_worker (gpointer user_data)
{
  CovWork *w = user_data;
  guint dim = w->dim;
  float *xt = g_new (float, (gsize) dim * BLOCK);

  for (gsize r0 = w->row0; r0 < w->row1; r0 += BLOCK) {
    guint nb = (guint) MIN ((gsize) BLOCK, w->row1 - r0);
    for (guint b = 0; b < BLOCK; b++)
      for (guint i = 0; i < dim; i++)
        xt[(gsize) i * BLOCK + b] =
            b < nb ? w->data[(r0 + b) * dim + i] - w->mean[i] : 0.f;
    for (guint i = 0; i < dim; i++) {
      const float *xi = xt + (gsize) i * BLOCK;
      double *row = w->acc + (gsize) i * dim;
      for (guint j = i; j < dim; j++) {
        const float *xj = xt + (gsize) j * BLOCK;
        float part[8] = { 0 };
        for (guint b = 0; b < BLOCK; b += 8)
          for (guint l = 0; l < 8; l++)
            part[l] += xi[b + l] * xj[b + l];
        row[j] += (double) (((part[0] + part[1]) + (part[2] + part[3])) +
                            ((part[4] + part[5]) + (part[6] + part[7])));
      }
    }
  }
  g_free (xt);
  return NULL;
}

static double
dot_centered (const float *a, const float *b, const float *mean, guint dim)
{
  double s = 0;
  for (guint i = 0; i < dim; i++)
    s += (double) (a[i] - mean[i]) * (double) (b[i] - mean[i]);
  return s;
}

ThPca *
th_pca_fit (const float *data, gsize n, guint dim, double min_variance,
            guint max_components, guint n_threads, GError **error)
{
  guint m;
  double *mat, *evals;
  double *meand;
  ThPca *pca;
  double cum = 0;
  guint k;

  g_return_val_if_fail (error == NULL || *error == NULL, NULL);
  if (data == NULL || n < 2 || dim == 0 || !(min_variance > 0 && min_variance <= 1)) {
    g_set_error (error, TH_MOUTH_FEATURES_ERROR, TH_MOUTH_FEATURES_ERROR_INVALID,
                 "PCA needs at least 2 samples of dimension >= 1 and a variance fraction "
                 "in (0, 1] (got %" G_GSIZE_FORMAT " x %u, %g)", n, dim, min_variance);
    return NULL;
  }
  m = (guint) MIN ((gsize) dim, n);
  if (m > TH_PCA_MAX_SIZE) {
    g_set_error (error, TH_MOUTH_FEATURES_ERROR, TH_MOUTH_FEATURES_ERROR_TOO_LARGE,
                 "PCA of %" G_GSIZE_FORMAT " samples of dimension %u: the %u x %u eigen "
                 "problem is past %u", n, dim, m, m, TH_PCA_MAX_SIZE);
    return NULL;
  }
  if (n_threads == 0)
    n_threads = 1;

  pca = g_new0 (ThPca, 1);
  pca->dim = dim;
  pca->mean = g_new (float, dim);
  meand = g_new0 (double, dim);
  for (gsize r = 0; r < n; r++)
    for (guint i = 0; i < dim; i++)
      meand[i] += data[r * dim + i];
  for (guint i = 0; i < dim; i++)
    pca->mean[i] = (float) (meand[i] / (double) n);
  g_free (meand);

  mat = g_new0 (double, (gsize) m * m);
  evals = g_new (double, m);
  if (n > dim) {
    /* covariance, dim x dim */
    CovWork *work = g_new0 (CovWork, n_threads);
    GThread **threads = g_new0 (GThread *, n_threads);
    gsize per = (n + n_threads - 1) / n_threads;
    for (guint w = 0; w < n_threads; w++) {
      work[w].data = data;
      work[w].mean = pca->mean;
      work[w].dim = dim;
      work[w].row0 = MIN (n, w * per);
      work[w].row1 = MIN (n, (w + 1) * per);
      work[w].acc = w == 0 ? mat : g_new0 (double, (gsize) dim * dim);
      if (w > 0)
        threads[w] = g_thread_new ("th-pca", cov_worker, &work[w]);
    }
    cov_worker (&work[0]);
    for (guint w = 1; w < n_threads; w++) {
      g_thread_join (threads[w]);
      for (gsize i = 0; i < (gsize) dim * dim; i++)
        mat[i] += work[w].acc[i];
      g_free (work[w].acc);
    }
    g_free (threads);
    g_free (work);
    for (guint i = 0; i < dim; i++)
      for (guint j = i; j < dim; j++) {
        double v = mat[(gsize) i * dim + j] / (double) n;
        mat[(gsize) i * dim + j] = v;
        mat[(gsize) j * dim + i] = v;
      }
  } else {
    /* Gram matrix of the centred samples, n x n: same non-zero spectrum */
    for (gsize i = 0; i < n; i++)
      for (gsize j = i; j < n; j++) {
        double v = dot_centered (data + i * dim, data + j * dim, pca->mean, dim) / (double) n;
        mat[i * n + j] = v;
        mat[j * n + i] = v;
      }
  }
  pca->total_variance = 0;
  for (guint i = 0; i < m; i++)
    pca->total_variance += mat[(gsize) i * m + i];

  th_symmetric_eigen (mat, m, evals, mat);
  for (guint i = 0; i < m; i++)
    if (evals[i] < 0)
      evals[i] = 0;

  /* the fewest components that keep min_variance */
  k = 0;
  while (k < m && (max_components == 0 || k < max_components)) {
    cum += evals[k];
    k++;
    if (cum >= min_variance * pca->total_variance * (1 - 1e-12))
      break;
  }
  /* no variance at all: keep one (zero) component */
  k = MAX (k, 1u);
  pca->n_components = k;
  pca->variances = g_new (double, k);
  pca->components = g_new0 (float, (gsize) k * dim);
  cum = 0;
  for (guint c = 0; c < k; c++) {
    float *comp = pca->components + (gsize) c * dim;
    pca->variances[c] = evals[c];
    cum += evals[c];
    if (n > dim) {
      for (guint i = 0; i < dim; i++)
        comp[i] = (float) mat[(gsize) c * dim + i];
    } else if (evals[c] > 0) {
      /* e = Xc^T v / |Xc^T v|; |Xc^T v|^2 = n * lambda */
      double norm = sqrt (evals[c] * (double) n);
      double *acc = g_new0 (double, dim);
      for (gsize r = 0; r < n; r++) {
        double vr = mat[(gsize) c * n + r];
        const float *x = data + r * dim;
        for (guint i = 0; i < dim; i++)
          acc[i] += vr * (double) (x[i] - pca->mean[i]);
      }
      for (guint i = 0; i < dim; i++)
        comp[i] = (float) (acc[i] / norm);
      g_free (acc);
    }
  }
  pca->kept = pca->total_variance > 0 ? cum / pca->total_variance : 1.0;
  g_free (mat);
  g_free (evals);
  return pca;
}

void
th_pca_free (ThPca *pca)
{
  if (pca == NULL)
    return;
  g_free (pca->mean);
  g_free (pca->components);
  g_free (pca->variances);
  g_free (pca);
}

void
th_pca_project (const ThPca *pca, const float *x, float *coeffs)
{
  for (guint c = 0; c < pca->n_components; c++) {
    const float *comp = pca->components + (gsize) c * pca->dim;
    double s = 0;
    for (guint i = 0; i < pca->dim; i++)
      s += (double) comp[i] * (x[i] - pca->mean[i]);
    coeffs[c] = (float) s;
  }
}

void
th_pca_reconstruct (const ThPca *pca, const float *coeffs, float *x)
{
  memcpy (x, pca->mean, sizeof (float) * pca->dim);
  for (guint c = 0; c < pca->n_components; c++) {
    const float *comp = pca->components + (gsize) c * pca->dim;
    for (guint i = 0; i < pca->dim; i++)
      x[i] += coeffs[c] * comp[i];
  }
}

/* ---- texture vector ------------------------------------------------------ */

static inline float
luma (const guint8 *p)
{
  return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
}

guint
th_mouth_texture_dim (guint width, guint height, guint factor)
{
  factor = MAX (factor, 1u);
  return (width / factor) * (height / factor);
}

void
th_mouth_texture_vector (const guint8 *rgb, guint width, guint height, guint factor,
                         float *out)
{
  guint ow, oh;
  factor = MAX (factor, 1u);
  ow = width / factor;
  oh = height / factor;
  for (guint y = 0; y < oh; y++)
    for (guint x = 0; x < ow; x++) {
      float s = 0;
      for (guint dy = 0; dy < factor; dy++)
        for (guint dx = 0; dx < factor; dx++)
          s += luma (rgb + ((gsize) (y * factor + dy) * width + (x * factor + dx)) * 3);
      out[(gsize) y * ow + x] = s / (float) (factor * factor);
    }
}

/* ---- geometry ------------------------------------------------------------ */

void
th_mouth_geometry_params_init (ThMouthGeometryParams *params)
{
  params->dark = 0.6f;
  params->teeth_luma = 0.7f;
  params->teeth_sat = 0.8f;
}

/* (max - min) / max of a pixel, 0..255 */
static guint
saturation_byte (const guint8 *p)
{
  guint mx = MAX (p[0], MAX (p[1], p[2])), mn = MIN (p[0], MIN (p[1], p[2]));
  return mx > 0 ? (255 * (mx - mn) + mx / 2) / mx : 0;
}

static float
histogram_median (const guint *hist, gsize n)
{
  gsize acc = 0;
  for (guint v = 0; v < 256; v++) {
    acc += hist[v];
    if (acc * 2 >= n)
      return (float) v;
  }
  return 255.f;
}

void
th_mouth_geometry_measure (const guint8 *rgb, guint width, guint height,
                           const ThMouthGeometryParams *params, ThMouthGeometry *g)
{
  ThMouthGeometryParams def;
  gsize npx = (gsize) width * height;
  float *y;
  guint8 *dark;
  gint32 *label;
  guint32 *queue;
  guint hist[256] = { 0 }, shist[256] = { 0 };
  float median, median_sat;
  gint32 best = -1, n_labels = 0;
  gsize best_area = 0;
  guint bx0 = 0, bx1 = 0, by0 = 0, by1 = 0;
  guint cx0 = width / 4, cx1 = width - width / 4, cy0 = height / 4, cy1 = height - height / 4;

  g_return_if_fail (rgb != NULL && g != NULL);
  memset (g, 0, sizeof *g);
  if (width < 4 || height < 4)
    return;
  if (params == NULL) {
    th_mouth_geometry_params_init (&def);
    params = &def;
  }

  y = g_new (float, npx);
  dark = g_new0 (guint8, npx);
  label = g_new (gint32, npx);
  queue = g_new (guint32, npx);
  for (gsize i = 0; i < npx; i++) {
    y[i] = luma (rgb + i * 3);
    hist[MIN (255, (guint) (y[i] + 0.5f))]++;
    shist[saturation_byte (rgb + i * 3)]++;
    label[i] = -1;
  }
  median = histogram_median (hist, npx);
  median_sat = histogram_median (shist, npx) / 255.f;
  for (gsize i = 0; i < npx; i++)
    dark[i] = y[i] < params->dark * median;

  /* 8-connected components of the dark pixels; the largest one that reaches into
   * the middle half of the image is the inner mouth */
  for (gsize s = 0; s < npx; s++) {
    gsize head = 0, tail = 0, area = 0;
    gboolean central = FALSE;
    guint x0 = G_MAXUINT, x1 = 0, y0 = G_MAXUINT, y1 = 0;
    if (!dark[s] || label[s] >= 0)
      continue;
    label[s] = n_labels;
    queue[tail++] = (guint32) s;
    while (head < tail) {
      guint32 p = queue[head++];
      guint px = p % width, py = p / width;
      area++;
      x0 = MIN (x0, px);
      x1 = MAX (x1, px);
      y0 = MIN (y0, py);
      y1 = MAX (y1, py);
      if (px >= cx0 && px < cx1 && py >= cy0 && py < cy1)
        central = TRUE;
      for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
          int qx = (int) px + dx, qy = (int) py + dy;
          gsize q;
          if (qx < 0 || qy < 0 || qx >= (int) width || qy >= (int) height)
            continue;
          q = (gsize) qy * width + qx;
          if (dark[q] && label[q] < 0) {
            label[q] = n_labels;
            queue[tail++] = (guint32) q;
          }
        }
    }
    if (central && area > best_area) {
      best_area = area;
      best = n_labels;
      bx0 = x0;
      bx1 = x1;
      by0 = y0;
      by1 = y1;
    }
    n_labels++;
  }

  if (best >= 0) {
    guint pad = MAX (2u, height / 10);
    guint ty0 = by0 > pad ? by0 - pad : 0, ty1 = MIN (height - 1, by1 + pad);
    guint mid = (bx0 + bx1) / 2, half = MAX (1u, (bx1 - bx0 + 1) / 4);
    guint c0 = mid >= half ? mid - half : 0, c1 = MIN (bx1, mid + half);
    double sum_extent = 0;
    guint n_cols = 0;
    gsize teeth = 0;
    guint8 *inner = dark; /* reused: 1 = inner mouth (component or teeth) */

    for (gsize i = 0; i < npx; i++)
      inner[i] = label[i] == best;
    for (guint py = ty0; py <= ty1; py++)
      for (guint px = bx0; px <= bx1; px++) {
        gsize i = (gsize) py * width + px;
        float sat = saturation_byte (rgb + i * 3) / 255.f;
        if (!inner[i] && y[i] > params->teeth_luma * median &&
            sat < params->teeth_sat * median_sat) {
          inner[i] = 2;
          teeth++;
        }
      }
    for (guint px = c0; px <= c1; px++) {
      int top = -1, bottom = -1;
      for (guint py = ty0; py <= ty1; py++)
        if (inner[(gsize) py * width + px]) {
          if (top < 0)
            top = (int) py;
          bottom = (int) py;
        }
      if (top >= 0) {
        sum_extent += bottom - top + 1;
        n_cols++;
      }
    }
    g->opening = n_cols > 0 ? (float) (sum_extent / n_cols) : 0.f;
    g->width = (float) (bx1 - bx0 + 1);
    g->inner_area = (float) (best_area + teeth);
    g->teeth_area = (float) teeth;
  }

  g_free (y);
  g_free (dark);
  g_free (label);
  g_free (queue);
}
