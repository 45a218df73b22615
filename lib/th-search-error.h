/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-search-error.h: errors of the unit-selection search. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

#define TH_SEARCH_ERROR (th_search_error_quark ())
GQuark th_search_error_quark (void);

typedef enum {
  TH_SEARCH_ERROR_PARAMS,     /* cost parameters out of range */
  TH_SEARCH_ERROR_NO_UNITS,   /* the table has no unit to choose from */
} ThSearchError;

G_END_DECLS
