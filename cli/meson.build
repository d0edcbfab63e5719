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
ripple_exe = executable('ripple',
  'main.c', 'options.c', 'progress.c', 'json.c', 'subprogram.c',
  'cmd_info.c', 'stream_info.c', 'cmd_convert.c', 'cmd_eval.c', 'cmd_pyramid.c',
  'cmd_encode.c', 'encode_opts.c', 'cmd_decode.c', 'level_mesh.c', 'stream_read.c',
  'stream_walk.c', 'inputs.c', 'cmd_rd.c', 'rd_codec.c',
  dependencies: [ripple_static_dep, m_dep] + cli_plot + edit_script_deps,
  install: true)
# `ripple edit` is the program ripple-edit (run by ripple, cli/subprogram.c), built as any
# user of the library would build it: the public headers alone (include/, no src/) and the
# shared library, so every CLI module it shares with ripple (options, progress, json,
# encode_opts, stream_read, inputs) is on the public API too; stream_walk (the container
# walk of ripple info and partial decodes) is not, and stays ripple's. It needs the library's
# edit scripts (jansson, libpng).
if have_edit_script
  ripple_edit_exe = executable('ripple-edit',
    'cmd_edit.c', 'options.c', 'progress.c', 'json.c', 'encode_opts.c', 'stream_read.c',
    'inputs.c',
    dependencies: [ripple_dep, m_dep] + edit_script_deps, install: true)
endif
