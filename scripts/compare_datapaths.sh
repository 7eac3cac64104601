#!/usr/bin/env bash
# Accuracy of the fixed datapath against the float one on the same input
# (hw/README.md "Fixed-point datapath"): the rendered scenes room, desk and
# corridor (640x480, ground-truth depth: evaluate_depth) and EuRoC MH_05
# (consecutive-keyframe consistency: keyframe_consistency). Prints one
# markdown table; the per-run outputs stay in WORK.
#
#   bash scripts/compare_datapaths.sh [--frames N] [--work DIR] [--threads T] [--euroc DIR]
#
# Needs the built tools on PATH or in $FDM_WS/devel/lib/fpga_depth_mapper.
set -euo pipefail
frames=50
work=/tmp/fdm_datapaths
threads=2
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
euroc="$here/../shared/data/euroc_mh05"
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) frames="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --euroc) euroc="$2"; shift 2 ;;
    *) echo "usage: $0 [--frames N] [--work DIR] [--threads T] [--euroc DIR]" >&2; exit 2 ;;
  esac
done
if [ -n "${FDM_WS:-}" ] && [ -d "$FDM_WS/devel/lib/fpga_depth_mapper" ]; then
  export PATH="$FDM_WS/devel/lib/fpga_depth_mapper:$PATH"
fi
mkdir -p "$work"

field() {  # field NAME LINE: the value of NAME=... in LINE
  echo "$2" | tr ' ' '\n' | sed -n "s/^$1=//p"
}

echo "| data | datapath | density | median rel. error | mean rel. error | within 10 % |"
echo "|---|---|---:|---:|---:|---:|"
for scene in room desk corridor; do
  data="$work/$scene"
  [ -f "$data/rgb.txt" ] || render_dataset --scene "$scene" --frames "$frames" --out "$data" >/dev/null
  for dp in float fixed; do
    out="$work/${scene}_$dp"
    offline_mapper --dataset "$data" --out "$out" --force --mode parallel --threads "$threads" \
      --frames "$frames" --datapath "$dp" --no-preview --quiet >/dev/null
    line="$(evaluate_depth --result "$out" --dataset "$data" --no-panels | grep '^EVAL ')"
    printf "| %s | %s | %.4f | %.3f %% | %.3f %% | %.2f %% |\n" "$scene" "$dp" \
      "$(field density "$line")" "$(echo "$(field median_rel_err "$line") * 100" | bc -l)" \
      "$(echo "$(field mean_rel_err "$line") * 100" | bc -l)" \
      "$(echo "$(field within10 "$line") * 100" | bc -l)"
  done
done
if [ -f "$euroc/rgb.txt" ]; then
  echo
  echo "| EuRoC MH_05 consecutive keyframes | datapath | pairs | overlap | median rel. disagreement | mean | within 5 % |"
  echo "|---|---|---:|---:|---:|---:|---:|"
  for dp in float fixed; do
    out="$work/euroc_mh05_$dp"
    offline_mapper --dataset "$euroc" --out "$out" --force --mode parallel --threads "$threads" \
      --datapath "$dp" --no-preview --quiet >/dev/null
    line="$(keyframe_consistency --result "$out" --dataset "$euroc" | grep '^CONSISTENCY ')"
    printf "| MH_05 (%s frames) | %s | %s | %s | %.3f %% | %.3f %% | %.2f %% |\n" \
      "$(grep -vc '^#' "$euroc/rgb.txt")" "$dp" "$(field pairs "$line")" "$(field overlap "$line")" \
      "$(echo "$(field median_rel "$line") * 100" | bc -l)" \
      "$(echo "$(field mean_rel "$line") * 100" | bc -l)" \
      "$(echo "$(field within5 "$line") * 100" | bc -l)"
  done
fi
