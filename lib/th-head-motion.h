/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-head-motion.h: natural idle motion of the synthetic speaker: small smooth
 * head rotations and shifts, brow movement and blinks, all from a seed. */
#pragma once

#include <glib.h>

#include "th-head-render.h"

G_BEGIN_DECLS

typedef struct _ThHeadMotion ThHeadMotion;

/* Motion for a take of DURATION ns, the same for the same SEED. */
ThHeadMotion *th_head_motion_new (guint64 seed, gint64 duration);
void th_head_motion_free (ThHeadMotion *motion);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThHeadMotion, th_head_motion_free)

/* The pose, blink (0 open .. 1 closed) and brow raise at time T (ns). */
void th_head_motion_at (const ThHeadMotion *motion, gint64 t, ThHeadPose *pose,
                        float *blink, float *brow);

G_END_DECLS
