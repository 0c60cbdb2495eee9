#!/usr/bin/env bash
# Regenerates the images the README shows (docs/*.png) from the commands the README states,
# with the f64 CPU backend:
#   scripts/docs-images.sh            rewrite docs/*.png
#   scripts/docs-images.sh --out DIR  write them into DIR instead (tests/docs_images.rs compares
#                                     DIR with docs/ and fails when an image is stale)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${WSMAP_BIN:-./target/release/wsmap}
[ -x "$bin" ] || cargo build --locked --release
dest=docs
if [ "${1:-}" = "--out" ]; then dest=$2; mkdir -p "$dest"; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
run() { "$bin" "$@" --backend cpu --quiet 2>/dev/null; }
# The README's main job and its three pictures.
run --k 1300 --ls 0.6 -o "$tmp/map"
cp "$tmp/map/xz_y0_t_min.png" "$dest/map_xz_y0_t_min.png"
cp "$tmp/map/xy_z0.8044_category.png" "$dest/map_xy_mid_category.png"
cp "$tmp/map/view_3d.png" "$dest/map_view_3d.png"
# The README's fixed-cylinder sweep.
run sweep --k 200..=6000 --k-num 59 --ls 0.3..=1.5 --ls-num 61 \
  --task cylinder:r=0.15,top=0.75,bottom=0.85 --grid 16 --min-height 0.05 -o "$tmp/sweep"
cp "$tmp/sweep/t_min.png" "$dest/sweep_t_min.png"
# The README's design-space study: base radius × mass × acceleration, small multiples and k_min.
run sweep --k 200..=6000 --k-num 30 --ls 0.3..=1.5 --ls-num 25 \
  --task cylinder:r=0.15,top=0.75,bottom=0.85 --grid 12 --min-height 0.05 \
  --base-radius 0.26,0.31,0.36 --mass 0.4,0.8 --accel 3g,5g -o "$tmp/space"
cp "$tmp/space/t_min.png" "$dest/space_t_min.png"
cp "$tmp/space/k_min_base_radius.png" "$dest/space_k_min_base_radius.png"
# The README's trajectory (eq. 44).
run traj --path paper -o "$tmp/traj"
cp "$tmp/traj/tensions.png" "$dest/traj_paper_tensions.png"
# The README's cable camera map.
run --config examples/cable_camera.toml --box=-2,2,-1.5,1.5,0.2,3 --grid 48 -o "$tmp/camera"
cp "$tmp/camera/xz_mid_category.png" "$dest/cable_camera_xz_category.png"
# The README's 6-DOF robot (IPAnema 1) at its reference orientation.
run --config examples/ipanema1.toml --grid 40 --mesh none -o "$tmp/ipanema1"
cp "$tmp/ipanema1/xz_mid_accel_max.png" "$dest/ipanema1_xz_accel_max.png"
echo "docs images written to $dest"
