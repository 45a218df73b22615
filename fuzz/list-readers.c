/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* list-readers.c: prints the library's timing reader names, one a line (scripts/fuzz.sh
 * checks that each has a fuzz target). */
#include <stdio.h>

#include "th-timing.h"

int
main (void)
{
  for (const ThTimingReader *const *r = th_timing_readers (); *r != NULL; r++)
    printf ("%s\n", (*r)->name);
  return 0;
}
