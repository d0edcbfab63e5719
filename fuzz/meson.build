# Fuzz targets for the io parsers and the .rpl container. With -Dfuzz=true (clang) each is a
# libFuzzer binary; in other builds with tests, replay_<target> runs the checked-in corpus
# through the same code as `meson test --suite fuzz-regress`.
fuzz_targets = ['obj', 'pc2', 'mdd', 'container', 'mesh_payload', 'hier_payload', 'range',
                'decode', 'decode_stream', 'roundtrip']
# Targets that need only the decoder-side library also build with -Dencoder=false.
decoder_fuzz_targets = ['container']
# roundtrip builds its animations with the tests' synthetic shapes.
fuzz_extra = {'roundtrip': files('../tests/synth.c')}
fuzz_inc = include_directories('../tests')
foreach t : fuzz_targets
  if encoder or decoder_fuzz_targets.contains(t)
    extra = fuzz_extra.get(t, [])
    if fuzz
      executable('fuzz_' + t, 'fuzz_' + t + '.c', extra, include_directories: fuzz_inc,
                 dependencies: [ripple_static_dep, m_dep], link_args: '-fsanitize=fuzzer',
                 c_args: '-DRPL_LIBFUZZER')
    elif tests_on
      exe = executable('replay_fuzz_' + t, 'fuzz_' + t + '.c', 'replay_main.c', extra,
                       include_directories: fuzz_inc, dependencies: [ripple_static_dep, m_dep])
      test('fuzz-regress-' + t, exe, args: [meson.current_source_dir() / 'corpus' / t],
           suite: 'fuzz-regress')
    endif
  endif
endforeach

# Edit scripts (hostile JSON), when `ripple edit` is built (jansson and libpng found).
if encoder and have_edit_script
  if fuzz
    executable('fuzz_edit_script', 'fuzz_edit_script.c', '../tests/synth.c',
               include_directories: fuzz_inc, link_args: '-fsanitize=fuzzer',
               dependencies: [ripple_static_dep, m_dep] + edit_script_deps)
  elif tests_on
    test('fuzz-regress-edit_script',
         executable('replay_fuzz_edit_script', 'fuzz_edit_script.c', 'replay_main.c',
                    '../tests/synth.c', include_directories: fuzz_inc,
                    dependencies: [ripple_static_dep, m_dep] + edit_script_deps),
         args: [meson.current_source_dir() / 'corpus' / 'edit_script'], suite: 'fuzz-regress')
  endif
endif

# The decoder targets' seed corpus writer (run by hand after a format change; see the file).
if encoder and tests_on
  executable('make_decode_corpus', 'make_decode_corpus.c',
    '../tests/synth.c', include_directories: include_directories('../tests'),
    dependencies: [ripple_static_dep, m_dep, zstd_dep])
  executable('make_payload_corpus', 'make_payload_corpus.c',
    '../tests/synth.c', include_directories: include_directories('../tests'),
    dependencies: [ripple_static_dep, m_dep])
endif
