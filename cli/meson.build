# The program links the library's static archive: subcommands such as `pyramid` use internal
# modules (hierarchy, pyramid) that the shared library does not export.
ripple_exe = executable('ripple',
  'main.c', 'options.c', 'progress.c', 'json.c',
  'cmd_info.c', 'stream_info.c', 'cmd_convert.c', 'cmd_eval.c', 'cmd_pyramid.c',
  'cmd_encode.c', 'cmd_decode.c',
  dependencies: [ripple_static_dep, m_dep],
  install: true)
