#!/usr/bin/env bash
# The (k, L_s) sweep against the numpy script that computes the same rows, interleaved in one run
# (these machines are shared and noisy: a ratio means something only when both sides ran in the
# same minutes), and a check that both give the same numbers.
#
#   benches/sweep.sh [--grid 41] [--rounds 3] [--k-num 64] [--ls-num 64]
#
# Each round runs benches/numpy_sweep.py once and `wsmap sweep --k 200..=6000 --k-num K
# --ls 0.3..=1.5 --ls-num L --grid N --backend cpu` twice (fresh folders), printing wall clocks
# and wsmap's own split (summary.json: evaluate, design_curve); then the medians and their
# ratio, and the largest relative difference of t_min, t_max, accel_min (and whether the counts
# agree) between numpy's rows and sweep.csv. WSMAP (default target/release/wsmap) and PYTHON
# (default python3, with numpy) choose the programs.
set -euo pipefail
grid=41 rounds=3 knum=64 lsnum=64
while [[ $# -gt 0 ]]; do
  case "$1" in
    --grid) grid="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --k-num) knum="$2"; shift 2 ;;
    --ls-num) lsnum="$2"; shift 2 ;;
    *) echo "sweep.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
# shellcheck source=benches/lib.sh
source "$(dirname "$0")/lib.sh"
bench_setup sweep.sh

numpy_times=() wsmap_times=()
for r in $(seq "$rounds"); do
  t=$(seconds "$python" "$here/numpy_sweep.py" --grid "$grid" --k-num "$knum" --ls-num "$lsnum" --csv "$work/numpy.csv")
  numpy_times+=("$t")
  printf 'round %d  numpy %.2f s\n' "$r" "$t"
  for i in 1 2; do
    rm -rf "$work/wsmap"
    t=$(seconds "$wsmap" sweep --k 200..=6000 --k-num "$knum" --ls 0.3..=1.5 --ls-num "$lsnum" \
      --grid "$grid" --backend cpu --quiet -o "$work/wsmap")
    wsmap_times+=("$t")
    split=$("$python" -c 'import json,sys; t=json.load(open(sys.argv[1]))["timings_s"]; print("method %s  evaluate %.3f  design_curve %.3f  total %.3f" % (t["method"], t["evaluate"], t["design_curve"], t["total"]))' "$work/wsmap/summary.json")
    printf 'round %d  wsmap %.3f s  (%s)\n' "$r" "$t" "$split"
  done
done
n=$(median "${numpy_times[@]}") w=$(median "${wsmap_times[@]}")
awk -v n="$n" -v w="$w" 'BEGIN {printf "median: numpy %.2f s, wsmap %.3f s: wsmap %.1fx faster\n", n, w, n / w}'
"$python" - "$work/numpy.csv" "$work/wsmap/sweep.csv" <<'EOF'
import sys
import numpy as np
a = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
b = np.genfromtxt(sys.argv[2], delimiter=",", names=True)
rel = lambda c: float(np.max(np.abs(a[c] - b[c]) / np.maximum(1.0, np.abs(b[c]))))
counts = all(np.array_equal(a[c], b[c]) for c in ("n_reachable", "n_feasible", "n_points"))
print("numpy vs sweep.csv: max relative difference t_min %.1e, t_max %.1e, accel_min %.1e; counts %s"
      % (rel("t_min"), rel("t_max"), rel("accel_min"), "equal" if counts else "DIFFER"))
EOF
