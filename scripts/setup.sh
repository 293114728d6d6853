#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: installs the dependencies (Debian packages),
# builds manylight (Release, assertions on), renders the built-in Cornell box to
# out/cornell-box.{exr,png}; with --test it then runs the whole test suite (CTest), and the
# suite again built with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), and a short
# run of every libFuzzer harness (build-fuzz/, clang; 30 s each, fails on any finding).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

bash scripts/install-deps.sh
cmake -G Ninja -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
mkdir -p out
./build/manylight render --spp 16 -o out/cornell-box.exr -o out/cornell-box.png

if [ "${1:-}" = "--test" ]; then
  ctest --test-dir build --output-on-failure -j"$jobs"
  # The same suite under AddressSanitizer + UndefinedBehaviorSanitizer (a build of its own).
  cmake -G Ninja -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DMANYLIGHT_SANITIZE=ON
  cmake --build build-asan -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j"$jobs"
  # Fuzzing: the loaders of every input format, seeded from the shared scenes (bench/fuzz.sh).
  CC=clang CXX=clang++ cmake -G Ninja -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DMANYLIGHT_FUZZ=ON \
    -DMANYLIGHT_TESTS=OFF -DMANYLIGHT_BENCH=OFF
  cmake --build build-fuzz -j"$jobs"
  bash bench/fuzz.sh build-fuzz 30 "$jobs"
fi
