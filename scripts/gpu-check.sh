#!/usr/bin/env bash
# The checks to run once on a machine with a real GPU (an H100, say). Build here first — such
# machines may have no network — then carry target/release/wsmap and the test binaries:
#
#   cargo build --release --locked && cargo test --release --locked --no-run
#   scripts/gpu-check.sh [OUT_FILE]          # on the GPU machine, from the repository root
#
# It prints and writes to OUT_FILE (default gpu-check.txt, or $OUT/gpu-check.txt when $OUT is
# set): the adapters wgpu sees (or exactly what wgpu reports when there is no Vulkan driver),
# the GPU-vs-CPU agreement tests, `wsmap bench` on both backends, and the 256³ main job with
# `--backend gpu` (its timings). Record the card and the figures in BENCHMARKS.md.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-${OUT:+$OUT/}gpu-check.txt}
bin=./target/release/wsmap
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
export WSMAP_REQUIRE_GPU=1
{
  echo "# wsmap gpu-check, $(date -u +%FT%TZ), $(uname -srm)"
  command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv
  echo "## wsmap devices"
  "$bin" devices 2>&1
  RUST_LOG=wgpu_hal=warn "$bin" devices --json 2>&1 | head -c 20000
  echo "## GPU vs CPU agreement tests (tests/gpu.rs, tests/design.rs)"
  for t in target/release/deps/gpu-* target/release/deps/design-*; do
    [ -x "$t" ] && [ -f "$t" ] && { echo "### $t"; "$t" --test-threads 1 2>&1 | tail -15; }
  done
  echo "## wsmap bench (both backends)"
  "$bin" bench --grid 64 --candidates 64 --repeat 3 2>&1
  "$bin" bench --grid 128 --candidates 1024 --repeat 3 --backend gpu 2>&1
  echo "## the main job at 256^3 on the GPU"
  tmp=$(mktemp -d)
  /usr/bin/time -v "$bin" --k 1300 --ls 0.6 --grid 256 --backend gpu --quiet --json -o "$tmp/map" 2>"$tmp/time" \
    | python3 -c 'import json,sys; d=json.load(sys.stdin); print("backend:", d["backend"]["name"]); print("timings_s:", d["timings_s"])' 2>&1
  grep -E "Elapsed|Maximum resident" "$tmp/time"
  echo "## the same job on the CPU backend, same machine"
  "$bin" --k 1300 --ls 0.6 --grid 256 --backend cpu --quiet --json -o "$tmp/map-cpu" \
    | python3 -c 'import json,sys; d=json.load(sys.stdin); print("timings_s:", d["timings_s"])' 2>&1
  rm -rf "$tmp"
} 2>&1 | tee "$out"
echo "gpu-check: figures written to $out"
