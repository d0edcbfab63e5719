# Editing (docs/editing.md): edit sets, the edit engine (filters, constraints, basis smoothing),
# pyramid providers. Uses analysis (encode/), so it is part of the encoder-side library.
lib_sources += files(
  'edit_set.c',
  'engine.c',
  'keys.c',
  'provider.c',
  'region.c',
)
# Edit scripts (JSON, jansson) and PNG images (libpng): a separate archive, so the library
# itself needs neither. The CLI's `ripple edit` and the script tests link it.
jansson_dep = dependency('jansson', required: get_option('edit'))
libpng_dep = dependency('libpng', required: get_option('edit'))
have_edit_script = jansson_dep.found() and libpng_dep.found()
edit_script_deps = []
if have_edit_script
  edit_script_lib = static_library('rpl_edit_script', 'script.c', 'png_image.c',
    include_directories: [incdir, srcdir], dependencies: [jansson_dep, libpng_dep, m_dep])
  edit_script_deps = [declare_dependency(link_with: edit_script_lib,
    compile_args: '-DRPL_HAVE_EDIT_SCRIPT=1', dependencies: [jansson_dep, libpng_dep])]
endif
