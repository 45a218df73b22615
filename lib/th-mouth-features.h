/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-mouth-features.h: visual features of normalized mouth images: texture
 * parameters by principal component analysis, and geometry measured from the
 * image (mouth opening, width, inner mouth area, teeth area). Plain C.
 */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_MOUTH_FEATURES_ERROR (th_mouth_features_error_quark ())
GQuark th_mouth_features_error_quark (void);

typedef enum {
  TH_MOUTH_FEATURES_ERROR_INVALID,  /* no samples, a bad dimension or fraction */
  TH_MOUTH_FEATURES_ERROR_TOO_LARGE, /* min (samples, dimension) past TH_PCA_MAX_SIZE */
} ThMouthFeaturesError;

/* ---- PCA --------------------------------------------------------------- */

/* The eigen decomposition runs on a min (n, dim) square matrix (the covariance,
 * or the Gram matrix of the samples when there are fewer samples than dimensions):
 * at most this size (a few seconds of O(size^3)). */
#define TH_PCA_MAX_SIZE 3000

typedef struct {
  guint dim;              /* input dimension */
  guint n_components;     /* K kept */
  float *mean;            /* dim */
  float *components;      /* K x dim, row-major, orthonormal rows */
  double *variances;      /* K eigenvalues (variance along each component), descending */
  double total_variance;  /* trace of the covariance: the sum over all components */
  double kept;            /* sum of the K variances / total_variance */
} ThPca;

/* Fits a PCA to N samples of DIM floats (DATA row-major; sample i at data + i * dim)
 * and keeps the fewest components whose variance reaches MIN_VARIANCE (a fraction
 * in (0, 1]) of the total, at most MAX_COMPONENTS (0 = no limit). The covariance is
 * the population one (divided by n). Runs on N_THREADS threads (0 = 1). */
ThPca *th_pca_fit (const float *data, gsize n, guint dim, double min_variance,
                   guint max_components, guint n_threads, GError **error);
void th_pca_free (ThPca *pca);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThPca, th_pca_free)

/* COEFFS[k] = component_k . (X - mean), k < n_components. */
void th_pca_project (const ThPca *pca, const float *x, float *coeffs);
/* X = mean + sum_k COEFFS[k] component_k. */
void th_pca_reconstruct (const ThPca *pca, const float *coeffs, float *x);

/* The symmetric eigen decomposition the PCA uses (Householder tridiagonalisation
 * and implicit QL, as EISPACK tred2/tql2): A is N x N row-major, symmetric; on
 * return EIGENVALUES holds N values descending and VECTORS (N x N, may be A
 * itself) the unit eigenvectors as rows. */
void th_symmetric_eigen (const double *a, guint n, double *eigenvalues, double *vectors);

/* The texture vector of a mouth image the PCA is fitted on: luma (Rec. 601) box-
 * filtered by FACTOR in each direction, so W/FACTOR x H/FACTOR values. */
guint th_mouth_texture_dim (guint width, guint height, guint factor);
void th_mouth_texture_vector (const guint8 *rgb, guint width, guint height, guint factor,
                              float *out);

/* ---- geometry ---------------------------------------------------------- */

typedef struct {
  float opening;     /* vertical extent of the inner mouth, pixels of the mouth image */
  float width;       /* horizontal extent of the dark mouth region (the lip line when closed) */
  float inner_area;  /* pixels of the inner mouth: dark cavity plus teeth */
  float teeth_area;  /* pixels of teeth: bright, low-saturation pixels inside the mouth */
} ThMouthGeometry;

typedef struct {
  /* a pixel darker than DARK x the image's median luma is inner mouth (cavity, shadow) */
  float dark;
  /* teeth: luma above TEETH_LUMA x the median luma and saturation (max-min)/max below
   * TEETH_SAT x the median saturation (teeth are less saturated than lips and skin) */
  float teeth_luma;
  float teeth_sat;
} ThMouthGeometryParams;

/* dark 0.6, teeth_luma 0.7, teeth_sat 0.8 */
void th_mouth_geometry_params_init (ThMouthGeometryParams *params);

/* Measures the geometry of a normalized mouth image (RGB, WIDTH x HEIGHT, mouth in
 * the middle): the inner mouth is the dark connected region nearest the centre,
 * teeth the bright unsaturated pixels between its top and bottom rows (and a few
 * rows beyond), the opening the mean vertical extent (dark plus teeth) of the
 * middle half of its columns. All zero when no dark region lies near the centre.
 * PARAMS NULL = defaults. */
void th_mouth_geometry_measure (const guint8 *rgb, guint width, guint height,
                                const ThMouthGeometryParams *params, ThMouthGeometry *geometry);

G_END_DECLS
