/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-fuzz.h: what every fuzz target shares. A target defines LLVMFuzzerTestOneInput;
 * libFuzzer (clang) or standalone-main.c (any compiler: replays files) calls it. */
#pragma once

#include <glib.h>
#include <stdint.h>
#include <stdio.h>

int LLVMFuzzerTestOneInput (const uint8_t *data, size_t size);

/* Criticals (a g_return_if_fail that fired) are findings: fatal. */
static inline void
th_fuzz_init (void)
{
  static gboolean done;
  if (!done) {
    g_log_set_always_fatal (G_LOG_FATAL_MASK | G_LOG_LEVEL_CRITICAL);
    done = TRUE;
  }
}
