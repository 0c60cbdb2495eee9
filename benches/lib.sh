# Shared by the bench scripts (sourced): the programs, a scratch folder, and the timing helpers.
#
#   bench_setup NAME   sets here, wsmap (WSMAP, default target/release/wsmap), python (PYTHON,
#                      default python3, with numpy) and work (a temporary folder removed at
#                      exit); refuses with NAME in the message when a program is missing.
#   seconds CMD…       wall-clock seconds of CMD on stdout, its output discarded.
#   median V…          the median of the values.

bench_setup() {
  here="$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)"
  wsmap="${WSMAP:-$here/../target/release/wsmap}"
  python="${PYTHON:-python3}"
  [[ -x "$wsmap" ]] || { echo "$1: no wsmap binary at $wsmap (cargo build --release)" >&2; exit 2; }
  "$python" -c 'import numpy' 2>/dev/null || { echo "$1: $python has no numpy" >&2; exit 2; }
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
}

seconds() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null 2>&1
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}'
}

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
