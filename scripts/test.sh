#!/usr/bin/env bash
# The whole test suite of beamsense (what CI runs through .ci/run):
#   1. build-test/: Release with BEAMSENSE_RUNTIME_NO_MALLOC=ON (an Eigen heap allocation
#      inside the per-frame solve aborts), then ctest;
#   2. the installed package: `cmake --install build-test` into a temporary prefix, then
#      examples/consumer/ is built against it with find_package(beamsense) and run;
#   3. the main job of scripts/setup.sh (simulate, reconstruct, compare), then a short run of
#      each benchmark program (they keep building and running), then the 60 s soak of serve
#      (scripts/soak.sh --seconds 60);
#   4. build-asan/: Debug with -fsanitize=address,undefined, then ctest -L unit;
#   5. build-fuzz/: clang, BEAMSENSE_FUZZ=ON, then ctest -L fuzz (each libFuzzer harness of
#      fuzz/ for a few seconds on its seeds; docs/fuzzing.md).
# Every step runs even when an earlier one failed; the exit status is non-zero if any
# failed. The last lines are ctest's own summary lines, one per tree.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/lib.sh

bash scripts/setup.sh --deps-only || exit 1

logs=$(mktemp -d "${TMPDIR:-/tmp}/beamsense-test.XXXXXX")
trap 'rm -rf "$logs"' EXIT
failed=()   # names of the steps that failed
trees=()    # "tree: what ran", in order
totals=()   # ctest's own summary line of each tree, in the same order

# step NAME COMMAND...: runs a step, prints a banner, records a failure.
step() {
  local name=$1 start=$SECONDS
  shift
  echo
  echo "==== $name"
  if "$@"; then
    echo "==== done: $name ($((SECONDS - start)) s)"
    return 0
  fi
  echo "==== FAILED: $name ($((SECONDS - start)) s)"
  failed+=("$name")
  return 1
}

# run_ctest TREE [ctest args...]: ctest in TREE; keeps its summary line for the end.
run_ctest() {
  local tree=$1 rc line
  shift
  ctest --test-dir "$tree" --output-on-failure -j2 "$@" 2>&1 | tee "$logs/$tree.ctest"
  rc=${PIPESTATUS[0]}
  line=$(grep -E '^[0-9]+% tests passed' "$logs/$tree.ctest" | tail -n 1)
  if [ -n "$line" ]; then totals+=("$line"); else trees+=("$tree: ctest printed no summary (exit $rc)"); fi
  return "$rc"
}

# consumer: installs build-test into a temporary prefix and builds and runs
# examples/consumer/ against it (find_package(beamsense), beamsense::beamsense).
consumer() {
  local prefix="$logs/prefix" tree="$logs/consumer-build"
  cmake --install build-test --prefix "$prefix" >"$logs/install.log" || { cat "$logs/install.log"; return 1; }
  cmake -S examples/consumer -B "$tree" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" &&
    cmake --build "$tree" -j2 &&
    "$tree/consumer" examples/circular-beam.yaml
}

# ---- 1. Release, allocation-free solve enforced ---------------------------------------
if step "configure build-test (Release, BEAMSENSE_RUNTIME_NO_MALLOC=ON)" \
     configure_tree build-test -DCMAKE_BUILD_TYPE=Release -DBEAMSENSE_RUNTIME_NO_MALLOC=ON &&
   step "build build-test" cmake --build build-test -j2; then
  trees+=("build-test (Release, BEAMSENSE_RUNTIME_NO_MALLOC=ON): ctest")
  step "ctest build-test" run_ctest build-test

  # ---- 2. the installed CMake package --------------------------------------------------
  step "consumer: find_package(beamsense) from an installed prefix" consumer

  # ---- 3. the main job, and the benchmark programs briefly -------------------------------
  step "the main job of scripts/setup.sh, on build-test" main_job build-test/bin "$logs/out"
  step "solve_bench (short run)" build-test/bin/solve_bench \
    --benchmark_min_time=0.01 --latency_frames=20000
  step "csv_bench (short run)" build-test/bin/csv_bench --frames=2000 --dir="$logs"
  # Fails on a false-alarm rate of 1 per 1e5 frames or more (docs/faults.md has the 1e6 run).
  step "monitor_bench (short run)" build-test/bin/monitor_bench \
    --benchmark_min_time=0.01 --false_alarm_frames=100000
  # serve --rotor, 4 blades at 2 kHz for 5 s: fails on a dropped frame, a rotor frame given up
  # or a rotor output that is not the Coleman sums of the blades' outputs (docs/realtime.md).
  step "service_bench --rotor (short run)" build-test/bin/service_bench --seconds 5 --rate 2000 --rotor
  # serve with 4 blades at 10 kHz for 60 s while inputs reconnect, garbage arrives and the logs
  # rotate, then kill -9 (docs/realtime.md, "Soak"; the long run is scripts/soak.sh --seconds 3600)
  step "soak (60 s)" scripts/soak.sh --seconds 60 --bin build-test/bin
else
  trees+=("build-test: not built, its ctest, the consumer and the benchmarks did not run")
fi

# ---- 4. Debug with address and undefined-behaviour sanitizers -------------------------
# Without the Python bindings: an extension module built with ASan cannot be loaded by the
# uninstrumented python3 (they are tested in build-test).
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
if step "configure build-asan (Debug, address+undefined sanitizers)" \
     configure_tree build-asan -DCMAKE_BUILD_TYPE=Debug -DBEAMSENSE_SANITIZE=ON -DBEAMSENSE_BUILD_BENCH=OFF \
       -DBEAMSENSE_BUILD_PYTHON=OFF &&
   step "build build-asan" cmake --build build-asan -j2; then
  trees+=("build-asan (Debug, address+undefined sanitizers): ctest")
  # The unit tests only (label `unit`): the integration tests run programs and ccx, which
  # the Release tree already covers, and would take too long in a sanitized Debug build.
  step "ctest build-asan (unit tests)" run_ctest build-asan -L unit
else
  trees+=("build-asan: not built, its ctest did not run")
fi

# ---- 5. the fuzz harnesses, briefly ---------------------------------------------------
# A separate tree with clang (libFuzzer), only the layers the harnesses use; each harness runs
# BEAMSENSE_FUZZ_SECONDS (5 s) on its seeds: about 2 min of building and 1 min of running.
# The long runs are scripts/fuzz.sh's.
if step "configure build-fuzz (clang, BEAMSENSE_FUZZ=ON)" \
     configure_tree build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
       -DCMAKE_C_COMPILER=clang -DBEAMSENSE_FUZZ=ON -DBEAMSENSE_BUILD_TESTS=OFF -DBEAMSENSE_BUILD_BENCH=OFF \
       -DBEAMSENSE_BUILD_PYTHON=OFF &&
   step "build build-fuzz (the harnesses)" cmake --build build-fuzz --target fuzz_all -j2; then
  trees+=("build-fuzz (clang, libFuzzer + address+undefined sanitizers): ctest -L fuzz")
  step "ctest build-fuzz (short fuzz runs)" run_ctest build-fuzz -L fuzz
else
  trees+=("build-fuzz: not built, its ctest did not run")
fi

# ---- summary --------------------------------------------------------------------------
echo
echo "==== summary ($SECONDS s in all)"
if [ ${#failed[@]} -eq 0 ]; then
  echo "every step passed"
else
  printf 'FAILED: %s\n' "${failed[@]}"
fi
printf '%s\n' "${trees[@]}"
[ ${#totals[@]} -eq 0 ] || printf '%s\n' "${totals[@]}"
[ ${#failed[@]} -eq 0 ]
