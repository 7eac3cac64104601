#!/usr/bin/env bash
# The main job on the embedded default: installs what is needed, builds the
# package, renders the default synthetic sequence (scene "room", 640x480,
# with ground-truth depth), maps it with offline_mapper (emulation backend)
# and evaluates the keyframe depth maps against the ground truth, writing
# PNG panels. Works from any directory.
#
# Environment: FDM_DEMO_OUT (default <repo>/out/demo), FDM_DEMO_SCENE (room),
# FDM_DEMO_FRAMES (60), plus those of common.sh.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out="${FDM_DEMO_OUT:-$FDM_REPO/out/demo}"
scene="${FDM_DEMO_SCENE:-room}"
frames="${FDM_DEMO_FRAMES:-60}"

fdm_install_deps
fdm_build
fdm_source_ws

dataset="$out/dataset_$scene"
result="$out/map_$scene"
if [ ! -f "$dataset/rgb.txt" ] || [ "$(grep -vc '^#' "$dataset/rgb.txt")" -ne "$frames" ]; then
  fdm_log "rendering scene '$scene' ($frames frames) into $dataset"
  rm -rf "$dataset"
  "$(fdm_bin render_dataset)" --scene "$scene" --frames "$frames" --out "$dataset" \
    --preview "$out/${scene}_preview.png"
fi

fdm_log "mapping $dataset"
rm -rf "$result"
"$(fdm_bin offline_mapper)" --dataset "$dataset" --out "$result" --backend emulation --mode parallel

fdm_log "evaluating against the ground truth"
"$(fdm_bin evaluate_depth)" --result "$result" --dataset "$dataset" --panels "$result/eval" \
  | tee "$result/eval_summary.txt"

fdm_log "done. Look at:"
fdm_log "  $out/${scene}_preview.png      (rendered input)"
fdm_log "  $result/preview/              (keyframe depth previews)"
fdm_log "  $result/eval/                 (image | GT | estimate | error panels)"
fdm_log "  $result/map.ply               (point cloud of all keyframes)"
