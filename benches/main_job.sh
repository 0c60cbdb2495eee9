#!/usr/bin/env bash
# The main job against the numpy script, interleaved in one run (these machines are shared and
# noisy: a ratio means something only when both sides ran in the same minutes).
#
#   benches/main_job.sh [--grid 256] [--rounds 4] [--backend cpu]
#
# Each round runs benches/numpy_map.py once and `wsmap --k 1300 --ls 0.6 --grid N` twice, each
# into a fresh folder under a temporary directory (removed at the end), and prints the wall
# clock of every run and wsmap's stage timings (summary.json); then the medians and their
# ratio; and in every round the floor of writing the job's bytes with dd (O_DIRECT, fsync) into
# the same folder, so the job is also stated against what the disk allows. WSMAP (default
# target/release/wsmap) and PYTHON (default python3, with numpy) choose the programs.
set -euo pipefail
grid=256 rounds=4 backend=cpu
while [[ $# -gt 0 ]]; do
  case "$1" in
    --grid) grid="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --backend) backend="$2"; shift 2 ;;
    *) echo "main_job.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
# shellcheck source=benches/lib.sh
source "$(dirname "$0")/lib.sh"
bench_setup main_job.sh

numpy_times=() wsmap_times=() floor_times=()
# The disk's floor for the job's bytes: dd writing as many bytes as the job's files (O_DIRECT,
# 1 MiB blocks) into the same folder, in every round, so the ratio job/floor is of one minute.
floor() { # bytes -> seconds
  rm -f "$work/floor.bin"
  seconds dd if=/dev/zero of="$work/floor.bin" bs=1M count=$(( ($1 + 1048575) / 1048576 )) oflag=direct conv=fsync
}
for r in $(seq "$rounds"); do
  rm -rf "$work/numpy"
  t=$(seconds "$python" "$here/numpy_map.py" --grid "$grid" -o "$work/numpy")
  numpy_times+=("$t")
  printf 'round %d  numpy %.2f s\n' "$r" "$t"
  for i in 1 2; do
    rm -rf "$work/wsmap"
    t=$(seconds "$wsmap" --k 1300 --ls 0.6 --grid "$grid" --backend "$backend" --quiet -o "$work/wsmap")
    wsmap_times+=("$t")
    stages=$("$python" -c 'import json,sys; t=json.load(open(sys.argv[1]))["timings_s"]; print("  ".join("%s %.3f" % (k, t[k]) for k in ("grid","task","slices","write","total")))' "$work/wsmap/summary.json")
    printf 'round %d  wsmap %.2f s  (%s)\n' "$r" "$t" "$stages"
  done
  bytes=$(du -sb "$work/wsmap" | awk '{print $1}')
  t=$(floor "$bytes")
  floor_times+=("$t")
  printf 'round %d  dd O_DIRECT floor for %.2f GB: %.2f s\n' "$r" "$(awk -v b="$bytes" 'BEGIN {print b / 1e9}')" "$t"
done
rm -f "$work/floor.bin"
mn=$(median "${numpy_times[@]}") mw=$(median "${wsmap_times[@]}") mf=$(median "${floor_times[@]}")
printf 'median: dd floor %.3f s, wsmap %.3f s: %.2fx the floor of writing its bytes\n' \
  "$mf" "$mw" "$(awk -v a="$mw" -v b="$mf" 'BEGIN {print a / b}')"
printf 'median: numpy %.2f s, wsmap %.3f s (%s backend, %d³): %.1fx\n' \
  "$mn" "$mw" "$backend" "$grid" "$(awk -v a="$mn" -v b="$mw" 'BEGIN {print a / b}')"
