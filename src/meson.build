# The library. Each folder lists its own sources; data flows io -> common -> metrics.
lib_sources = []
lib_extra_deps = [] # dependencies a folder adds (edit/: jansson and libpng when found)
have_edit_script = false
edit_script_deps = []
subdir('common')
subdir('decode')
if encoder
  subdir('io')
  subdir('metrics')
  subdir('encode')
  subdir('edit')
endif

lib_args = ['-DRPL_BUILDING_LIBRARY']
# zstd: decompression on the decoder side (MESH and HIER payloads), compression in encode/.
# threads: the encoder plans adaptive blocks on a second thread (encode/encoder.c).
lib_deps = [m_dep, zstd_dep] + lib_extra_deps
if encoder
  lib_deps += dependency('threads')
endif

# Everything in one static archive that the tests and fuzzers link (white-box access to
# internal functions), and the installed library built from the same objects.
ripple_static = static_library('ripple_static', lib_sources,
  include_directories: [incdir, srcdir], c_args: lib_args, dependencies: lib_deps,
  pic: true)

ripple_lib = library('ripple', objects: ripple_static.extract_all_objects(recursive: false),
  dependencies: lib_deps, version: meson.project_version(), install: not meson.is_subproject())

ripple_static_dep = declare_dependency(link_with: ripple_static, dependencies: lib_deps,
  include_directories: [incdir, srcdir])
