# SPDX-License-Identifier: LGPL-2.1-or-later
project('talkinghead', ['c', 'cpp'],
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0.0',
  default_options : [
    'c_std=gnu11',
    'cpp_std=c++17',
    'warning_level=2',
    'buildtype=debugoptimized',
  ])

cc = meson.get_compiler('c')
fs = import('fs')

# Warnings beyond warning_level=2, added where the compiler knows them.
warning_flags = [
  '-Wmissing-prototypes',
  '-Wstrict-prototypes',
  '-Wshadow',
  '-Wpointer-arith',
  '-Wformat=2',
  '-Wno-unused-parameter',
  '-Wno-missing-field-initializers',
  '-Wdeclaration-after-statement',
]
add_project_arguments(cc.get_supported_arguments(warning_flags), language : 'c')
add_project_arguments('-DG_LOG_USE_STRUCTURED=1', language : ['c', 'cpp'])

glib_dep = dependency('glib-2.0', version : '>= 2.74')
gio_dep = dependency('gio-2.0', version : '>= 2.74')
json_dep = dependency('json-glib-1.0')
m_dep = cc.find_library('m', required : false)

conf = configuration_data()
conf.set_quoted('PACKAGE', meson.project_name())
conf.set_quoted('VERSION', meson.project_version())
conf.set_quoted('GST_PACKAGE_NAME', 'talkinghead')
conf.set_quoted('GST_PACKAGE_ORIGIN', 'https://example.org/talkinghead')
conf.set_quoted('GST_LICENSE', 'LGPL')
conf.set_quoted('TH_SOURCE_DIR', meson.project_source_root())
configure_file(output : 'config.h', configuration : conf)
config_inc = include_directories('.')

gst_req = '>= 1.22'
gst_dep = dependency('gstreamer-1.0', version : gst_req, required : get_option('gstreamer'))
gstbase_dep = dependency('gstreamer-base-1.0', version : gst_req, required : get_option('gstreamer'))
gstaudio_dep = dependency('gstreamer-audio-1.0', version : gst_req, required : get_option('gstreamer'))
gstvideo_dep = dependency('gstreamer-video-1.0', version : gst_req, required : get_option('gstreamer'))
gstcheck_dep = dependency('gstreamer-check-1.0', version : gst_req, required : false)
espeak_dep = dependency('espeak-ng', required : get_option('espeak'))
have_gst = gst_dep.found() and gstbase_dep.found() and gstaudio_dep.found() and gstvideo_dep.found()

# OpenCV (C++ only, behind lib/th-mouth-track.h): face finding and head-motion
# compensation of the analysis. Debian's split packages (libopencv-core-dev ...)
# ship no opencv4.pc: then the libraries and /usr/include/opencv4 are looked up.
opencv_dep = dependency('opencv4', required : false)
if get_option('opencv').disabled()
  opencv_dep = dependency('', required : false)
elif not opencv_dep.found()
  cxx = meson.get_compiler('cpp')
  opencv_libs = []
  foreach name : ['opencv_core', 'opencv_imgproc', 'opencv_video', 'opencv_objdetect']
    opencv_libs += cxx.find_library(name, required : get_option('opencv'))
  endforeach
  opencv_inc_dir = '/usr/include/opencv4'
  opencv_ok = cxx.has_header('opencv2/video/tracking.hpp',
    args : ['-I' + opencv_inc_dir], required : get_option('opencv'))
  foreach l : opencv_libs
    opencv_ok = opencv_ok and l.found()
  endforeach
  if opencv_ok
    opencv_dep = declare_dependency(dependencies : opencv_libs,
      compile_args : ['-isystem' + opencv_inc_dir])
  endif
endif

# dlib (C++ only, behind lib/th-landmarks.h): the 68-point face landmarks of the
# analysis. dlib-1.pc names development links of BLAS/LAPACK that Debian's runtime
# packages lack, so the library is looked up and BLAS/LAPACK linked by full path.
dlib_dep = dependency('', required : false)
if not get_option('dlib').disabled() and opencv_dep.found()
  cxx = meson.get_compiler('cpp')
  dlib_lib = cxx.find_library('dlib', required : get_option('dlib'))
  dlib_extra = []
  foreach so : ['liblapack.so.3', 'libblas.so.3']
    found = ''
    foreach d : ['/usr/lib/x86_64-linux-gnu', '/usr/lib/aarch64-linux-gnu', '/usr/lib64',
                 '/usr/lib']
      if found == '' and fs.exists(d / so)
        found = d / so
      endif
    endforeach
    if found != ''
      dlib_extra += [found]
    endif
  endforeach
  dlib_ok = dlib_lib.found() and dlib_extra.length() == 2 and cxx.has_header(
    'dlib/image_processing/shape_predictor.h', required : get_option('dlib'))
  if dlib_ok
    dlib_dep = declare_dependency(dependencies : [dlib_lib, dependency('threads')],
      link_args : dlib_extra)
  endif
endif

subdir('lib')
if have_gst
  subdir('plugins')
endif
subdir('tools')
if get_option('tests').allowed()
  subdir('tests')
endif
if get_option('fuzz').enabled()
  subdir('fuzz')
endif
