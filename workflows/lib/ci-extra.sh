#!/usr/bin/env bash
# The CI stages after the release tests: the unit and integration tests built with
# AddressSanitizer and UndefinedBehaviorSanitizer, and a short run of every fuzz target.
#   workflows/lib/ci-extra.sh [all|sanitize|fuzz]     (default: all)
#   workflows/lib/ci-extra.sh --help
# sanitize: cmake --preset sanitize, build, ctest --preset sanitize. Fails when a test fails or
#           when any process of the run (the tests, the quadlasso commands they start) wrote a
#           sanitizer report; the reports are kept in build/sanitize/sanitizer-reports/.
# fuzz:     workflows/lib/fuzz.sh with FUZZ_SECONDS per target (default 30).
# Installs what is missing first (clang and its runtime for the fuzzers). Prints the time of
# each stage. Environment: QUADLASSO_JOBS (build and test jobs, default 2), FUZZ_SECONDS.
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
stage=${1:-all}
case "$stage" in all | sanitize | fuzz) ;; *) echo "ci-extra.sh: unknown stage '$stage' (all, sanitize or fuzz)" >&2; exit 2 ;; esac
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
root=$(ql_root)
jobs=${QUADLASSO_JOBS:-2}
cd "$root"

elapsed() { echo "$(($(date +%s) - $1)) s"; }

run_sanitize() {
  local t0 t1 reports status=0
  t0=$(date +%s)
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize -j "$jobs"
  echo "ci-extra: sanitize build: $(elapsed "$t0")" >&2
  # Every sanitizer report of every process goes to a file of its own (log_path.PID): a report
  # in a command whose failure a test expected is caught as well as one in the test itself.
  reports=$root/build/sanitize/sanitizer-reports
  rm -rf "$reports"
  mkdir -p "$reports"
  t1=$(date +%s)
  ASAN_OPTIONS="log_path=$reports/asan:detect_leaks=1:abort_on_error=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}" \
  UBSAN_OPTIONS="log_path=$reports/ubsan:print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}" \
  LSAN_OPTIONS="suppressions=$root/workflows/lib/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}" \
    ctest --preset sanitize -j "$jobs" || status=1
  echo "ci-extra: sanitize tests: $(elapsed "$t1")" >&2
  # A report is a file with an error in it (a file may also just list the suppressions used).
  local found
  found=$(grep -l -E "ERROR: |runtime error:" "$reports"/* 2>/dev/null || true)
  if [ -n "$found" ]; then
    echo "ci-extra: $(echo "$found" | wc -l) sanitizer reports (in $reports):" >&2
    # shellcheck disable=SC2086
    grep -h -E "SUMMARY|runtime error:" $found | sed 's/^==[0-9]*==//' | sort | uniq -c | sort -rn | head -20 >&2
    for f in $(echo "$found" | head -3); do
      echo "== $(basename "$f")" >&2
      head -25 "$f" >&2
    done
    status=1
  fi
  [ $status -eq 0 ] && echo "ci-extra: sanitize: OK, no sanitizer report" >&2
  return $status
}

run_fuzz() {
  local t0 rc=0
  t0=$(date +%s)
  QUADLASSO_JOBS=$jobs "$root/workflows/lib/fuzz.sh" "${FUZZ_SECONDS:-30}" || rc=$?
  echo "ci-extra: fuzz (build and runs): $(elapsed "$t0")" >&2
  return "$rc"
}

ql_ensure_packages clang libclang-rt-14-dev
status=0
if [ "$stage" = all ] || [ "$stage" = sanitize ]; then run_sanitize || status=1; fi
if [ "$stage" = all ] || [ "$stage" = fuzz ]; then run_fuzz || status=1; fi
exit $status
