#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (in build/fuzz) and runs each one.
#   workflows/lib/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default: 45 s, every target)
#   workflows/lib/fuzz.sh --help
# The targets, their seed corpora (tests/fuzz/corpus/TARGET) and dictionaries come from
# tests/fuzz/CMakeLists.txt, through the list it writes (build/fuzz/fuzz/targets.txt).
# Exits non-zero when a target finds a crash, a leak, a sanitizer report, a timeout or an
# out-of-memory; the input that caused it is left in build/fuzz/artifacts/, with the log. The
# corpus grows in build/fuzz/corpus/TARGET (the seeds in the source tree are never written).
# Environment: QUADLASSO_JOBS (build jobs, default 2), QUADLASSO_FUZZ_BUILD (build folder).
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
seconds=${1:-45}
shift || true
case "$seconds" in
  '' | *[!0-9]*) echo "fuzz.sh: SECONDS_PER_TARGET must be a whole number, not '$seconds'" >&2; exit 2 ;;
esac
build=${QUADLASSO_FUZZ_BUILD:-$root/build/fuzz}
jobs=${QUADLASSO_JOBS:-2}

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi
# RelWithDebInfo without NDEBUG: the library's assertions stay on while fuzzing.
cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DQUADLASSO_BUILD_TESTS=OFF -DQUADLASSO_BUILD_FUZZERS=ON >/dev/null
manifest="$build/fuzz/targets.txt"
[ -f "$manifest" ] || { echo "fuzz.sh: $manifest was not written by CMake" >&2; exit 1; }

declare -A exe corpus_of dict_of
known=()
while read -r name path corpus dict; do
  [ -n "$name" ] || continue
  known+=("$name")
  exe[$name]=$path
  corpus_of[$name]=$corpus
  dict_of[$name]=$dict
done <"$manifest"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${known[@]}")
for t in "${targets[@]}"; do
  if [ -z "${exe[$t]:-}" ]; then
    echo "fuzz.sh: unknown target '$t' (known: ${known[*]})" >&2
    exit 2
  fi
done
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"

mkdir -p "$build/artifacts"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  dict=()
  [ "${dict_of[$t]}" != "-" ] && dict=("-dict=${dict_of[$t]}")
  echo "fuzz.sh: $t for ${seconds} s" >&2
  log="$build/artifacts/$t.log"
  # The first folder receives the new inputs; the seeds are read only.
  if ! "${exe[$t]}" "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-" "$corpus" "${corpus_of[$t]}" >"$log" 2>&1; then
    echo "fuzz.sh: $t FAILED; see $log:" >&2
    grep -E "ERROR|SUMMARY|BUG|runtime error|Test unit written" "$log" | head -20 >&2 || tail -30 "$log" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|^stat::peak_rss_mb" "$log" | tr '\n' ' ' >&2
    grep -E "^#[0-9]+.*(cov|DONE)" "$log" | tail -1 >&2 || echo >&2
  fi
done
exit $status
