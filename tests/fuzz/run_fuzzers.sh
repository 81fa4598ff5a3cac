#!/usr/bin/env bash
# Runs every fuzz target of a fuzz build for SECONDS each (tests/fuzz/README.md):
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [ASSETS]
# Each target starts from its seeds (tests/fuzz/seeds/<target>, the inputs kept in
# tests/fuzz/regressions/<target>, and, with ASSETS, the shared assets' meshes and URDFs) in a
# corpus under BUILD_DIR/fuzz_corpus; a crash, leak, hang or sanitizer report leaves its input in
# BUILD_DIR/fuzz_artifacts/<target>/ and makes the script exit 1 after the other targets ran.
set -uo pipefail
build=$1
seconds=$2
assets=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
status=0
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
# A third-party reader that hangs is stopped after 5 s (common/isolated.hpp), before libFuzzer's
# own 20-s timeout would call it a finding.
export QDGRASP_READER_TIMEOUT=5
# The mesh and urdf targets read a selector byte first (fuzz_mesh.cpp, fuzz_urdf.cpp).
prefixed() {  # prefixed BYTE FILE OUT
  { printf "\\x$(printf %02x "$1")"; cat "$2"; } > "$3"
}
for target in run_config tables mesh object urdf hdf5; do
  corpus=$build/fuzz_corpus/$target
  artifacts=$build/fuzz_artifacts/$target
  mkdir -p "$corpus" "$artifacts"
  for d in "$here/seeds/$target" "$here/regressions/$target"; do
    [ -d "$d" ] && cp -f "$d"/* "$corpus"/ 2>/dev/null
  done
  if [ -n "$assets" ] && [ -d "$assets/objects" ]; then
    case $target in
      mesh)
        n=0
        while IFS= read -r f; do
          case ${f##*.} in obj) b=0;; stl|STL) b=1;; ply) b=2;; dae) b=3;; *) continue;; esac
          [ "$(stat -c %s "$f")" -le 1000000 ] || continue
          prefixed $b "$f" "$corpus/asset_$n"; n=$((n + 1))
        done < <(find "$assets/objects" -type f | sort | head -40);;
      urdf)
        n=0
        while IFS= read -r f; do prefixed 0 "$f" "$corpus/asset_$n"; n=$((n + 1)); done \
          < <(find "$assets/objects" -name '*.urdf' | sort | head -20);;
    esac
  fi
  echo "== qdgrasp_fuzz_$target: ${seconds} s from $(ls "$corpus" | wc -l) inputs"
  # -rss_limit_mb (also the malloc limit, in the reader processes too): libhdf5 asks for ~4 GB on
  # some corrupt sizes, which a 24-GiB machine grants or refuses (bad_alloc: an error), not a finding.
  if ! "$build/tests/fuzz/qdgrasp_fuzz_$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=16384 \
       -max_len=262144 -artifact_prefix="$artifacts/" -print_final_stats=1 "$corpus" 2>"$build/fuzz_$target.log"; then
    echo "qdgrasp_fuzz_$target: FOUND a failing input (in $artifacts/):"
    grep -E "ERROR|SUMMARY|uncaught|terminate called|round trip differs|reader process:|empty message|Test unit written" "$build/fuzz_$target.log" | head -20
    status=1
  fi
  grep -E "stat::number_of_executed_units|cov: " "$build/fuzz_$target.log" | tail -2
done
exit $status
