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

subdir('lib')
subdir('tools')
if get_option('tests').allowed()
  subdir('tests')
endif
