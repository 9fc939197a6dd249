#!/usr/bin/env bash
# The learning benchmark (docs/BENCHMARKS.md "Learning"): simulated horses posed by the default
# model WITH its designed muscle deformer are the ground truth; they are registered with the same
# model WITHOUT the deformer (`varen model export --no-muscles`), so the refined registrations carry
# the muscle deformation; then `varen learn` learns the shape space and the three deformers from
# them and compares the deformers on the held-out frames, against the designed deformer and the
# true surfaces too.
#   tools/scripts/learn-benchmark.sh [BUILD_DIR] [WORK_DIR]
# WORK_DIR (default: a new temporary folder, kept) holds data/, out/ and the models; a stage whose
# output exists there is not run again. $HORSES (8), $SEQUENCES per horse (1, each another motion),
# $FRAMES per sequence (48), $HOLDOUT_EVERY (10),
# $HOLDOUT_HORSE (the last horse), $POINTS per simulated frame (80000: a prototype cleaned to fewer
# than the 20000 points registration resamples to fails, and 60000 left half of them short) and
# $THREADS (2) set the run; the defaults train on 7 horses x 43 frames = 301 frames. $MUSCLE_GAIN
# (1) multiplies the designed deformer's offsets in the ground truth (`varen model export
# --muscle-gain`): the default horse's are a quarter of a millimetre RMS on these motions. The run uses
# share/configs/learn_register.json: every prototype gets a personal shape. $TARGETS chooses what
# the learners and the evaluation read as each tracked frame's registration: `registrations` (the
# default: the run's refined meshes and fitted params), or, to tell which part of the registration
# keeps them from the designed deformer, a copy of the run (WORK_DIR/out-$TARGETS) with the true
# meshes (`true-meshes`), the true params (`true-params`) or both (`true-meshes-and-params`) of the
# simulator put in place of the tracked frames' refined.ply and params.json. Prints the wall time of
# every stage.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-${VAREN_BUILD_DIR:-$root/build}}"
work="${2:-$(mktemp -d)}"
cli="${VAREN_CLI:-$build/varen}"
model="${VAREN_MODEL:-$build/share/models/horse-default/model.npz}"
horses="${HORSES:-8}"
sequences="${SEQUENCES:-1}"
frames="${FRAMES:-48}"
every="${HOLDOUT_EVERY:-10}"
threads="${THREADS:-2}"
points="${POINTS:-80000}"
gain="${MUSCLE_GAIN:-1}"
targets="${TARGETS:-registrations}"
held_out="${HOLDOUT_HORSE:-$(printf 'horse_%03d' $((horses - 1)))}"
[ -x "$cli" ] || { echo "error: $cli: no varen binary (build it, or set VAREN_CLI)" >&2; exit 1; }
case "$targets" in
  registrations|true-meshes|true-params|true-meshes-and-params) ;;
  *) echo "error: TARGETS=$targets: expected registrations, true-meshes, true-params or true-meshes-and-params" >&2; exit 2 ;;
esac
[ -f "$model" ] || { echo "error: $model: no model (tools/scripts/build-default-model.sh $build, or set VAREN_MODEL)" >&2; exit 1; }
mkdir -p "$work"
echo "date:    $(date -u '+%Y-%m-%d %H:%M UTC'); $(nproc) cores; load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "work:    $work ($horses horses x $sequences sequences x $frames frames, every ${every}th frame and $held_out held out, $threads threads, muscle gain $gain, targets $targets)"

stage() {  # stage NAME OUTPUT COMMAND...: runs COMMAND unless OUTPUT exists, prints its wall time.
  local name="$1" output="$2"; shift 2
  if [ -e "$output" ]; then echo "$name: kept $output"; return; fi
  local start end
  start="$(date +%s.%N)"
  "$@" > "$work/$name.log" 2>&1 || { cat "$work/$name.log" >&2; exit 1; }
  end="$(date +%s.%N)"
  awk -v n="$name" -v s="$start" -v e="$end" 'BEGIN { printf "%-22s %8.1f s\n", n ":", e - s }'
}

holdout=(--holdout-every "$every" --holdout-horse "$held_out")
stage fit-model "$work/fit-model.npz" "$cli" model export --model "$model" --no-muscles --out "$work/fit-model.npz"
truth="$model"
if [ "$gain" != 1 ]; then
  truth="$work/truth-model.npz"
  stage truth-model "$truth" "$cli" model export --model "$model" --muscle-gain "$gain" --out "$truth"
fi
stage synth "$work/data/ground-truth" "$cli" synth dataset --model "$truth" --out "$work/data" --horses "$horses" \
  --sequences-per-horse "$sequences" --frames "$frames" --points-per-frame "$points" --threads "$threads"
stage register "$work/out/summary.json" "$cli" register "$work/data" --out "$work/out" --model "$work/fit-model.npz" \
  --config "$root/share/configs/learn_register.json" --threads "$threads" --quiet
run="$work/out"
# The run with the simulator's truth in place of the tracked frames' registrations: hard links but
# for the swapped files, so the copy costs little.
swap_truth() {
  rm -rf "$run.tmp"
  cp -al "$work/out" "$run.tmp"
  rm -f "$run.tmp"/learned-* "$run.tmp"/learn-evaluation*
  local dir name sequence horse truth_stem
  for dir in "$run.tmp"/horse_*/sequences/*/frame_*; do
    [ -f "$dir/refined.ply" ] || continue
    name="$(basename "$dir")"; sequence="$(basename "$(dirname "$dir")")"
    horse="$(basename "$(dirname "$(dirname "$(dirname "$dir")")")")"
    truth_stem="$work/data/ground-truth/$horse/sequences/$sequence/$name"
    if [ "$targets" != true-params ]; then rm "$dir/refined.ply"; cp "$truth_stem.mesh.ply" "$dir/refined.ply"; fi
    if [ "$targets" != true-meshes ]; then rm "$dir/params.json"; cp "$truth_stem.params.json" "$dir/params.json"; fi
  done
  mv "$run.tmp" "$run"
}
if [ "$targets" != registrations ]; then
  run="$work/out-$targets"
  stage "swap-$targets" "$run" swap_truth
fi
stage "learn-shape-$targets" "$run/learned-shape.npz" "$cli" learn shape "$run" --holdout-horse "$held_out"
for kind in pose-blend-shapes star muscles; do
  stage "learn-$kind-$targets" "$run/learned-$kind.npz" "$cli" learn deformations "$run" --kind "$kind" "${holdout[@]}"
done
# The designed deformer is a row too: what the deformer the data was made with does on these
# registrations bounds what a learned one can.
rows=()
for kind in smpl=pose-blend-shapes star=star muscles=muscles; do rows+=(--row "${kind%%=*}=$run/learned-${kind#*=}.npz"); done
stage "learn-evaluate-$targets" "$run/learn-evaluation.md" "$cli" learn evaluate "$run" "${holdout[@]}" "${rows[@]}" \
  --row "designed=$truth" --reference-model "$truth" --ground-truth "$work/data/ground-truth" --threads "$threads"
for kind in pose-blend-shapes star muscles; do
  grep -E "^(pose|star|muscles|held out|[0-9.]+ s)" "$work/learn-$kind-$targets.log" 2>/dev/null || true
done
grep -E "^(  mean|[0-9]+ prototypes)" "$work/learn-shape-$targets.log" 2>/dev/null || true
cat "$run/learn-evaluation.md"
