#!/bin/sh
# The Python package's tests, as a meson test: builds and installs the package into a venv
# in the build folder (pip, meson-python, the system's numpy / meson-python / pytest through
# --system-site-packages, nothing downloaded), then runs pytest on python/tests.
# Exits 77 (meson's SKIP), saying why, when the python lacks them; with RPL_REQUIRE_PYTHON=1
# (.ci/run) that is a failure instead.
# usage: run_tests.sh PYTHON SOURCE_ROOT WORK_DIR
set -u
py=$1 src=$2 work=$3
missing=$("$py" - <<'PY'
import importlib.util
need = {"numpy": "python3-numpy", "mesonpy": "python3-mesonpy", "pytest": "python3-pytest",
        "ensurepip": "python3-venv"}
print(" ".join(pkg for mod, pkg in need.items() if importlib.util.find_spec(mod) is None))
PY
)
if [ -n "$missing" ]; then
  why="the Python package's tests need $missing for $py (apt-get install $missing)"
  [ "${RPL_REQUIRE_PYTHON:-0}" = 1 ] && { echo "FAIL: $why; RPL_REQUIRE_PYTHON=1"; exit 1; }
  echo "SKIP: $why"
  exit 77
fi
venv=$work/venv
if [ ! -x "$venv/bin/python" ]; then
  "$py" -m venv --system-site-packages "$venv" || exit 1
fi
# an incremental build folder: only what changed since the last run is compiled again
"$venv/bin/python" -m pip install --no-build-isolation --no-deps --no-index -q \
  --config-settings=builddir="$work/build" "$src/python" || { echo "pip install failed"; exit 1; }
cd "$work" || exit 1
exec "$venv/bin/python" -m pytest -q -p no:cacheprovider "$src/python/tests"
