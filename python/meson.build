# The Python package: ripple._core (the C extension) and the typed ripple package.
project('ripple-python', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>=1.0.0',
  default_options: ['c_std=c11', 'warning_level=2', 'buildtype=release', 'b_ndebug=if-release'])

py = import('python').find_installation(pure: false)

# The C library from the repository, as a static archive linked into the extension (a
# wheel carries no separate libripple.so); without its program, tests and benchmarks.
ripple_proj = subproject('ripple', default_options: ['cli=false', 'tests=disabled',
                                                     'plot=disabled', 'edit=enabled'])
ripple_dep = ripple_proj.get_variable('ripple_static_public_dep')

incdir_numpy = run_command(py, ['-c', 'import numpy; print(numpy.get_include())'],
                           check: true).stdout().strip()
numpy_dep = declare_dependency(include_directories: include_directories(incdir_numpy))

py.extension_module('_core', 'src/ripple/_core.c',
  dependencies: [ripple_dep, numpy_dep, py.dependency()],
  c_args: ['-ffp-contract=off', '-fno-fast-math'],
  install: true, subdir: 'ripple')

py.install_sources('src/ripple/__init__.py', 'src/ripple/_errors.py', 'src/ripple/_core.pyi',
                   'src/ripple/py.typed', subdir: 'ripple')
