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
# A nested mount inside the target: --force refuses before touching anything (it cannot move
# the mount aside), and every entry, the nested mount's files included, is still there.
mkdir "$mnt/nested"
mount -t tmpfs wsmap-ci-nested "$mnt/nested"
echo keep > "$mnt/nested/users_file"
before=$(ls -A "$mnt" | sort)
if out=$(run -o "$mnt" --force 2>&1); then echo "mount-check: --force over a nested mount succeeded"; exit 1; fi
grep -q "holds the mount point \`nested\`" <<<"$out" || { echo "mount-check: nested mount not named: $out"; exit 1; }
test "$(wc -l <<<"$out")" = 1 || { echo "mount-check: more than one error line: $out"; exit 1; }
test "$(ls -A "$mnt" | sort)" = "$before" || { echo "mount-check: entries moved: $(ls -A "$mnt")"; exit 1; }
grep -q keep "$mnt/nested/users_file"
umount "$mnt/nested"; rmdir "$mnt/nested"
# A file system too small for the slices' CSV at --slice-res 2000: refused before any work.
tiny=$(mktemp -d)
mount -t tmpfs -o size=64m wsmap-ci-tiny "$tiny"
if out=$("$bin" --grid 8 --slice-res 2000 --backend cpu --quiet -o "$tiny/out" 2>&1); then
  umount "$tiny"; echo "mount-check: a 4 GB slices.csv onto 64 MiB was not refused"; exit 1
fi
grep -q "only .* is free" <<<"$out" || { umount "$tiny"; echo "mount-check: not refused for space: $out"; exit 1; }
test -z "$(ls -A "$tiny")" || { umount "$tiny"; echo "mount-check: left $(ls -A "$tiny")"; exit 1; }
# The boundary meshes count too: at --grid 40 the fields and slices fit in 40 MiB without
# them (--mesh none) and not with them; refused before any work, naming the meshes.
umount "$tiny"
mount -t tmpfs -o size=40m wsmap-ci-tiny "$tiny"
"$bin" --grid 40 --slice-res 16 --backend cpu --quiet --mesh none -o "$tiny/none"
rm -rf "$tiny/none"
if out=$("$bin" --grid 40 --slice-res 16 --backend cpu --quiet -o "$tiny/stl" 2>&1); then
  umount "$tiny"; echo "mount-check: meshes beyond the free space were not refused"; exit 1
fi
grep -q "the meshes and 3-D views .* of it" <<<"$out" || { umount "$tiny"; echo "mount-check: meshes not named: $out"; exit 1; }
test -z "$(ls -A "$tiny")" || { umount "$tiny"; echo "mount-check: left $(ls -A "$tiny")"; exit 1; }
umount "$tiny"; rmdir "$tiny"
mount -o remount,ro "$mnt"
if out=$(run -o "$mnt/new" 2>&1); then echo "mount-check: wrote to a read-only mount"; exit 1; fi
grep -q "read-only" <<<"$out" || { echo "mount-check: not reported as read-only: $out"; exit 1; }
if out=$(run -o "$mnt" --force 2>&1); then echo "mount-check: replaced a read-only mount"; exit 1; fi
grep -q "read-only" <<<"$out" || { echo "mount-check: not reported as read-only: $out"; exit 1; }
grep -q '"k": 1400.0' "$mnt/summary.json"
echo "mount-check: mount point outputs OK"
