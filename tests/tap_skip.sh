# Runs a cmocka test program ("$@") and passes its TAP on, with two repairs:
# - a skipped case's line "not ok N # SKIP name" (what cmocka 1.1.5 writes) becomes
#   "ok N # SKIP name": meson 1.0.1 counts a SKIP directive only on an "ok" line and takes
#   the other as a failure, so a test that skips because ../shared/data is absent would fail
#   the suite;
# - a line that is not TAP (a test's print_message() notes: measurements, fingerprints)
#   becomes a TAP comment ("# ..."), so that a passing run has no "Unknown TAP output lines"
#   (.ci/run fails on that message).
# The exit code is the program's.
set -o pipefail
"$@" | sed -u -e 's/^not ok \([0-9][0-9]*\) # SKIP/ok \1 # SKIP/' \
  -e '/^\(ok\|not ok\|#\|1\.\.\|TAP version\|Bail out!\)/!s/^/# /'
