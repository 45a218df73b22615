/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-json-number.h: a member whose number may be missing: NAN (no data) is null
 * in JSON, which has no NaN. Shared by the tools that write reports. */
#pragma once

#include <json-glib/json-glib.h>
#include <math.h>

static inline void
th_json_add_number (JsonBuilder *b, const char *name, double v)
{
  json_builder_set_member_name (b, name);
  if (isfinite (v))
    json_builder_add_double_value (b, v);
  else
    json_builder_add_null_value (b);
}
