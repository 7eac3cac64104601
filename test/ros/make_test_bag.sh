#!/usr/bin/env bash
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# Renders the small sequence of the rostests (room scene, 320x240, 40
# frames at 30 Hz, deterministic) and converts it to a bag with ground-truth
# depth (/camera/image_raw, /camera/camera_info, /tf, /camera/depth_gt),
# stamps from 1700000000 s on; with OUT_JPEG.bag also the same frames as
# JPEG CompressedImage (/camera/image_raw/compressed, no depth).
# usage: make_test_bag.sh RENDER_DATASET TUM_TO_BAG OUT.bag [OUT_JPEG.bag]
set -euo pipefail
if [ $# -ne 3 ] && [ $# -ne 4 ]; then
  echo "usage: $0 RENDER_DATASET TUM_TO_BAG OUT.bag [OUT_JPEG.bag]" >&2
  exit 2
fi
render="$1"
to_bag="$2"
out="$3"
out_jpeg="${4:-}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$(dirname "$out")"
"$render" --scene room --out "$tmp/seq" --frames 40 --width 320 --height 240 --seed 1
# Realistic stamps: the renderer starts at t = 0, which ROS reads as "no
# time" (ros::Time(0) is "latest" for tf2, and sim time starts unset).
for f in rgb.txt groundtruth.txt depth.txt; do
  awk '/^#/ || NF == 0 { print; next } { $1 = sprintf("%.6f", $1 + 1700000000); print }' \
    "$tmp/seq/$f" > "$tmp/seq/$f.shifted"
  mv "$tmp/seq/$f.shifted" "$tmp/seq/$f"
done
"$to_bag" --dataset "$tmp/seq" --out "$tmp/seq.bag"
if [ -n "$out_jpeg" ]; then
  mkdir -p "$(dirname "$out_jpeg")"
  "$to_bag" --dataset "$tmp/seq" --out "$tmp/seq_jpeg.bag" --image-format jpeg --no-depth
  mv "$tmp/seq_jpeg.bag" "$out_jpeg"
fi
mv "$tmp/seq.bag" "$out"
