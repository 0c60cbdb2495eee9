#!/usr/bin/env bash
# Output folders on mount points (run as root by .ci/run): `-o` naming a tmpfs mount point
# itself (where the folder cannot be renamed: staged inside, swapped in entry by entry),
# `--force` onto it leaving no file of the old run, a folder inside it, and a read-only mount
# reported as read-only with nothing written.
set -euo pipefail
bin=$(cd "$(dirname "$0")/.." && pwd)/target/release/wsmap
mnt=$(mktemp -d)
if ! mount -t tmpfs wsmap-ci "$mnt" 2>/dev/null; then
  # Only where the machine forbids mounting (no CAP_SYS_ADMIN); said loudly, never silently.
  echo "mount-check: NOT RUN: this machine does not allow mounting a tmpfs (the outdir unit tests still ran)"
  rmdir "$mnt"; exit 0
fi
trap 'umount "$mnt" 2>/dev/null || true; rmdir "$mnt"' EXIT
run() { "$bin" --grid 8 --slice-res 16 --backend cpu --quiet "$@"; }
run -o "$mnt"
n=$(ls "$mnt" | wc -l)
touch "$mnt/stale-from-another-run"
run --k 1400 -o "$mnt" --force
test ! -e "$mnt/stale-from-another-run"
test "$(ls "$mnt" | wc -l)" = "$n"
test -z "$(ls -A "$mnt" | grep '^\.' || true)"
grep -q '"k": 1400.0' "$mnt/summary.json"
run -o "$mnt/inside"
test -s "$mnt/inside/summary.json"
mount -o remount,ro "$mnt"
if out=$(run -o "$mnt/new" 2>&1); then echo "mount-check: wrote to a read-only mount"; exit 1; fi
grep -q "read-only" <<<"$out" || { echo "mount-check: not reported as read-only: $out"; exit 1; }
if out=$(run -o "$mnt" --force 2>&1); then echo "mount-check: replaced a read-only mount"; exit 1; fi
grep -q "read-only" <<<"$out" || { echo "mount-check: not reported as read-only: $out"; exit 1; }
grep -q '"k": 1400.0' "$mnt/summary.json"
echo "mount-check: mount point outputs OK"
