# SPDX-License-Identifier: LGPL-2.1-or-later
# The talkinghead GStreamer plugin: one element per gst<element>.c/.h.
plugin_sources = files(
  'plugin.c',
  'gstphonemesrc.c',
  'gstunitselect.c',
  'gstavsync.c',
  'gsttalkinghead.c',
  'gstthplacementmeta.c',
  'gstthdatabase.c',
  'gstspeakersrc.c',
  'gstmouthcompositor.c',
  'gstmp4opusfix.c',
)

gst_plugin = shared_module('gsttalkinghead', plugin_sources,
  c_args : ['-DHAVE_CONFIG_H'],
  include_directories : config_inc,
  dependencies : [th_dep, gst_dep, gstbase_dep, gstaudio_dep, gstvideo_dep],
  install : true,
  install_dir : get_option('libdir') / 'gstreamer-1.0')

plugin_dir = meson.current_build_dir()
