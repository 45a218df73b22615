# SPDX-License-Identifier: LGPL-2.1-or-later
# Shared by the example pipelines: where the elements and the speaker are.
#   TH_DATABASE   the speaker database (default: the embedded default speaker)
#   TH_BUILD      the build folder (default: build/ of this checkout)
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${TH_BUILD:-$top/build}
export GST_PLUGIN_PATH="$build/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
database=${TH_DATABASE:-$("$build/tools/th-say" --default-speaker)}
