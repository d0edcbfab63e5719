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

# Pyramid: hierarchy build, operators, analysis and synthesis throughput (bench_pyramid ANIM).
if encoder
  bench_pyramid = executable('bench_pyramid', 'bench_pyramid.c', dependencies: ripple_static_dep)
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
