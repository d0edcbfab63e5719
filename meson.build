project('ripple', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>=1.0.0',
  default_options: ['c_std=c11', 'warning_level=3', 'buildtype=debugoptimized',
                    'b_ndebug=if-release'])

cc = meson.get_compiler('c')
fs = import('fs')

# The version has one source: include/ripple/version.h.
foreach part : ['MAJOR', 'MINOR', 'PATCH']
  v = cc.get_define('RPL_VERSION_' + part, prefix: '#include "include/ripple/version.h"',
                    include_directories: include_directories('.'))
  assert(v != '', 'version.h defines RPL_VERSION_' + part)
endforeach

# Decoded positions must be bit-identical across optimisation levels and compilers: no FMA
# contraction, never -ffast-math (DESIGN.md, decoder replicability rule 4).
add_project_arguments(cc.get_supported_arguments([
    '-ffp-contract=off', '-fno-fast-math', '-fvisibility=hidden',
    '-Werror=vla', '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes',
    '-Wno-unused-parameter', '-D_POSIX_C_SOURCE=200809L', '-D_DEFAULT_SOURCE']),
  language: 'c')

# The synthesis kernels' vector versions (src/common/kernels.h): on by default, chosen at run
# time; off, the C reference alone (the same decoded bits).
if not get_option('vector_kernels')
  add_project_arguments('-DRPL_NO_VECTOR_KERNELS', language: 'c')
endif

fuzz = get_option('fuzz')
if fuzz
  if cc.get_id() != 'clang'
    error('-Dfuzz=true needs clang (CC=clang meson setup ...)')
  endif
  # Instrument the whole project, not only the targets.
  add_project_arguments('-fsanitize=fuzzer-no-link', language: 'c')
endif

m_dep = cc.find_library('m', required: false)
encoder = get_option('encoder')
if host_machine.system() == 'emscripten'
  subdir('web/zstd') # the decoder in WebAssembly (web/emscripten.cross): zstd from sources
else
  zstd_dep = dependency('libzstd', version: '>=1.4.0')
endif

incdir = include_directories('include')
srcdir = include_directories('src')

subdir('src')

# As a subproject (the Python package, python/) nothing is installed: the extension links
# the static archive (ripple_static_public_dep) and a wheel holds only the package.
subproject_build = meson.is_subproject()
if not subproject_build
  install_subdir('include/ripple', install_dir: get_option('includedir'),
                 exclude_files: encoder ? [] : ['io.h', 'metrics.h', 'ripple.h', 'encoder.h',
                                                   'edit.h'])
  pkg = import('pkgconfig')
  pkg.generate(ripple_lib, name: 'ripple', filebase: 'ripple',
               description: 'Deforming-mesh animation compression and editing')
endif

ripple_dep = declare_dependency(link_with: ripple_lib, include_directories: incdir)
meson.override_dependency('ripple', ripple_dep)
# The same library as the static archive, seen through the public headers only.
ripple_static_public_dep = declare_dependency(link_with: ripple_static,
                                              dependencies: lib_deps, include_directories: incdir)

if get_option('cli') and encoder
  subdir('cli')
endif

cmocka_dep = dependency('cmocka', required: get_option('tests'))
tests_on = cmocka_dep.found()
if encoder and not subproject_build
  # synthetic animations, the example generator, header checks and (with cmocka) the suites
  subdir('tests')
endif
if not subproject_build
  subdir('fuzz')
endif

if get_option('cli') and encoder
  # The README's main job: `meson compile -C build demo`.
  run_target('demo', command: [find_program('sh'), files('cli/demo.sh'), ripple_exe,
                               make_example_exe, meson.current_build_dir() / 'example'])
endif
if not subproject_build
  subdir('bench')
endif
if not subproject_build
  # The decoder in WebAssembly, its JavaScript module, the player page and their tests.
  subdir('web')
endif
