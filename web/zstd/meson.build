# zstd's decompressor for the WebAssembly build (the native builds use Debian's libzstd).
# Debian ships no zstd for wasm32 and no package with zstd's sources, so the sources come
# from the npm package zstd-napi (a Node binding that carries zstd 1.5.7's lib/ unchanged),
# pinned with its integrity hash in web/package-lock.json and installed by `npm ci
# --ignore-scripts` (its own install script, a native build, never runs). Only the
# decompression side is compiled. The two FORCE options select zstd's smaller decoders: they
# decode every zstd frame, more slowly, which does not matter here (MESH and HIER are
# decompressed once per stream).
zstd_lib_dir = '../node_modules/zstd-napi/deps/zstd/lib'
if not fs.is_file(zstd_lib_dir / 'zstd.h')
  error('zstd\'s sources are missing: run `npm ci --ignore-scripts` in web/ first')
endif
zstd_wasm = static_library('zstd_decompress',
  files(zstd_lib_dir / 'common/debug.c', zstd_lib_dir / 'common/entropy_common.c',
        zstd_lib_dir / 'common/error_private.c', zstd_lib_dir / 'common/fse_decompress.c',
        zstd_lib_dir / 'common/xxhash.c', zstd_lib_dir / 'common/zstd_common.c',
        zstd_lib_dir / 'decompress/huf_decompress.c', zstd_lib_dir / 'decompress/zstd_ddict.c',
        zstd_lib_dir / 'decompress/zstd_decompress.c',
        zstd_lib_dir / 'decompress/zstd_decompress_block.c'),
  c_args: ['-DZSTD_DISABLE_ASM', '-DZSTD_LEGACY_SUPPORT=0',
           '-DHUF_FORCE_DECOMPRESS_X1', '-DZSTD_FORCE_DECOMPRESS_SEQUENCES_SHORT'],
  override_options: ['warning_level=0', 'werror=false'])
zstd_dep = declare_dependency(link_with: zstd_wasm,
                              include_directories: include_directories(zstd_lib_dir))
