# The program links the library's static archive: subcommands such as `pyramid` use internal
# modules (hierarchy, pyramid) that the shared library does not export.
# Plots (plot.c) need cairo; without it `ripple rd --plot` says so. plot_dep (when found) is
# for other programs that draw rate-distortion curves (bench/).
cairo_dep = dependency('cairo', required: get_option('plot'))
have_plot = cairo_dep.found()
cli_plot = []
if have_plot
  plot_lib = static_library('rpl_plot', 'plot.c', dependencies: [cairo_dep, ripple_static_dep, m_dep])
  plot_dep = declare_dependency(link_with: plot_lib, include_directories: include_directories('.'),
                                compile_args: '-DRPL_HAVE_PLOT=1', dependencies: cairo_dep)
  cli_plot = [plot_dep]
endif
# `ripple edit` needs the edit-script archive (jansson, libpng; src/edit/meson.build).
cli_edit = have_edit_script ? files('cmd_edit.c') : []
ripple_exe = executable('ripple',
  'main.c', 'options.c', 'progress.c', 'json.c',
  'cmd_info.c', 'stream_info.c', 'cmd_convert.c', 'cmd_eval.c', 'cmd_pyramid.c',
  'cmd_encode.c', 'encode_opts.c', 'cmd_decode.c', 'stream_read.c', 'inputs.c', 'cmd_rd.c', cli_edit,
  dependencies: [ripple_static_dep, m_dep] + cli_plot + edit_script_deps,
  install: true)
