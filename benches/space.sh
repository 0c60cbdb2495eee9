#!/usr/bin/env bash
# A sweep over a design space (base radius × mass × required acceleration, each geometry a
# (k, L_s) sweep over the paper's inscribed task) against the numpy loop over geometries that
# computes the same rows, interleaved in one run, and the cost of one geometry against the
# (k, L_s) sweep's cost per L_s (one geometry alone, same run).
#
#   benches/space.sh [--grid 24] [--rounds 3] [--k-num 32] [--ls-num 16]
#                    [--base-radius 0.24,…] [--mass 0.4,…] [--accel-g 3,…]
#
# Each round runs benches/numpy_sweep.py with the axes once, then `wsmap sweep … --backend cpu`
# with the same axes and the single geometry (R = 0.3 m, m = 0.6 kg, 5g) once each; prints the
# wall clocks, their medians, the ratio numpy / wsmap, seconds per geometry and per L_s, and the
# largest relative difference between numpy's rows and sweep.csv. WSMAP and PYTHON as in
# benches/sweep.sh.
set -euo pipefail
grid=24 rounds=3 knum=32 lsnum=16
radius=0.24,0.27,0.3,0.33,0.36 mass=0.4,0.6,0.8,1.0 accel=3,4,5
while [[ $# -gt 0 ]]; do
  case "$1" in
    --grid) grid="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --k-num) knum="$2"; shift 2 ;;
    --ls-num) lsnum="$2"; shift 2 ;;
    --base-radius) radius="$2"; shift 2 ;;
    --mass) mass="$2"; shift 2 ;;
    --accel-g) accel="$2"; shift 2 ;;
    *) echo "space.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
# shellcheck source=benches/lib.sh
source "$(dirname "$0")/lib.sh"
bench_setup space.sh
accel_wsmap=$(printf '%s' "$accel" | sed 's/\([0-9.]*\)/\1g/g')
geometries=$(awk -v a="$radius" -v b="$mass" -v c="$accel" \
  'BEGIN {print split(a, x, ",") * split(b, y, ",") * split(c, z, ",")}')
base=(sweep --k 200..=6000 --k-num "$knum" --ls 0.3..=1.5 --ls-num "$lsnum" --grid "$grid"
  --backend cpu --quiet)
numpy_times=() space_times=() one_times=()
for r in $(seq "$rounds"); do
  t=$(seconds "$python" "$here/numpy_sweep.py" --grid "$grid" --k-num "$knum" --ls-num "$lsnum" \
    --base-radius "$radius" --mass "$mass" --accel-g "$accel" --csv "$work/numpy.csv")
  numpy_times+=("$t")
  rm -rf "$work/space" "$work/one"
  s=$(seconds "$wsmap" "${base[@]}" --base-radius "$radius" --mass "$mass" \
    --accel "$accel_wsmap" -o "$work/space")
  space_times+=("$s")
  o=$(seconds "$wsmap" "${base[@]}" -o "$work/one")
  one_times+=("$o")
  printf 'round %d  numpy %.2f s  wsmap %d geometries %.3f s  wsmap one geometry %.3f s\n' \
    "$r" "$t" "$geometries" "$s" "$o"
done
n=$(median "${numpy_times[@]}") s=$(median "${space_times[@]}") o=$(median "${one_times[@]}")
awk -v n="$n" -v s="$s" -v o="$o" -v g="$geometries" 'BEGIN {
  printf "median wall: numpy %.2f s, wsmap %.3f s for %d geometries (wsmap %.1fx faster); one geometry alone %.3f s\n",
    n, s, g, n / s, o
}'
# The computing alone (summary.json: evaluate + design_curve, the last round): per geometry of
# the space against per L_s of the single geometry.
"$python" - "$work/space/summary.json" "$work/one/summary.json" "$geometries" "$lsnum" "$n" <<'PY'
import json, sys
t = lambda f: (lambda s: s["evaluate"] + s["design_curve"])(json.load(open(f))["timings_s"])
space, one, g, l, numpy = t(sys.argv[1]), t(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
print("computing: %.1f ms per geometry (numpy %.1f ms), one geometry %.1f ms = %.2f ms per L_s;"
      " a geometry costs %.1f L_s" % (1e3 * space / g, 1e3 * numpy / g, 1e3 * one, 1e3 * one / l, space / g / (one / l)))
PY
"$python" - "$work/numpy.csv" "$work/space/sweep.csv" <<'PY'
import sys
import numpy as np
a = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
b = np.genfromtxt(sys.argv[2], delimiter=",", names=True)
rel = lambda c: float(np.max(np.abs(a[c] - b[c]) / np.maximum(1.0, np.abs(b[c]))))
same = all(np.array_equal(a[c], b[c]) for c in ("n_reachable", "n_feasible", "n_points"))
axes = all(np.allclose(a[c], b[c], rtol=1e-15) for c in ("base_radius", "mass", "accel"))
print("numpy vs sweep.csv: %d rows, max relative difference t_min %.1e, t_max %.1e, accel_min %.1e;"
      " counts %s; axes %s" % (len(a), rel("t_min"), rel("t_max"), rel("accel_min"),
                               "equal" if same else "DIFFER", "equal" if axes else "DIFFER"))
PY
