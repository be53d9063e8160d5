#!/usr/bin/env bash
# Builds the libFuzzer targets (Clang, AddressSanitizer + UBSan) and runs each
# for a bounded time: tools/fuzz.sh [SECONDS [TARGET...]] (default 15 s, all).
# Each run starts from the committed seed corpus (tests/fuzz/corpus/TARGET,
# copied, so the repository is not changed) and first replays the committed
# regression inputs (tests/fuzz/regressions/TARGET). A crash, leak, timeout or
# out-of-memory fails the script; the input is left in out/fuzz/TARGET/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-15}"
shift || true
CXX=clang++ tools/build.sh build-fuzz -DGAZEBAKE_FUZZ=ON -DGAZEBAKE_WERROR=ON \
  -DGAZEBAKE_BUILD_TESTS=OFF -DGAZEBAKE_BUILD_BENCHMARKS=OFF >/dev/null
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/fuzz_*.cpp; do t="${f#tests/fuzz/fuzz_}"; targets+=("${t%.cpp}"); done
fi
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan-suppressions.txt:print_suppressions=0"
run_one() {
  local target="$1" seconds="$2"
  local work="out/fuzz/$target"
  rm -rf "$work" && mkdir -p "$work/corpus"
  cp tests/fuzz/corpus/"$target"/* "$work/corpus/"
  local regressions=()
  if [ -d "tests/fuzz/regressions/$target" ]; then regressions=(tests/fuzz/regressions/"$target"/*); fi
  if [ ${#regressions[@]} -gt 0 ]; then
    if ! build-fuzz/tests/fuzz/fuzz_"$target" "${regressions[@]}" >"$work/regressions.log" 2>&1; then
      echo "FAIL $target: a regression input crashes (see $work/regressions.log)"; return 1
    fi
  fi
  # -timeout: one input taking over 30 s is a hang (the largest inputs gazebake
  # accepts, e.g. a day-long glTF viewer, take about 20 s under ASan and 2 s
  # without); -rss_limit_mb: bounded memory.
  if build-fuzz/tests/fuzz/fuzz_"$target" "$work/corpus" -max_total_time="$seconds" \
      -timeout=30 -rss_limit_mb=4096 -max_len=262144 -artifact_prefix="$work/" \
      -print_final_stats=1 >"$work/fuzz.log" 2>&1; then
    echo "ok   $target: $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$work/fuzz.log" | grep -o '[0-9]*$') executions in ${seconds} s, corpus $(ls "$work/corpus" | wc -l)"
  else
    echo "FAIL $target: see $work/fuzz.log and the input in $work/"; tail -n 30 "$work/fuzz.log"; return 1
  fi
}
export -f run_one
# Two at a time: the machines this runs on have two cores.
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c "run_one {} $seconds"
