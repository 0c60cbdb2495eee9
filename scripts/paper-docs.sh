#!/usr/bin/env bash
# Regenerates docs/paper/ (report.md and the figures it links) from `wsmap paper` with the
# f64 CPU backend, so the committed report is reproducible bit for bit.
#   scripts/paper-docs.sh          rewrite docs/paper/
#   scripts/paper-docs.sh --check  fail if docs/paper/report.md is stale (CI)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=./target/release/wsmap
[ -x "$bin" ] || cargo build --locked --release
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" paper --backend cpu --quiet -o "$tmp/paper" 2>/dev/null
if [ "${1:-}" = "--check" ]; then
  if ! diff -u docs/paper/report.md "$tmp/paper/report.md"; then
    echo "docs/paper/report.md is stale: run scripts/paper-docs.sh and commit" >&2
    exit 1
  fi
  exit 0
fi
rm -rf docs/paper
mkdir -p docs/paper
cp "$tmp/paper/report.md" docs/paper/
grep -o '](\([^)]*\.png\))' "$tmp/paper/report.md" | sed 's/^](//; s/)$//' | sort -u | while read -r f; do
  mkdir -p "docs/paper/$(dirname "$f")"
  cp "$tmp/paper/$f" "docs/paper/$f"
done
echo "docs/paper updated"
