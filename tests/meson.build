# SPDX-License-Identifier: LGPL-2.1-or-later
# Lib tests use Debian's static Check. Element tests (tests/elements) must use
# gstcheck instead: libgstcheck bundles its own Check, and mixing both makes a
# test run zero checks (see ../shared/STYLE.md).
check_dep = dependency('check')

test_env = environment()
test_env.set('CK_DEFAULT_TIMEOUT', '120')
test_env.set('TH_SOURCE_DIR', meson.project_source_root())
test_env.set('TH_FIXTURES', meson.current_source_dir() / 'fixtures')
test_env.set('G_DEBUG', 'fatal-criticals')

# name : [sources, should_fail]
lib_tests = {
  'phoneme' : ['lib/test-phoneme.c'],
  'timing' : ['lib/test-timing.c'],
  # the compositor's pixel path and its rest mouth
  'warp' : ['lib/test-warp.c'],
  'blend' : ['lib/test-blend.c'],
  'patch-outline' : ['lib/test-patch-outline.c'],
  'color-match' : ['lib/test-color-match.c'],
  'rest-unit' : ['lib/test-rest-unit.c'],
  'cost' : ['lib/test-cost.c'],
  'viterbi' : ['lib/test-viterbi.c'],
  'metrics' : ['lib/test-metrics.c'],
  'db' : ['lib/test-db.c'],
  'outline' : ['lib/test-outline.c'],
  'jaw-warp' : ['lib/test-jaw-warp.c'],
  'eval' : ['lib/test-eval.c'],
  'pareto' : ['lib/test-pareto.c'],
  'trajectory' : ['lib/test-trajectory.c'],
  'realism' : ['lib/test-realism.c'],
  'atomic-file' : ['lib/test-atomic-file.c'],
  'hostile' : ['lib/test-hostile.c'],
}

foreach name, srcs : lib_tests
  exe = executable('test-' + name, srcs,
    dependencies : [th_dep, check_dep])
  test(name, exe, env : test_env, suite : 'lib', timeout : 300)
endforeach

# cloud TTS timings (Azure, ElevenLabs, Google); aligned inside the words where espeak-ng is
test_timing_vendors = executable('test-timing-vendors', 'lib/test-timing-vendors.c',
  dependencies : [th_dep, check_dep],
  c_args : espeak_dep.found() ? ['-DTH_HAVE_ALIGN'] : [])
test('timing-vendors', test_timing_vendors, env : test_env, suite : 'lib', timeout : 300)

# The synthetic speaker: coarticulation always; speech, rendering and the
# recording tool where espeak-ng, OSMesa and GStreamer are there.
synth_tests = {'coarticulation' : [['lib/test-coarticulation.c'], [th_dep]]}
if espeak_dep.found()
  synth_tests += {'tts' : [['lib/test-tts.c'], [th_dep]]}
  synth_tests += {'av-offset' : [['lib/test-av-offset.c'], [th_dep]]}
endif
if have_render and espeak_dep.found()
  synth_tests += {'synth' : [['lib/test-synth.c'], [th_render_dep]]}
endif
foreach name, spec : synth_tests
  exe = executable('test-' + name, spec[0], dependencies : spec[1] + [check_dep])
  test(name, exe, env : test_env, suite : 'lib', timeout : 300)
endforeach
if is_variable('th_record_synthetic')
  record_env = environment()
  record_env.set('CK_DEFAULT_TIMEOUT', '300')
  record_env.set('G_DEBUG', 'fatal-criticals')
  record_env.set('TH_RECORD_SYNTHETIC', th_record_synthetic.full_path())
  # The tool runs GStreamer and Mesa, whose one-time allocations LeakSanitizer
  # cannot tell from leaks with fast unwinding (and slow unwinding makes the
  # render crawl): leaks of the rendering code are checked by the synth test.
  record_env.set('ASAN_OPTIONS', 'detect_leaks=0:abort_on_error=1')
  exe = executable('test-record-synthetic', 'tools/test-record-synthetic.c',
    include_directories : include_directories('lib'),
    dependencies : [th_dep, check_dep])
  test('record-synthetic', exe, env : record_env, suite : 'tools', timeout : 600,
    depends : th_record_synthetic)
endif

# th-db end to end (make-random, info, verify, export, contact-sheet, bench, bad input)
test('th-db', find_program('tools/test-th-db.sh'), args : [th_db_exe], suite : 'tools',
  timeout : 120)

# th-train and th-eval end to end on random databases (same seed, resume, --store, bad input)
train_env = environment()
train_env.set('CK_DEFAULT_TIMEOUT', '300')
train_env.set('G_DEBUG', 'fatal-criticals')
train_env.set('TH_TRAIN', th_train_exe.full_path())
train_env.set('TH_EVAL', th_eval_exe.full_path())
exe = executable('test-train', 'tools/test-train.c',
  include_directories : include_directories('lib'),
  dependencies : [th_dep, check_dep])
test('train', exe, env : train_env, suite : 'tools', timeout : 600,
  depends : [th_train_exe, th_eval_exe])

# The analysis: PCA, mouth geometry and head-motion compensation (OpenCV), then
# th-build-db end to end on GRID clips (TH_GRID_DIR; skipped without them)
if have_mouth_track
  exe = executable('test-mouth', 'lib/test-mouth.c',
    dependencies : [th_mouth_track_dep, check_dep])
  test('mouth', exe, env : test_env, suite : 'lib', timeout : 300)
endif
# the 68-point landmarks (dlib): on the synthetic speaker where it renders, on a GRID
# frame where GStreamer decodes
if have_landmarks
  lm_deps = [th_mouth_track_dep, check_dep]
  lm_args = []
  if have_render and espeak_dep.found()
    lm_deps += th_render_dep
    lm_args += '-DTH_HAVE_RENDER=1'
  endif
  if is_variable('th_media_video_dep')
    lm_deps += th_media_video_dep
    lm_args += '-DTH_HAVE_MEDIA_VIDEO=1'
  endif
  exe = executable('test-landmarks', 'lib/test-landmarks.c',
    c_args : lm_args, dependencies : lm_deps)
  # the GRID frame is decoded by GStreamer, whose decoders keep allocations that
  # LeakSanitizer reports (as for the media test): leaks off, ASan errors still abort
  lm_env = environment()
  lm_env.set('CK_DEFAULT_TIMEOUT', '120')
  lm_env.set('G_DEBUG', 'fatal-criticals')
  lm_env.set('TH_SOURCE_DIR', meson.project_source_root())
  lm_env.set('TH_FIXTURES', meson.current_source_dir() / 'fixtures')
  lm_env.set('ASAN_OPTIONS', 'detect_leaks=0:abort_on_error=1')
  test('landmarks', exe, env : lm_env, suite : 'lib', timeout : 300)
  # th-build-db's steps run on the synthetic speaker rendered into memory (no GStreamer)
  if have_render and espeak_dep.found()
    exe = executable('test-analysis-build', 'lib/test-analysis-build.c',
      dependencies : [th_mouth_track_dep, th_render_dep, check_dep])
    test('analysis-build', exe, env : lm_env, suite : 'lib', timeout : 600)
  endif
  if espeak_dep.found()
    # the background track's choice over fake clips and a fake decoder
    exe = executable('test-analysis-background', 'lib/test-analysis-background.c',
      dependencies : [th_mouth_track_dep, check_dep])
    test('analysis-background', exe, env : test_env, suite : 'lib')
  endif
endif
if is_variable('th_build_db')
  build_db_env = environment()
  build_db_env.set('CK_DEFAULT_TIMEOUT', '600')
  build_db_env.set('G_DEBUG', 'fatal-criticals')
  build_db_env.set('TH_SOURCE_DIR', meson.project_source_root())
  build_db_env.set('TH_BUILD_DB', th_build_db.full_path())
  # th-build-db decodes with GStreamer (allocations kept: leaks off, errors abort)
  build_db_env.set('ASAN_OPTIONS', 'detect_leaks=0:abort_on_error=1')
  exe = executable('test-build-db', 'tools/test-build-db.c',
    include_directories : include_directories('lib'),
    dependencies : [th_mouth_track_dep, check_dep])
  test('build-db', exe, env : build_db_env, suite : 'tools', timeout : 900,
    depends : th_build_db)
endif

# The web Turing test's answer store (SQLite) and its table
if is_variable('th_turing_dep')
  exe = executable('test-turing', 'lib/test-turing.c',
    dependencies : [th_turing_dep, check_dep])
  test('turing', exe, env : test_env, suite : 'lib', timeout : 120)
endif

# Every source file carries the SPDX licence identifier (COPYING has the text)
test('spdx', find_program('tools/test-spdx.sh'), args : [meson.project_source_root()],
  suite : 'lib')

# Meant to fail: proves that the runner counts checks (a runner linked wrongly
# against two Check copies runs zero checks and "passes").
must_fail = executable('test-must-fail', 'lib/test-must-fail.c',
  dependencies : [th_dep, check_dep])
test('must-fail', must_fail, env : test_env, suite : 'lib', should_fail : true)

# Element tests: gstcheck only (it bundles Check), with a registry of their own.
if have_gst and gstcheck_dep.found()
  element_env = environment()
  # the system's plugins (fakesink, audioconvert ...) and ours from the build
  element_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', gst_dep.get_variable('pluginsdir'))
  element_env.set('GST_PLUGIN_PATH_1_0', plugin_dir)
  element_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'registry.bin')
  # Scan in-process: a sanitizer build's plugin cannot load into the scanner
  # helper. That loads every system plugin into the test, and many of them (v4l2's
  # udev monitor, OpenNI drivers ...) never free what they keep, so LeakSanitizer
  # stays off for element tests; ASan and UBSan errors still fail them, and the lib
  # tests keep leak detection for all of lib/.
  element_env.set('GST_REGISTRY_FORK', 'no')
  element_env.set('ASAN_OPTIONS', 'detect_leaks=0:abort_on_error=1:strict_string_checks=1')
  element_env.set('CK_DEFAULT_TIMEOUT', '300')
  element_env.set('TH_FIXTURES', meson.current_source_dir() / 'fixtures')
  element_env.set('G_DEBUG', 'fatal-criticals')
  # GStreamer's leaks tracer: a buffer, event, caps or element still alive when a test
  # ends fails it (gstcheck turns the tracer's warning into a failure); with
  # GST_DEBUG=GST_TRACER:7 it names them
  element_env.set('GST_TRACERS', 'leaks')

  element_tests = {
    'unitselect' : ['elements/unitselect.c'],
    'phonemesrc' : ['elements/phonemesrc.c'],
    'whole-utterances' : ['elements/whole-utterances.c'],
    'avsync' : ['elements/avsync.c'],
    'speakersrc' : ['elements/speakersrc.c'],
    'mouthcompositor' : ['elements/mouthcompositor.c'],
    'mouthcompositor-outline' : ['elements/mouthcompositor-outline.c'],
    'database-context' : ['elements/database-context.c'],
    'mp4opusfix' : ['elements/mp4opusfix.c'],
    # to NULL right after an error and at any moment while streaming, under a watchdog
    'shutdown' : ['elements/shutdown.c'],
    # the bin with audio-location while its state change goes slowly
    'talkinghead' : ['elements/talkinghead.c'],
  }
  foreach name, srcs : element_tests
    exe = executable('test-element-' + name, srcs,
      dependencies : [th_dep, gst_dep, gstcheck_dep, gstbase_dep, gstvideo_dep],
      c_args : ['-DGST_USE_UNSTABLE_API'])
    test(name, exe, env : element_env, suite : 'elements', timeout : 600,
      depends : gst_plugin)
  endforeach
endif

# Phoneme alignment: MFCC, DTW and TTS self-alignment (lib, needs espeak-ng); GRID
# clips through th-media-audio (GStreamer decoding, plain Check: no gstcheck here)
if espeak_dep.found()
  test_align = executable('test-align', 'lib/test-align.c',
    dependencies : [th_dep, check_dep])
  test('align', test_align, env : test_env, suite : 'lib', timeout : 300)
endif
if is_variable('th_media_audio_dep')
  test_align_grid = executable('test-align-grid', 'tools/test-align-grid.c',
    include_directories : include_directories('lib'),
    dependencies : [th_dep, th_media_audio_dep, check_dep])
  test('align-grid', test_align_grid, env : test_env, suite : 'tools', timeout : 600)
endif
if is_variable('th_media_audio_dep') and is_variable('th_media_video_dep')
  test_media = executable('test-media', 'tools/test-media.c',
    include_directories : include_directories('lib'),
    dependencies : [th_media_audio_dep, th_media_video_dep, gst_dep, check_dep])
  # GStreamer's system plugins (vp8enc, opusenc) keep allocations LeakSanitizer
  # reports: leaks off here, as for the element tests; ASan errors still abort
  media_env = environment()
  media_env.set('CK_DEFAULT_TIMEOUT', '120')
  media_env.set('G_DEBUG', 'fatal-criticals')
  media_env.set('ASAN_OPTIONS', 'detect_leaks=0:abort_on_error=1')
  test('media', test_media, env : media_env, suite : 'tools', timeout : 120)
endif

# The example pipelines (pipelines/*.sh, RTP on loopback) and th-say end to end, on a
# random database each test makes itself; th-avcheck measures the outputs
if is_variable('th_say') and is_variable('th_avcheck')
  # gst-launch-1.0 for the lines that expect an error (gst-launch-1.0 1.22 may miss
  # an error posted before its main loop runs and wait forever), and a shim that
  # starts every main loop late, to make that race happen every time
  th_test_launch = executable('th-test-launch', 'tools/th-test-launch.c',
    dependencies : [gst_dep])
  late_main_loop = shared_module('late-main-loop', 'tools/late-main-loop.c',
    dependencies : [cc.find_library('dl', required : false)])
  shell_env = environment()
  shell_env.set('GST_PLUGIN_PATH_1_0', plugin_dir)
  shell_env.set('GST_PLUGIN_PATH', plugin_dir)
  shell_env.set('TH_SOURCE_DIR', meson.project_source_root())
  # GStreamer and the system plugins keep what they allocate: no leak detection in
  # gst-launch-1.0 and th-say (the scripts preload the sanitizer runtime when needed)
  shell_env.set('ASAN_OPTIONS', 'detect_leaks=0:abort_on_error=1:verify_asan_link_order=0')
  test('pipelines', find_program('tools/test-pipelines.sh'),
    args : [meson.project_build_root(), meson.project_source_root()],
    env : shell_env, suite : 'pipelines', timeout : 180,
    depends : [gst_plugin, th_say, th_avcheck, th_db_exe], is_parallel : false)
  if is_variable('th_record_synthetic')
    # records and analyses three clips: 100 s on a quiet 2-core machine, 3 min and more
    # when it is shared
    test('avcheck', find_program('tools/test-avcheck.sh'), args : [meson.project_build_root()],
      env : shell_env, suite : 'tools', timeout : 600,
      depends : [gst_plugin, th_avcheck, th_db_exe, th_record_synthetic])
  endif
  # every gst-launch-1.0 example of the element docs, as written
  test('doc-examples', find_program('tools/test-doc-examples.sh'),
    args : [meson.project_build_root(), meson.project_source_root()],
    env : shell_env, suite : 'pipelines', timeout : 600,
    depends : [gst_plugin, th_say, th_avcheck, th_db_exe], is_parallel : false)
  test('th-say', find_program('tools/test-th-say.sh'),
    args : [meson.project_build_root(), meson.project_source_root()],
    env : shell_env, suite : 'tools', timeout : 180,
    depends : [gst_plugin, th_say, th_avcheck, th_db_exe, th_test_launch, late_main_loop])  # non-ASCII, languages, bad options; files as ffmpeg sees them, signals,
  # interrupts, the speech of another TTS (th-align made its timing)
  test('th-say-input', find_program('tools/test-th-say-input.sh'),
    args : [meson.project_build_root(), meson.project_source_root()],
    env : shell_env, suite : 'tools', timeout : 180,
    depends : [gst_plugin, th_say, th_avcheck, th_db_exe])
  # th-say's MP4 in headless Chromium (skips without chromium, chromium-driver, selenium)
  test('chromium-mp4', find_program('tools/test-chromium-mp4.sh'),
    args : [meson.project_build_root()],
    env : shell_env, suite : 'tools', timeout : 240, is_parallel : false,
    depends : [gst_plugin, th_say, th_db_exe])
  if is_variable('th_align_exe')
    test('th-say-files', find_program('tools/test-th-say-files.sh'),
      args : [meson.project_build_root(), meson.project_source_root()],
      env : shell_env, suite : 'tools', timeout : 300, is_parallel : false,
      depends : [gst_plugin, th_say, th_avcheck, th_db_exe, th_align_exe])
  endif
endif

# th-eval --video: GRID clips rendered through the elements and measured with dlib's
# landmarks against their recordings (TH_GRID_DIR; skipped without them)
if is_variable('th_build_db') and have_landmarks and is_variable('th_say')
  test('eval-video', find_program('tools/test-eval-video.sh'), args : [meson.project_build_root()],
    env : shell_env, suite : 'tools', timeout : 600,
    depends : [gst_plugin, th_build_db, th_eval_exe, th_db_exe])
endif

# th-serve: the live page in headless Chromium over WebRTC (skipped, 77, only without
# Chromium, chromedriver or Selenium)
if is_variable('th_serve') and is_variable('shell_env')
  serve_python = find_program('/usr/bin/python3', 'python3')
  # the security helpers alone: traversal, links out, constant-time compare, tokens
  test_serve_http_rules = executable('test-serve-http-rules',
    'tools/test-serve-http-rules.c', '../tools/th-serve-http.c',
    include_directories : include_directories('../tools'),
    dependencies : [soup_dep, gio_dep])
  test('serve-http-rules', test_serve_http_rules, suite : 'tools')
  # without a browser: command line, traversal, 413/411, Origin, the signalling and
  # its errors, --max-sessions, one mapped database, 100 connect/leave cycles
  test('serve-http', serve_python,
    args : [files('tools/test-serve-http.py'), meson.project_build_root()],
    env : shell_env, suite : 'tools', timeout : 180,
    depends : [gst_plugin, th_serve, th_db_exe] + th_serve_page_targets)
  # the Turing test: answers over HTTP, kill -9 and restart, token, traversal, bad sets
  # (the clip set is made once per build by th-serve --make-turing-set, from GRID or,
  # without it, the synthetic speaker: never skipped); then in headless Chromium
  if is_variable('th_turing_dep')
    turing_deps = [gst_plugin, th_serve, th_db_exe, th_say] + th_serve_page_targets
    if is_variable('th_record_synthetic')
      turing_deps += th_record_synthetic
    endif
    test('turing-http', serve_python,
      args : [files('tools/test-turing-http.py'), meson.project_build_root()],
      env : shell_env, suite : 'tools', timeout : 600, depends : turing_deps)
    test('turing-browser', serve_python,
      args : [files('tools/test-turing-browser.py'), meson.project_build_root()],
      env : shell_env, suite : 'tools', timeout : 600, is_parallel : false,
      depends : turing_deps)
  endif
  test('serve-live', serve_python,
    args : [files('tools/test-serve-live.py'), meson.project_build_root()],
    env : shell_env, suite : 'tools', timeout : 240, is_parallel : false,
    depends : [gst_plugin, th_serve, th_db_exe] + th_serve_page_targets)
endif
