#!/usr/bin/env bash
# Fuzzing (issue 13): builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) in
# build-fuzz/ and runs each for SECONDS (default 20) from its seed corpus tests/fuzz/corpus/NAME/.
# A crash leaves its input in build-fuzz/findings/NAME/ and the script exits 1; turn it into a
# regression case by adding it to the corpus (and a unit test) once fixed.
#   bash tools/fuzz.sh              # every target, 20 s each (what the test suite runs)
#   bash tools/fuzz.sh 3600 config  # one target for an hour
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-20}"
shift || true
build="$root/build-fuzz"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHOV_FUZZ=ON \
    -DHOV_BUILD_TESTS=OFF -DHOV_BUILD_BENCHMARKS=OFF >/dev/null
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$root"/tests/fuzz/*_fuzz.cpp; do targets+=("$(basename "$f" _fuzz.cpp)"); done
fi
cmake --build "$build" --target make_seeds "${targets[@]/%/_fuzz}"
"$build/bin/make_seeds" "$build/seeds" >/dev/null
status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  cp -n "$root/tests/fuzz/corpus/$t/"* "$build/seeds/$t/"* "$corpus/" 2>/dev/null || true
  echo "fuzz $t: ${seconds} s"
  if ! ASAN_OPTIONS=detect_leaks=1 "$build/bin/${t}_fuzz" -max_total_time="$seconds" -print_final_stats=1 \
       -artifact_prefix="$findings/" "$corpus" 2>"$build/$t.log"; then
    echo "FINDING in $t (input in $findings/, log $build/$t.log):"
    tail -30 "$build/$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$t.log" | tail -2 | sed "s/^/  /"
  fi
done
exit $status
