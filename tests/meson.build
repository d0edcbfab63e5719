# Test suites: one cmocka program per module, run with the TAP protocol so meson counts every
# case (CMOCKA_MESSAGE_OUTPUT=TAP). Tests that need ../shared/data skip cleanly without it.
shared_data = meson.project_source_root() / '..' / 'shared' / 'data'
test_env = ['CMOCKA_MESSAGE_OUTPUT=TAP', 'RPL_SHARED_DATA=' + shared_data,
            'RPL_TEST_TMP=' + meson.current_build_dir() / 'tmp',
            'RPL_GOLDEN_DIR=' + meson.current_source_dir() / 'golden',
            'RPL_SHARED_REPRO=' + meson.project_source_root() / '..' / 'shared' / 'repro',
            'RPL_FUZZ_CORPUS=' + meson.project_source_root() / 'fuzz' / 'corpus',
            'LSAN_OPTIONS=suppressions=' + meson.current_source_dir() / 'lsan.supp']

synth_lib = static_library('synth', 'synth.c', 'support.c', dependencies: ripple_static_dep)
synth_dep = declare_dependency(link_with: synth_lib, include_directories: include_directories('.'),
                               dependencies: ripple_static_dep)

make_example_exe = executable('make_example', 'make_example.c', dependencies: synth_dep)
# Hash of the pyramid's results: equal across optimisation levels (.ci/run compares builds).
pyramid_hash_exe = executable('pyramid_hash', 'pyramid_hash.c', dependencies: synth_dep)

# Every public header compiles alone, as C11 and as C++ (dav1d's 'headers' suite): the build
# itself is the check, so a header that stops being self-contained breaks `meson compile`.
have_cpp = add_languages('cpp', required: false, native: false)
header_srcs_c = []
header_srcs_cpp = []
foreach h : ['common', 'version', 'mesh', 'io', 'metrics', 'decoder', 'encoder', 'edit',
           'ripple']
  header_srcs_c += configure_file(output: 'header_' + h + '.c',
    configuration: {'H': h}, input: 'header_check.c.in')
  header_srcs_cpp += configure_file(output: 'header_' + h + '.cpp',
    configuration: {'H': h}, input: 'header_check.c.in')
endforeach
static_library('header_check_c', header_srcs_c, include_directories: incdir,
               c_args: ['-std=c11', '-pedantic-errors'])
if have_cpp
  static_library('header_check_cpp', header_srcs_cpp, include_directories: incdir)
endif

if tests_on
  suites = [
    # name, timeout (s)
    ['test_common', 30],
    ['test_params', 60],
    ['test_container', 240],
    ['test_topology', 60],
    ['test_hierarchy', 120],
    ['test_transition', 120],
    ['test_adapt', 300],
    ['test_relax', 60],
    ['test_pyramid', 600],
    ['test_kernels', 120],
    ['test_range', 120],
    ['test_payload', 60],
    ['test_meshcode', 120],
    ['test_io', 120],
    ['test_metrics', 60],
    ['test_cli', 120],
    ['test_cli_robust', 300],
    ['test_cli_sideinfo', 120],
    ['test_cli_level', 120],
    ['test_cli_rd', 180],
    ['test_codec', 900],
    ['test_decoder_alloc', 300],
    ['test_sizes', 300],
    ['test_allocator', 300],
    ['test_decoder_errors', 300],
    ['test_decoder_prepare', 120],
    ['test_ratecontrol', 120],
    ['test_encode_range', 60],
    ['test_shared_data', 600],
    ['test_edit', 120],
    ['test_mutation', 600],
  ]
  if have_edit_script # the public editing API with its scripts
    suites += [['test_edit_api', 60]]
  endif
  # Suites with more than their own file: the counting allocator, the fuzzers' stream repair.
  suite_extra = {'test_mutation': files('alloc_count.c')}
  suite_inc = {'test_mutation': include_directories('../fuzz')}
  # Minutes under a sanitizer at -O0 (test_codec's every prefix and flip, test_pyramid's shared
  # sequences): also in suite 'heavy', which .ci/run runs under one of its two sanitizer builds.
  heavy = ['test_codec', 'test_pyramid']
  # the programs the suites run: ripple, and ripple-edit that `ripple edit` runs
  cli_exes = []
  if get_option('cli')
    cli_exes = [ripple_exe] + (have_edit_script ? [ripple_edit_exe] : [])
    test_env += 'RPL_RIPPLE=' + ripple_exe.full_path()
    test_env += 'RPL_HAVE_PLOT=' + (have_plot ? '1' : '0')
  endif
  # cmocka's skipped cases as meson counts skips (tap_skip.sh says why).
  tap_skip = find_program('bash')
  tap_skip_sh = files('tap_skip.sh')
  foreach s : suites
    if s[0].startswith('test_cli') and not get_option('cli')
      continue
    endif
    if fs.is_file(s[0] + '.c')
      exe = executable(s[0], s[0] + '.c', suite_extra.get(s[0], []),
                       include_directories: suite_inc.get(s[0], []),
                       dependencies: [synth_dep, cmocka_dep, m_dep] +
                       (s[0].startswith('test_edit') ? edit_script_deps : []))
      test(s[0], tap_skip, args: [tap_skip_sh, exe.full_path()], protocol: 'tap',
           env: test_env, timeout: s[1], workdir: meson.current_build_dir(),
           suite: heavy.contains(s[0]) ? ['unit', 'heavy'] : 'unit',
           depends: [exe] + cli_exes)
    endif
  endforeach
endif

# The licence meson.build declares is the one in LICENSE.
if tests_on
  test('license', find_program('sh'),
       args: [files('check_license.sh'), meson.project_source_root()], suite: 'unit')
endif

# The progress bar's line (cli/progress.c, compiled in: the CLI's modules are no library).
if tests_on and get_option('cli')
  test('test_progress', executable('test_progress', 'test_progress.c', '../cli/progress.c',
                                   include_directories: include_directories('../cli'),
                                   dependencies: [cmocka_dep]),
       protocol: 'tap', env: test_env, timeout: 30, suite: 'unit')
endif

# The plot module (cli/plot.c) when cairo was found.
if tests_on and get_option('cli') and have_plot
  test('test_plot', executable('test_plot', 'test_plot.c',
                               dependencies: [synth_dep, cmocka_dep, plot_dep, m_dep]),
       protocol: 'tap', env: test_env, timeout: 60, workdir: meson.current_build_dir(),
       suite: 'unit')
endif

# Symbols are hidden by default: the shared library exports the public API and nothing else.
nm = find_program('nm', required: false)
if tests_on and nm.found() and not get_option('b_sanitize').contains('address')
  test('exports', find_program('sh'),
       args: [files('check_exports.sh'), ripple_lib.full_path(),
              meson.project_source_root() / 'include'],
       depends: ripple_lib, suite: 'unit')
  # ripple-edit uses the library as any program would: every rpl_ function it calls comes
  # from the shared library, none is linked into it.
  if get_option('cli') and have_edit_script
    test('edit_links_shared', find_program('sh'),
         args: [files('check_uses_shared.sh'), ripple_edit_exe.full_path(), ripple_lib.full_path()],
         depends: [ripple_edit_exe, ripple_lib], suite: 'unit')
  endif
endif

# The Python package (python/): built with pip into a venv in the build folder, its pytest
# suite run against this build's ripple program (ripple.metrics must equal ripple eval
# --json). Not in sanitizer builds: the package builds its own copy of the library.
pymod = import('python')
test_py = pymod.find_installation(required: false)
if (tests_on and get_option('cli') and have_edit_script and test_py.found() and
    get_option('b_sanitize') == 'none')
  test('python', find_program('sh'),
       args: [files('../python/run_tests.sh'), test_py.full_path(),
              meson.project_source_root(), meson.current_build_dir() / 'python'],
       env: test_env, timeout: 900, suite: 'python', is_parallel: false,
       depends: [ripple_exe, ripple_edit_exe])
endif

# ripple edit end to end (only when it is built: jansson and libpng found).
if tests_on and get_option('cli') and have_edit_script
  test('test_cli_edit', executable('test_cli_edit', 'test_cli_edit.c',
                                   dependencies: [synth_dep, cmocka_dep, m_dep]),
       protocol: 'tap', env: test_env, timeout: 120, workdir: meson.current_build_dir(),
       suite: 'unit', depends: [ripple_exe, ripple_edit_exe])
  # ... and docs/params.md the encoder's table of bounds (param_table prints it)
  param_table_exe = executable('param_table', 'param_table.c', dependencies: ripple_dep)
  test('doc_defaults', find_program('sh'),
       args: [files('check_doc_defaults.sh'), ripple_edit_exe.full_path(),
              meson.project_source_root() / 'docs' / 'editing.md',
              param_table_exe.full_path(), meson.project_source_root() / 'docs' / 'params.md'],
       suite: 'unit', depends: [ripple_edit_exe, param_table_exe])
endif
