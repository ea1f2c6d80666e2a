#!/usr/bin/env bash
# Fuzzes scene parsing and validation (fuzz/README.md). Usage: fuzz/run_fuzz.sh [SECONDS] [extra libFuzzer flags]
# Builds nothing: configure and build first with
#   cmake --preset fuzz && cmake --build build/fuzz -j1 --target jetsph_fuzz_scene
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-300}
shift || true
bin=build/fuzz/fuzz/jetsph_fuzz_scene
corpus=build/fuzz/corpus
seeds=build/fuzz/seeds
mkdir -p "$corpus" "$seeds" build/fuzz/artifacts
# Seed corpus: every scene of cases/ and every malformed input of tests/data/malformed.
find cases -name '*.toml' -print0 | while IFS= read -r -d '' f; do cp "$f" "$seeds/$(echo "$f" | tr '/' '_')"; done
find tests/data/malformed -type f -print0 | while IFS= read -r -d '' f; do cp "$f" "$seeds/$(echo "$f" | tr '/' '_')"; done
export OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1
exec "$bin" "$corpus" "$seeds" -dict=fuzz/scene.dict -max_total_time="$seconds" \
  -max_len=16384 -timeout=20 -rss_limit_mb=4096 -artifact_prefix=build/fuzz/artifacts/ -print_final_stats=1 "$@"
