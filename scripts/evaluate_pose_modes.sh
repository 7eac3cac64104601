#!/usr/bin/env bash
# The pose modes' accuracy table of docs/pose_modes.md: given and refine on
# rendered scenes with mocap-like pose noise (sigma 0.3 deg / 3 mm per axis
# and frame) at the renderer's speed (about 13 mm per frame) and at 3 mm per
# frame, and on the real TUM fr3_teddy frames (motion-capture poses, the
# sensor's depth as ground truth) when ../shared/data is there.
# Usage: bash scripts/evaluate_pose_modes.sh [OUT_DIR]   (default out/pose_modes)
# Needs the package built (scripts/run_demo.sh or run_tests.sh builds it).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out="${1:-$FDM_REPO/out/pose_modes}"
mkdir -p "$out"
bin="$FDM_WS/devel/lib/fpga_depth_mapper"
for t in render_dataset offline_mapper evaluate_depth; do
  [ -x "$bin/$t" ] || { fdm_log "$bin/$t missing: build first (bash scripts/run_tests.sh)"; exit 1; }
done
threads="${FDM_THREADS:-2}"

# evaluate RESULT DATASET -> "median within10 density"
evaluate() {
  "$bin/evaluate_depth" --result "$1" --dataset "$2" 2>/dev/null | awk '/^EVAL/ {
    for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
    printf "%.2f %% / %.1f %% / %.3f", 100 * v["median_rel_err"], 100 * v["within10"], v["density"] }'
}

# row NAME DATASET: given and refine on DATASET
row() {
  local name=$1 data=$2 cells=()
  for mode in given refine; do
    local res="$out/${name}_$mode"
    "$bin/offline_mapper" --dataset "$data" --out "$res" --poses "$mode" --threads "$threads" \
      --force --quiet --no-hardware-model --no-preview > "$res.summary" 2>&1 || true
    cells+=("$(evaluate "$res" "$data")")
  done
  local outcomes
  outcomes=$(grep -o "tracked=[0-9]* refine_fell_back=[0-9]*" "$out/${name}_refine.summary" | tr ' ' ',')
  printf '| %s | %s | %s | %s |\n' "$name" "${cells[0]}" "${cells[1]}" "$outcomes"
}

echo "| sequence | given: median / within 10 % / density | refine | refine outcomes |"
echo "|---|---|---|---|"
for scene in room desk corridor; do
  for speed in normal slow; do
    data="$out/data_${scene}_$speed"
    fps=30
    # The renderer's path takes the same time at any frame rate: 130 fps
    # over it is about 3 mm per frame, stamped at 130 Hz.
    [ "$speed" = slow ] && fps=130
    [ -f "$data/rgb.txt" ] || "$bin/render_dataset" --scene "$scene" --frames 80 --fps "$fps" \
      --threads "$threads" --pose-jitter 0.3,0.003 --out "$data" > /dev/null 2>&1
    row "${scene}_${speed}" "$data"
  done
done
teddy="$FDM_REPO/../shared/data/tum_fr3_teddy"
if [ -f "$teddy/rgb.txt" ]; then
  row tum_fr3_teddy "$teddy"
else
  fdm_log "no $teddy: the real sequence is left out"
fi
