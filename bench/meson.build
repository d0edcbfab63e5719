# Speed benchmarks (they read files, so they need the encoder-side library).
# `meson test -C BUILD --benchmark` times the topology build on the largest shared mesh when
# ../shared/data is there; run bench_topology by hand on any OBJ / PC2 / MDD.
if encoder
  bench_topology = executable('bench_topology', 'bench_topology.c',
    dependencies: ripple_static_dep)

  bench_mesh = meson.project_source_root() / '..' / 'shared' / 'data' / 'horse-gallop' / 'mesh.obj'
  if fs.is_file(bench_mesh)
    benchmark('topology', bench_topology, args: [bench_mesh, '200'])
  endif
endif

# Decoder throughput on .rpl streams as an engine pushes them (bench_decode [--reps N]
# [--push BYTES] [--normals] [--json] STREAM.rpl...; the decoder alone: also in decoder-only
# builds). bench/decode_instructions.py runs it under callgrind.
bench_decode = executable('bench_decode', 'bench_decode.c', dependencies: [ripple_static_dep, m_dep])

# Context maps of the window coefficients measured offline on the decoder's dump of a
# measurement build (-Dc_args=-DRPL_WIN_DUMP; winctx_measure [-w] DUMP...: docs/results.md
# "Context modelling of the window coefficients"). Built here so that it follows rcmodel.h.
winctx_measure = executable('winctx_measure', 'winctx_measure.c',
  dependencies: [ripple_static_dep, m_dep])

# Pyramid: hierarchy build, operators, analysis and synthesis throughput (bench_pyramid ANIM).
if encoder
  bench_pyramid = executable('bench_pyramid', 'bench_pyramid.c', dependencies: ripple_static_dep)
endif

# Editing: one frame's edit set applied (target < 16 ms at 10k vertices), per-frame pyramids,
# basis smoothing (bench_edit [ANIM] [REPS]; no ANIM: a 10201-vertex grid).
if encoder
  bench_edit = executable('bench_edit', 'bench_edit.c', dependencies: synth_dep)
  benchmark('edit', bench_edit, args: ['-', '30'])
endif

# Range coder vs zstd on synthetic coefficient-like symbols (bench_range [N] [REPS]).
if encoder
  bench_range = executable('bench_range', 'bench_range.c',
    dependencies: [ripple_static_dep, zstd_dep, m_dep])
endif

# A first rate estimate of the static-hierarchy codec (proto_rate ANIM [STEP...]).
if encoder
  proto_rate = executable('proto_rate', 'proto_rate.c', dependencies: ripple_static_dep)
endif

# Codec speed (encode / decode vertex-frames per second) and decoder memory
# (bench_codec ANIM [STEP] [KEYINT] [REPEATS]).
if encoder
  bench_codec = executable('bench_codec', 'bench_codec.c', dependencies: ripple_static_dep)
endif

# The range coder against zstd on the codec's real residuals (bench_symbols ANIM [STEP]).
if encoder
  bench_symbols = executable('bench_symbols', 'bench_symbols.c',
    dependencies: [ripple_static_dep, zstd_dep, m_dep])
endif

# ripple against its peers, in one process (bench_peers DATA_DIR -o OUT; `meson compile -C
# BUILD bench-peers` runs it on ../shared/data). Draco (C++) and meshoptimizer are optional:
# without one, its peers are skipped. Not in libFuzzer builds (clang-instrumented C linked by
# the C++ linker of the Draco adapter).
if encoder and not fuzz
  peers_src = files('bench_peers.c', 'peers/common.c', 'peers/front.c', 'peers/heap.c',
                    'peers/peer_draco.c', 'peers/peer_meshopt.c', 'peers/peer_qdz.c',
                    'peers/peer_ripple.c')
  peers_deps = [ripple_static_dep, zstd_dep, m_dep]
  peers_args = []
  # Debian 12 ships meshoptimizer without a pkg-config file (a CMake config only): look for
  # the library and its header directly, so configuring needs no CMake.
  meshopt_dep = cc.find_library('meshoptimizer', has_headers: ['meshoptimizer.h'], required: false)
  if meshopt_dep.found()
    peers_deps += meshopt_dep
    peers_args += '-DBP_HAVE_MESHOPT'
  endif
  draco_dep = dependency('draco', required: false)
  have_bench_cpp = draco_dep.found() and add_languages('cpp', required: false, native: false)
  if have_bench_cpp
    peers_src += files('peers/draco_peer.cc')
    peers_deps += draco_dep
    peers_args += '-DBP_HAVE_DRACO'
  endif
  # Decoder memory: every malloc / free of the statically linked ripple goes through
  # peers/heap.c (ld --wrap).
  heap_wrap = ['-Wl,--wrap=malloc', '-Wl,--wrap=calloc', '-Wl,--wrap=realloc', '-Wl,--wrap=free']
  peers_link = []
  if cc.has_multi_link_arguments(heap_wrap) and cc.has_function('malloc_usable_size', prefix: '#include <malloc.h>')
    peers_link = heap_wrap
    peers_args += '-DBP_HAVE_HEAP'
  endif
  # Rate-distortion PNGs through cli/plot (cairo) when the CLI declared plot_dep.
  if is_variable('plot_dep')
    peers_deps += get_variable('plot_dep')
  endif
  summary({'Draco (libdraco-dev)': have_bench_cpp, 'meshoptimizer (libmeshoptimizer-dev)': meshopt_dep.found(),
           'decoder heap (ld --wrap)': peers_link.length() > 0}, section: 'bench_peers')
  bench_peers = executable('bench_peers', peers_src, dependencies: peers_deps,
    c_args: peers_args, cpp_args: peers_args + ['-std=c++17'], link_args: peers_link,
    override_options: ['cpp_std=c++17'])
  # The decoder as an engine component: throughput beside meshopt and Draco, frame times,
  # seeking, heap against the estimate, level of detail (bench_decoder DATA_DIR [-o OUT.md];
  # `meson compile -C BUILD bench-decoder` runs it on ../shared/data).
  bench_decoder = executable('bench_decoder', 'bench_decoder.c', 'peers/common.c',
    'peers/heap.c', 'peers/peer_draco.c', 'peers/peer_meshopt.c',
    have_bench_cpp ? files('peers/draco_peer.cc') : [],
    dependencies: peers_deps, c_args: peers_args, cpp_args: peers_args + ['-std=c++17'],
    link_args: peers_link, override_options: ['cpp_std=c++17'])
  run_target('bench-decoder', command: [bench_decoder,
    meson.project_source_root() / '..' / 'shared' / 'data', '-o',
    meson.project_build_root() / 'bench-decoder.md'])
  # The smoke test: a small synthetic animation through every peer (no ../shared needed).
  test('bench_peers_synthetic', bench_peers,
       args: ['--synthetic', '--quick', '--reps', '1', '--zstd-level', '3', '-o',
              meson.current_build_dir() / 'bench-peers-smoke'],
       suite: 'bench', timeout: 120,
       # the RD plot goes through cairo: fontconfig's process-lifetime caches (tests/lsan.supp)
       env: ['LSAN_OPTIONS=suppressions=' + meson.project_source_root() / 'tests' / 'lsan.supp'])
  if tests_on
    test('bench_front', executable('test_bench_front', 'peers/test_front.c', 'peers/front.c',
                                   dependencies: [cmocka_dep, m_dep]),
         protocol: 'tap', env: ['CMOCKA_MESSAGE_OUTPUT=TAP'], suite: 'bench')
  endif
  # Side information: MESH and HIER against meshopt's index codec and Draco's edgebreaker
  # (bench_mesh DATA_DIR; docs/results.md, "Side information").
  mesh_src = files('bench_mesh.c')
  if have_bench_cpp
    mesh_src += files('peers/draco_peer.cc')
  endif
  bench_mesh = executable('bench_mesh', mesh_src, dependencies: peers_deps,
    c_args: peers_args, cpp_args: peers_args + ['-std=c++17'],
    override_options: ['cpp_std=c++17'])
  run_target('bench-peers', command: [bench_peers,
    meson.project_source_root() / '..' / 'shared' / 'data', '-o',
    meson.project_build_root() / 'bench-out'])
endif

# Static against time-varying hierarchies at equal error (bench_blocks ANIM [CONFIG...]).
if encoder
  bench_blocks = executable('bench_blocks', 'bench_blocks.c',
    dependencies: [ripple_static_dep, m_dep])
  # What the coefficient rate depends on: quadric error against rate proxies, static against
  # adapted hierarchy (bench_fit ANIM [EVERY [REL_STEP]]).
  bench_fit = executable('bench_fit', 'bench_fit.c', dependencies: [ripple_static_dep, m_dep])
  # The static hierarchy's depth against the rate, and what the coarsest positions cost
  # (bench_hier ANIM [--steps ...] [--coarse] [CONFIG...]).
  bench_hier = executable('bench_hier', 'bench_hier.c', dependencies: [ripple_static_dep, m_dep])
endif

# Hierarchy adaptation: per-frame improve time, operations, error (bench_adapt ANIM [FRAMES]
# [TELEPORT] [REPEATS]).
if encoder
  bench_adapt = executable('bench_adapt', 'bench_adapt.c', dependencies: ripple_static_dep)
endif

# Iterations for σ's interpolation system against its Gauss-Seidel sweeps, open loop: the
# distance to the fixed point and the prediction error per cost (bench_krylov [--every K]
# [--ref N] [--only LIST] ANIM; docs/results.md "Fewer passes to the same fixed point").
if encoder
  bench_krylov = executable('bench_krylov', 'bench_krylov.c',
    dependencies: [ripple_static_dep, m_dep])
  # Its self-check (its sweeps are the library's σ, its fixed point one) on the smallest
  # shared sequence's first frame, when ../shared/data is there.
  krylov_anim = meson.project_source_root() / '..' / 'shared' / 'data' / 'walking-cat' / 'anim.pc2'
  if fs.is_file(krylov_anim)
    test('bench_krylov_selfcheck', bench_krylov,
         args: ['--every', '100000', '--only', 'gs', krylov_anim], suite: 'bench', timeout: 120)
  endif
endif
