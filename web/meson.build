# ripple on the web (web/README.md): the decoder-side library in WebAssembly, the JavaScript
# module over it (web/ripple.js), the player page (web/player/) and their tests.

if host_machine.system() == 'emscripten'
  # The cross build (web/emscripten.cross, -Dencoder=false): ripple.wasm is the decoder-side
  # library plus ripple_wasm.c's exports, built standalone (no emscripten JavaScript runtime:
  # ripple.js instantiates it, in a browser or in node). Its one import is
  # env.emscripten_notify_memory_growth.
  executable('ripple', 'ripple_wasm.c', dependencies: ripple_static_dep, name_suffix: 'wasm',
             link_args: ['--no-entry', '-sSTANDALONE_WASM=1', '-sALLOW_MEMORY_GROWTH=1',
                         '-sINITIAL_MEMORY=2097152', '-sTOTAL_STACK=1048576',
                         '-sMAXIMUM_MEMORY=4294967296',
                         '-sFILESYSTEM=0', '-sERROR_ON_UNDEFINED_SYMBOLS=1'])
  subdir_done()
endif

# The native build: the WebAssembly module, the package and their tests, where the tests can
# make their streams (the native encoder and the example generator): not in the
# decoder-only build, nor under the sanitizers or in the fuzzing build (the WebAssembly
# module is the same there).
if not (encoder and get_option('cli') and get_option('b_sanitize') == 'none' and not fuzz)
  subdir_done()
endif

# The native side of the web tests: a hash of every frame the native decoder produces.
frame_hash_exe = executable('frame_hash', 'frame_hash.c', dependencies: ripple_static_dep)

# The WebAssembly build and the package (web/build.sh), when emscripten and the npm packages
# (`npm ci --ignore-scripts` in web/: zstd's sources) are there at configure time; what is
# missing is passed to the tests, which then skip saying so.
web_missing = []
emcc = find_program('emcc', required: false)
if not emcc.found()
  web_missing += 'emscripten (apt-get install emscripten)'
endif
if not fs.is_file('node_modules/zstd-napi/deps/zstd/lib/zstd.h')
  web_missing += 'web/node_modules (cd web && npm ci --ignore-scripts)'
endif
node = find_program('node', 'nodejs', required: false)
if not node.found()
  web_missing += 'node (apt-get install nodejs)'
endif
chromium = find_program('chromium', 'chromium-browser', required: false)
web_deps = []
if web_missing.length() == 0
  # always stale: the cross build's own ninja decides what to rebuild
  web_deps += custom_target('web', output: 'ripple.wasm', build_by_default: true,
    build_always_stale: true,
    command: [find_program('bash'), files('build.sh'), meson.project_source_root(),
              meson.current_build_dir(), get_option('werror') ? 'true' : 'false'])
endif

# The tests (suite web): the module in node, the player page in Chromium, the types.
web_env = ['RPL_WEB_MISSING=' + '; '.join(web_missing),
           'RPL_NODE=' + (node.found() ? node.full_path() : ''),
           'RPL_CHROMIUM=' + (chromium.found() ? chromium.full_path() : ''),
           'RPL_WEB_SOURCE=' + meson.current_source_dir(),
           'RPL_WEB_PACKAGE=' + meson.current_build_dir() / 'package',
           'RPL_WEB_TMP=' + meson.current_build_dir() / 'test-out',
           'RPL_RIPPLE=' + ripple_exe.full_path(),
           'RPL_MAKE_EXAMPLE=' + make_example_exe.full_path(),
           'RPL_FRAME_HASH=' + frame_hash_exe.full_path()]
foreach t : [['web-node', 'node', 'node.test.js', 120],
             ['web-browser', 'browser', 'browser.test.js', 240],
             ['web-types', 'types', 'types.test.js', 120]]
  test(t[0], find_program('bash'), args: [files('test/run.sh'), t[1], files('test' / t[2])],
       env: web_env, protocol: 'tap', timeout: t[3], suite: 'web',
       depends: web_deps + [ripple_exe, make_example_exe, frame_hash_exe])
endforeach

# Sizes and decode speed, native against node against Chromium (docs/results.md, "Web"):
# `meson compile -C build bench-web` (needs ../shared/data; encodes into build/web/bench/).
if web_deps.length() > 0 and chromium.found()
  run_target('bench-web', command: [node, files('bench/bench.js'), meson.project_build_root()],
             depends: web_deps + [ripple_exe, frame_hash_exe],
             env: ['RPL_CHROMIUM=' + chromium.full_path()])
endif
