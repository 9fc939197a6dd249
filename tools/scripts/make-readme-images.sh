#!/usr/bin/env bash
# Renders the README pictures of the default horse into docs/images/ with `varen render`:
# the rest pose from the side and the front, parts and muscles coloured, six sampled shapes and
# two poses (neck down, right hind leg lifted; the side view looks at the horse's right).
#   tools/scripts/make-readme-images.sh [BUILD_DIR]      (default: $VAREN_BUILD_DIR or build/)
# $VAREN_CLI and $VAREN_MODEL override the binary and the model (default: the build's).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-${VAREN_BUILD_DIR:-$root/build}}"
cli="${VAREN_CLI:-$build/varen}"
images="$root/docs/images"
model="${VAREN_MODEL:-$build/share/models/horse-default/model.npz}"
[ -n "${VAREN_MODEL:-}" ] || "$root/tools/scripts/build-default-model.sh" "$build" > /dev/null
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$images"

# params.json with the given joints turned (JOINT=rx,ry,rz in degrees), the others at rest. The
# joints are VAREN's 1..37 in order (FORMATS.md); "joint_names" makes `varen render` check them.
joints="Spine Spine1 Spine2 LScapula RScapula LFLeg1 LFLeg2 LFLeg3 LFLeg4 LFToe RFLeg1 RFLeg2 RFLeg3 RFLeg4 RFToe
LBLeg1 LBLeg2 LBLeg3 LBLeg4 LBToe RBLeg1 RBLeg2 RBLeg3 RBLeg4 RBToe Neck Neck1 Neck2 Head Tail1 Tail2 Tail3 Tail4
Tail5 Mouth LEar REar"
pose_params() {
  echo $joints | awk -v spec="$*" '
    BEGIN { n = split(spec, items, " "); for (i = 1; i <= n; ++i) { split(items[i], kv, "="); angle[kv[1]] = kv[2] } }
    {
      rad = 3.14159265358979 / 180
      printf "{\n  \"joint_names\": ["
      for (j = 1; j <= NF; ++j) printf "\"%s\"%s", $j, j < NF ? ", " : "],\n"
      printf "  \"body_pose\": [\n"
      for (j = 1; j <= NF; ++j) {
        split($j in angle ? angle[$j] : "0,0,0", a, ",")
        printf "    [%.9f, %.9f, %.9f]%s\n", a[1] * rad, a[2] * rad, a[3] * rad, j < NF ? "," : ""
      }
      printf "  ]\n}\n"
    }'
}

render() { "$cli" render --model "$model" "$@"; }

render --view side,front --out "$images/rest.png"
render --view side,front --colors parts --out "$images/rest-parts.png"
render --view side,three-quarter --colors muscles --out "$images/muscles.png"
render --view side --columns 3 --width 600 --height 450 --same-scale \
  --betas=-2 --betas=2 --betas=0,-2 --betas=0,2 --betas=1.5,1.5,0,0,0,0,0,0,0,0,0,1,1,1,1 --betas=-1.5,-1,1,0,0,0,0,0,0,0,2,0,0,0,0,2 \
  --out "$images/shapes.png"
pose_params Neck=0,0,-30 Neck1=0,0,-25 Neck2=0,0,-20 Head=0,0,10 > "$work/neck-down.json"
pose_params RBLeg1=0,0,12 RBLeg2=0,0,-30 RBLeg3=0,0,50 RBLeg4=0,0,-25 RBToe=0,0,-10 > "$work/hind-leg.json"
render --view side --columns 2 --params "$work/neck-down.json" --params "$work/hind-leg.json" --out "$images/poses.png"
echo "make-readme-images: wrote $(ls "$images" | tr '\n' ' ')"
