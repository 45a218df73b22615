/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-synth-version.h: the version of what a synthetic recording holds. Bumped
 * when rendering or labelling changes (2: articulation taken at frame middles; 3:
 * frames labelled at their middles), so that cached
 * recordings, and the default speaker built from them, are made again. A header of
 * its own, so that th-say can name the cached speaker without linking the renderer. */
#pragma once

#define TH_SYNTH_MODEL_VERSION 3
