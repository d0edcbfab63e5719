ripple_exe = executable('ripple',
  'main.c', 'options.c', 'progress.c', 'json.c',
  'cmd_info.c', 'cmd_convert.c', 'cmd_eval.c',
  include_directories: incdir, link_with: ripple_lib, dependencies: m_dep,
  install: true)
