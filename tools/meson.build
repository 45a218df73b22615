# SPDX-License-Identifier: LGPL-2.1-or-later
# Command-line programs on top of lib/.
if get_option('bench').allowed()
  th_bench = executable('th-bench', 'th-bench.c',
    dependencies : th_dep,
    install : true)
  benchmark('unit-selection', th_bench, args : ['--sizes', '1000,10000', '--utterances', '10'],
    timeout : 600)
endif

# th-record-synthetic: the synthetic speaker (OSMesa renderer, espeak-ng, GStreamer encoders)
if have_render and espeak_dep.found() and have_gst
  gstapp_dep = dependency('gstreamer-app-1.0', version : gst_req)
  corpus_res = import('gnome').compile_resources('th-corpus-resources',
    'th-corpus.gresource.xml',
    source_dir : meson.project_source_root() / 'data',
    c_name : 'th_corpus')
  th_record_synthetic = executable('th-record-synthetic',
    'th-record-synthetic.c', 'th-corpus.c', 'th-mkv-writer.c', corpus_res,
    dependencies : [th_render_dep, gst_dep, gstapp_dep, gio_dep],
    install : true)
endif

# th-media-audio: the audio track of any recording (GStreamer), for th-align and the
# analysis; th-align: phoneme alignment of a transcript to a recording
if have_gst and espeak_dep.found()
  th_media_audio_deps = [gst_dep, gstaudio_dep,
    dependency('gstreamer-app-1.0', version : gst_req), glib_dep]
  th_media_audio_lib = static_library('th-media-audio', 'th-media-audio.c',
    dependencies : th_media_audio_deps)
  th_media_audio_dep = declare_dependency(link_with : th_media_audio_lib,
    include_directories : include_directories('.'),
    dependencies : th_media_audio_deps)
  th_align_exe = executable('th-align', 'th-align.c',
    dependencies : [th_dep, th_media_audio_dep],
    install : true)
endif

# th-say: the main command, text in, talking-head video out (espeak-ng for the
# voices it checks, th-align for --audio with --transcript)
if have_gst and espeak_dep.found()
  th_say = executable('th-say', 'th-say.c', 'th-own-plugins.c', 'th-say-speaker.c', 'th-say-input.c',
    'th-say-pipeline.c', 'th-say-run.c', 'th-say-mp4.c',
    dependencies : [th_dep, th_media_audio_dep, gst_dep, gio_dep],
    install : true)
endif

# th-bench-select: unitselect's figures on a speaker database (held-out sentences)
if have_gst and get_option('bench').allowed()
  th_bench_select = executable('th-bench-select', 'th-bench-select.c',
    dependencies : [th_dep, gst_dep],
    install : true)
endif

# th-db: looking inside a speaker database (info, verify, export, contact sheet, bench)
th_db_exe = executable('th-db', 'th-db.c', 'th-db-png.c',
  dependencies : [th_dep, dependency('libpng')],
  install : true)

# th-build-db: the analysis, recordings -> speaker database (GStreamer decoding,
# OpenCV face finding and head-motion compensation, th-align for word timings)
if have_gst and espeak_dep.found() and have_mouth_track
  th_media_video_lib = static_library('th-media-video', 'th-media-video.c',
    dependencies : [gst_dep, gstvideo_dep, dependency('gstreamer-app-1.0', version : gst_req)])
  th_media_video_dep = declare_dependency(link_with : th_media_video_lib,
    include_directories : include_directories('.'),
    dependencies : [gst_dep, gstvideo_dep])
  # the steps are lib/th-analysis-build.h's: the tool reads options, hands in the
  # decoders (th-analysis-media.c) and reports
  th_build_db = executable('th-build-db', 'th-build-db.c', 'th-build-db-report.c',
    'th-analysis-media.c',
    dependencies : [th_mouth_track_dep, th_media_video_dep, th_media_audio_dep, json_dep,
                    dependency('libpng')],
    install : true)
endif

# th-bench-compositor: mouthcompositor alone at 1280x720 on one core against
# GStreamer's compositor overlaying a patch of the same size
if have_gst and get_option('bench').allowed()
  th_bench_compositor = executable('th-bench-compositor', 'th-bench-compositor.c',
    dependencies : [th_dep, gst_dep],
    install : true)
  benchmark('compositor', th_bench_compositor, args : ['--frames', '300'],
    env : {'GST_PLUGIN_PATH_1_0' : plugin_dir},
    depends : gst_plugin, timeout : 600)
  # th-bench-sharpness: mouth/cheek Laplacian variance of the composited frames
  # against the recording's, per kernel and detail matching (a database file)
  th_bench_sharpness = executable('th-bench-sharpness', 'th-bench-sharpness.c', 'th-db-png.c',
    dependencies : [th_dep, gst_dep, gstvideo_dep, dependency('libpng'),
      dependency('gstreamer-app-1.0', version : gst_req)],
    install : true)
endif

# th-eval: FIDM of unit selection on held-out sentences; th-train: Pareto optimization
# of the weights (both plot with th-plot on th-db-png's PNG writer and font)
# --video (realism on the rendered frames) where GStreamer and dlib's landmarks are there
th_eval_sources = ['th-eval.c', 'th-plot.c', 'th-db-png.c']
th_eval_deps = [th_dep, dependency('libpng')]
th_eval_args = []
if is_variable('th_media_video_dep') and have_landmarks
  th_eval_sources += ['th-eval-video.c', 'th-eval-render.c', 'th-eval-measure.c',
    'th-own-plugins.c']
  th_eval_deps += [th_media_video_dep, th_mouth_track_dep, json_dep]
  th_eval_args += ['-DTH_HAVE_EVAL_VIDEO']
endif
th_eval_exe = executable('th-eval', th_eval_sources,
  dependencies : th_eval_deps,
  c_args : th_eval_args,
  install : true)
th_train_exe = executable('th-train', 'th-train.c', 'th-plot.c', 'th-db-png.c',
  dependencies : [th_dep, dependency('libpng')],
  install : true)

# th-avcheck: the acceptance checks measured on an output file (durations, A/V offset
# from mouth opening against the audio envelope, closed mouth on /p b m/)
if is_variable('th_media_video_dep') and espeak_dep.found()
  th_avcheck = executable('th-avcheck', 'th-avcheck.c', 'th-avcheck-mouth.c', 'th-plot.c',
    'th-db-png.c',
    dependencies : [th_mouth_track_dep, th_media_video_dep, th_media_audio_dep, json_dep,
                    dependency('libpng')],
    install : true)
endif

# th-soak: the live head for minutes: RSS over time and the A/V end difference (benchmark)
if have_gst and get_option('bench').allowed()
  th_soak = executable('th-soak', 'th-soak.c',
    dependencies : [gst_dep, dependency('gstreamer-app-1.0', version : gst_req)],
    install : true)
endif

# th-bench-live: live latency from "say" to the first speaking frame at the sink
if have_gst and get_option('bench').allowed()
  th_bench_live = executable('th-bench-live', 'th-bench-live.c',
    dependencies : [th_dep, gst_dep, dependency('gstreamer-app-1.0', version : gst_req)],
    install : true)
endif

# th-serve: the talking head in a web browser over WebRTC (libsoup 3, webrtcbin),
# and the web Turing test (SQLite) where its sources are there
soup_dep = dependency('libsoup-3.0', required : false)
gstwebrtc_dep = dependency('gstreamer-webrtc-1.0', version : gst_req, required : false)
gstsdp_dep = dependency('gstreamer-sdp-1.0', version : gst_req, required : false)
gstrtp_dep = dependency('gstreamer-rtp-1.0', version : gst_req, required : false)
if have_gst and espeak_dep.found() and soup_dep.found() and gstwebrtc_dep.found() and gstsdp_dep.found() and gstrtp_dep.found()
  th_serve_data_dir = get_option('prefix') / get_option('datadir') / 'talkinghead' / 'serve'
  th_serve_sources = ['th-serve.c', 'th-serve-http.c', 'th-serve-session.c',
    'th-own-plugins.c', 'th-say-input.c', 'th-say-speaker.c']
  th_serve_deps = [th_dep, th_media_audio_dep, gst_dep, gio_dep, json_dep, soup_dep,
    gstwebrtc_dep, gstsdp_dep, gstrtp_dep]
  th_serve_args = ['-DTH_SERVE_DATA_DIR="@0@"'.format(th_serve_data_dir)]
  # the Turing test (tools/th-serve-turing*.c) when its sources and SQLite are there
  if fs.exists('th-serve-turing.c') and is_variable('th_turing_dep')
    th_serve_sources += ['th-serve-turing.c', 'th-serve-turing-manifest.c',
      'th-serve-turing-results.c', 'th-serve-turing-set.c', 'th-turing-transcode.c']
    th_serve_deps += [th_turing_dep]
    th_serve_args += ['-DTH_SERVE_HAVE_TURING']
  endif
  # libsoup's pkg-config asks for --export-dynamic; the plugin, which has its own copy
  # of libtalkinghead, would then bind to ours (ASan: an ODR violation)
  th_serve = executable('th-serve', th_serve_sources,
    dependencies : th_serve_deps,
    c_args : th_serve_args,
    link_args : cc.get_supported_link_arguments('-Wl,--exclude-libs,ALL'),
    include_directories : config_inc,
    install : true)
  # the pages, scripts and styles, served from build/tools/serve (nothing from a CDN)
  subdir('serve')
endif

# bench-say.sh: th-say against x264 encoding its own frames alone, with the CPU of each
# stage; at the default speaker's 640x480 and with synthetic speakers of 1280x720 and
# 1920x1080 (made once into the speaker cache)
if is_variable('th_say') and is_variable('th_record_synthetic') and is_variable('th_build_db') and get_option('bench').allowed()
  bench_say = find_program('bench-say.sh')
  foreach size : ['', '1280x720', '1920x1080']
    benchmark('say' + (size == '' ? '' : '-' + size), bench_say,
      args : [meson.project_build_root()] + (size == '' ? [] : ['--size', size]) + ['--runs', '3'],
      depends : [th_say, th_record_synthetic, th_build_db, gst_plugin], timeout : 3600)
  endforeach
endif
