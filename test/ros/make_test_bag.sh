#!/usr/bin/env bash
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# Renders the small sequence of the rostests (room scene, 320x240, 40
# frames at 30 Hz, deterministic) and converts it to bags, stamps from
# 1700000000 s on:
#   OUT.bag       tum_to_bag: /camera/image_raw, /camera/camera_info, /tf,
#                 /camera/depth_gt (ground-truth depth)
#   OUT_JPEG.bag  the same frames as JPEG CompressedImage
#                 (/camera/image_raw/compressed, no depth)
#   OUT_GT.bag    images and camera_info only (tum_to_bag --no-poses), then
#                 /tf added from groundtruth.txt by add_poses_to_bag (what a
#                 user does with an images-only bag such as EuRoC's)
# usage: make_test_bag.sh RENDER_DATASET TUM_TO_BAG ADD_POSES_TO_BAG OUT.bag OUT_JPEG.bag OUT_GT.bag
set -euo pipefail
if [ $# -ne 6 ]; then
  echo "usage: $0 RENDER_DATASET TUM_TO_BAG ADD_POSES_TO_BAG OUT.bag OUT_JPEG.bag OUT_GT.bag" >&2
  exit 2
fi
render="$1"
to_bag="$2"
add_poses="$3"
out="$4"
out_jpeg="$5"
out_gt="$6"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$(dirname "$out")" "$(dirname "$out_jpeg")" "$(dirname "$out_gt")"
"$render" --scene room --out "$tmp/seq" --frames 40 --width 320 --height 240 --seed 1
# Realistic stamps: the renderer starts at t = 0, which ROS reads as "no
# time" (ros::Time(0) is "latest" for tf2, and sim time starts unset).
for f in rgb.txt groundtruth.txt depth.txt; do
  awk '/^#/ || NF == 0 { print; next } { $1 = sprintf("%.6f", $1 + 1700000000); print }' \
    "$tmp/seq/$f" > "$tmp/seq/$f.shifted"
  mv "$tmp/seq/$f.shifted" "$tmp/seq/$f"
done
"$to_bag" --dataset "$tmp/seq" --out "$tmp/seq.bag"
"$to_bag" --dataset "$tmp/seq" --out "$tmp/seq_jpeg.bag" --image-format jpeg --no-depth
"$to_bag" --dataset "$tmp/seq" --out "$tmp/seq_images.bag" --no-poses --no-depth
"$add_poses" --bag "$tmp/seq_images.bag" --tum "$tmp/seq/groundtruth.txt" --out "$tmp/seq_gt.bag"
mv "$tmp/seq_jpeg.bag" "$out_jpeg"
mv "$tmp/seq_gt.bag" "$out_gt"
mv "$tmp/seq.bag" "$out"
