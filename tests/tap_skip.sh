# Runs a cmocka test program ("$@") and passes its TAP on, with a skipped case's line
# "not ok N # SKIP name" (what cmocka 1.1.5 writes) turned into "ok N # SKIP name": meson
# 1.0.1 counts a SKIP directive only on an "ok" line and takes the other as a failure, so a
# test that skips because ../shared/data is absent would fail the suite. Other lines pass
# through unchanged; the exit code is the program's.
set -o pipefail
"$@" | sed -u 's/^not ok \([0-9][0-9]*\) # SKIP/ok \1 # SKIP/'
