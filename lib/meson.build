# SPDX-License-Identifier: LGPL-2.1-or-later
# libtalkinghead: the algorithms, plain C + GLib (no GStreamer here).
lib_sources = files(
  'th-phoneme.c',
  'th-cost.c',
  'th-units.c',
  'th-candidates.c',
  'th-candidates-index.c',
  'th-trajectory.c',
  'th-viterbi.c',
  'th-search.c',
  'th-metrics.c',
  'th-av-offset.c',
  'th-stream.c',
  'th-units-random.c',
  'th-units-open.c',
  'th-default-speaker.c',
  # timing sequences: core, one file per format, the reader table
  'th-timing.c',
  'th-timing-textgrid.c',
  'th-timing-htk.c',
  'th-timing-polly.c',
  'th-timing-festival.c',
  'th-timing-grid.c',
  'th-timing-json.c',
  'th-timing-json-check.c',
  'th-timing-vendor-json.c',
  'th-timing-azure.c',
  'th-timing-elevenlabs.c',
  'th-timing-google.c',
  'th-timing-readers.c',
  # the recordings folder of the analysis and the aligner
  'th-recordings.c',
)

lib_deps = [glib_dep, json_dep, m_dep]

# articulator trajectories (the synthetic speaker); espeak-ng text to speech
lib_sources += files('th-coarticulation.c')
if espeak_dep.found()
  lib_sources += files('th-tts.c')
  lib_deps += espeak_dep
endif

# phoneme alignment: spectral features and warping; the aligner itself needs espeak-ng
lib_sources += files('th-mfcc.c', 'th-dtw.c')
if espeak_dep.found()
  lib_sources += files('th-align.c')
endif

# the speaker database file: reader, writer, image coding, random databases
zlib_dep = dependency('zlib')
lib_sources += files('th-db.c', 'th-db-access.c', 'th-db-writer.c', 'th-db-store.c', 'th-db-file.c',
  'th-db-image.c', 'th-db-random.c')

# writing a file so that it is either complete or absent (temporary + rename)
lib_sources += files('th-atomic-file.c')

# mp4mux 1.22's Opus header (dOps) rewritten as the spec has it, in a file or a moov box
lib_sources += files('th-mp4-opus.c')
lib_deps += zlib_dep
# the images' inflate through libdeflate where it is found (twice zlib's speed)
libdeflate_dep = dependency('libdeflate', required : false)
if libdeflate_dep.found()
  lib_deps += libdeflate_dep
  lib_c_args = ['-DTH_HAVE_LIBDEFLATE=1']
else
  lib_c_args = []
endif

# mouth features of the analysis: PCA texture parameters, measured geometry
lib_sources += files('th-mouth-features.c')

# the compositor's pixel path over planes (mouthcompositor maps its frames into
# them): mask, warp, colour space, colour and detail matching, blend; the rest mouth
lib_sources += files('th-patch.c', 'th-outline.c', 'th-jaw-warp.c', 'th-warp.c', 'th-color.c', 'th-color-match.c',
  'th-sharpness.c', 'th-blend.c', 'th-rest-unit.c')

# training and evaluation: FIDM on held-out sentences, Pareto optimization of the weights
lib_sources += files('th-eval.c', 'th-pareto.c')

# realism measured on output video frames, and the machine Turing test's classifier
lib_sources += files('th-realism.c', 'th-classifier.c')

th_lib = static_library('talkinghead', lib_sources,
  dependencies : lib_deps,
  c_args : lib_c_args,
  include_directories : config_inc,
  # the search's inner loops gain 10-15% from -O3 (th-bench)
  override_options : ['optimization=3'],
  # position-independent so the GStreamer plugin (a shared module) can link it
  pic : true)

th_dep = declare_dependency(link_with : th_lib,
  include_directories : include_directories('.'),
  dependencies : lib_deps)

# The synthetic speaker's renderer: offscreen OpenGL (OSMesa). Apart from
# libtalkinghead so that only what renders links Mesa.
osmesa_dep = dependency('osmesa', required : get_option('osmesa'))
png_dep = dependency('libpng', required : get_option('osmesa'))
have_render = osmesa_dep.found() and png_dep.found()
if have_render
  th_render_lib = static_library('talkinghead-render',
    files('th-head-model.c', 'th-head-render.c', 'th-head-motion.c', 'th-image.c')
      + (espeak_dep.found() ? files('th-synth-take.c') : []),
    dependencies : [th_dep, osmesa_dep, png_dep],
    include_directories : config_inc)
  th_render_dep = declare_dependency(link_with : th_render_lib,
    dependencies : [th_dep, osmesa_dep, png_dep])
endif

# Face finding, head-motion compensation and mouth extraction (OpenCV, C++ behind
# th-mouth-track.h). Apart from libtalkinghead so that only the analysis links OpenCV.
# The 68-point landmarks (dlib, th-landmarks.h) join it where dlib is found.
have_mouth_track = opencv_dep.found()
have_landmarks = have_mouth_track and dlib_dep.found()
if have_mouth_track
  # with the analysis steps of th-build-db on top (th-analysis.h)
  th_mouth_track_lib = static_library('talkinghead-mouth-track', 'th-mouth-track.cpp',
    have_landmarks ? files('th-landmarks.cpp') : [],
    'th-analysis-track.c', 'th-analysis-rest.c', 'th-analysis-truth.c',
    # the run over a recordings folder (th-build-db's steps): it aligns with espeak-ng
    espeak_dep.found() ? files('th-analysis-build.c', 'th-analysis-timing.c',
      'th-analysis-reference.c', 'th-analysis-clips.c', 'th-analysis-background.c', 'th-analysis-features.c',
      'th-analysis-write.c') : [],
    c_args : have_landmarks ? ['-DTH_HAVE_LANDMARKS=1'] : [],
    dependencies : [glib_dep, opencv_dep, dlib_dep, lib_deps],
    include_directories : config_inc,
    override_options : ['optimization=3'])
  th_mouth_track_dep = declare_dependency(link_with : th_mouth_track_lib,
    include_directories : include_directories('.'),
    compile_args : have_landmarks ? ['-DTH_HAVE_LANDMARKS=1'] : [],
    dependencies : [th_dep, opencv_dep, dlib_dep])
endif

# The web Turing test's answers (SQLite) and its table (th-serve /turing). Apart from
# libtalkinghead so that only what stores answers links SQLite.
sqlite_dep = dependency('sqlite3', required : false)
if sqlite_dep.found()
  th_turing_lib = static_library('talkinghead-turing', 'th-turing-store.c', 'th-turing-stats.c',
    dependencies : [th_dep, sqlite_dep],
    include_directories : config_inc)
  th_turing_dep = declare_dependency(link_with : th_turing_lib,
    dependencies : [th_dep, sqlite_dep])
endif
