/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-timing-vendor-json.h: JSON access shared by the readers of cloud TTS timing
 * responses (Azure, ElevenLabs, Google): errors in TH_TIMING_ERROR, member names
 * matched as each vendor's SDKs spell them. Private to lib/.
 */
#pragma once

#include <json-glib/json-glib.h>

#include "th-timing.h"

G_BEGIN_DECLS

/* The root node of the LEN bytes of DATA (UTF-8 and strict JSON checked, see
 * th_timing_check_json; lines counted from FIRST_LINE), owned by the caller; a
 * syntax error is TH_TIMING_ERROR_PARSE naming the line and column. */
JsonNode *th_vendor_json_parse (const char *data, gsize len, guint first_line, GError **error);

/* OBJ's member NAME, matched ignoring case and underscores ("AudioOffset",
 * "audioOffset" and "audio_offset" are one name); NULL when absent or null. */
JsonNode *th_vendor_json_member (JsonObject *obj, const char *name);

/* Whether NODE is a JSON number (integer or not); its value in *VALUE. */
gboolean th_vendor_json_number (JsonNode *node, double *value);
/* Whether NODE is a JSON integer; its value in *VALUE. */
gboolean th_vendor_json_int (JsonNode *node, gint64 *value);
/* NODE's string, or NULL when it is no string. */
const char *th_vendor_json_string (JsonNode *node);

/* Whether the first LIMIT bytes of DATA (all of it when LIMIT is 0) contain NEEDLE
 * (ASCII, compared ignoring case), for the probes. */
gboolean th_vendor_json_contains (const char *data, gsize len, gsize limit, const char *needle);
/* The first byte of DATA that is not white space, or '\0'. */
char th_vendor_json_first_char (const char *data, gsize len);

G_END_DECLS
