# Editing (docs/editing.md; the public API is include/ripple/edit.h): edit sets, the edit
# engine (filters, constraints, basis smoothing), pyramid providers, authoring, the public
# editor and blocks. Uses analysis and the block planner (encode/), so it is part of the
# encoder-side library.
lib_sources += files(
  'author.c',
  'blocks.c',
  'edit_set.c',
  'editor.c',
  'engine.c',
  'keys.c',
  'provider.c',
  'region.c',
)
# Edit scripts (JSON, jansson) and PNG images (libpng) when both are found; without them the
# library's script and PNG functions return RPL_ERR_UNSUPPORTED (script_none.c) and
# `ripple edit` is not built.
jansson_dep = dependency('jansson', required: get_option('edit'))
libpng_dep = dependency('libpng', required: get_option('edit'))
have_edit_script = jansson_dep.found() and libpng_dep.found()
if have_edit_script
  lib_sources += files('script.c', 'png_image.c')
  lib_extra_deps += [jansson_dep, libpng_dep]
else
  lib_sources += files('script_none.c')
endif
# What programs that need the scripts (ripple edit, the script tests and fuzzers) compile
# with: RPL_HAVE_EDIT_SCRIPT says the library has them.
edit_script_deps = have_edit_script ? [declare_dependency(
  compile_args: '-DRPL_HAVE_EDIT_SCRIPT=1')] : []
