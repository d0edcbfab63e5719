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

# The native side of the web tests: a hash of every frame the native decoder produces.
frame_hash_exe = executable('frame_hash', 'frame_hash.c', dependencies: ripple_static_dep)
