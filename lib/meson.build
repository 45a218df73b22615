# libtalkinghead: the algorithms, plain C + GLib (no GStreamer here).
lib_sources = files(
  'th-phoneme.c',
  'th-cost.c',
  'th-units.c',
  'th-candidates.c',
  'th-viterbi.c',
  'th-search.c',
  'th-metrics.c',
  'th-units-random.c',
  'th-units-open.c',
  # timing sequences: core, one file per format, the reader table
  'th-timing.c',
  'th-timing-textgrid.c',
  'th-timing-htk.c',
  'th-timing-polly.c',
  'th-timing-festival.c',
  'th-timing-grid.c',
  'th-timing-json.c',
  'th-timing-readers.c',
)

lib_deps = [glib_dep, json_dep, m_dep]

th_lib = static_library('talkinghead', lib_sources,
  dependencies : lib_deps,
  include_directories : config_inc,
  # the search's inner loops gain 10-15% from -O3 (th-bench)
  override_options : ['optimization=3'],
  # position-independent so the GStreamer plugin (a shared module) can link it
  pic : true)

th_dep = declare_dependency(link_with : th_lib,
  include_directories : include_directories('.'),
  dependencies : lib_deps)
