#!/usr/bin/env bash
# Renders one battery of images with two projtex binaries and compares them
# pixel by pixel: every docs image (docs/render-images.sh's commands, the
# replay scripts' screenshots among them), the held-out models, and the
# render options one at a time. Prints one line per image that differs
# (pixels differing at all, and by more than 1/255) and a summary.
#
#   scripts/compare-renders.sh OLD_BINARY NEW_BINARY [OUT_DIR]
#
# Needs ImageMagick's `compare`. Models come from $PROJTEX_MODELS or
# ../shared/models.
set -euo pipefail
cd "$(dirname "$0")/.."
old=$(realpath "$1")
new=$(realpath "$2")
out=${3:-$(mktemp -d)}
models="${PROJTEX_MODELS:-$(pwd)/../shared/models}"
engine="$models/2CylinderEngine/2CylinderEngine.gltf"
car="$models/ToyCar/ToyCar.gltf"
mkdir -p "$out/old" "$out/new"

# r NAME ARGS...: renders NAME.png with both binaries.
r() {
  local name=$1
  shift
  for side in old new; do
    local bin=$old
    [ "$side" = new ] && bin=$new
    "$bin" render "$@" --out "$out/$side/$name.png" >/dev/null 2>"$out/$side/$name.log" ||
      { cat "$out/$side/$name.log"; exit 1; }
  done
}

r default
r engine "$engine"
for m in gradient phong gooch cel; do
  r "shading-$m" --shading "$m" --width 512 --height 384
done
r shading-mixed --style docs/shading-mixed.json --width 512 --height 384
for s in oobb aabb diameter oobb-symmetric; do
  r "bounds-$s" "$engine" --style "docs/bounds-$s.json" --width 800 --height 600
done
for s in select manipulate gradient; do
  r "script-$s" --script "docs/scripts/$s.json"
done
for pair in "assembly:" "engine:$engine" \
  "truck:$models/OpenMATERIAL_truck/truck_example.gltf" "toycar:$car" \
  "hospital:$models/WestRiverSideHospital/electrical.gltf" \
  "gearbox:$models/GearboxAssy-draco/GearboxAssy.gltf"; do
  n=${pair%%:*}
  f=${pair#*:}
  # shellcheck disable=SC2086 # an empty $f is the built-in assembly
  r "$n-auto" $f --width 512 --height 384
  # shellcheck disable=SC2086
  r "$n-paper" $f --width 512 --height 384 --style docs/defaults/paper.json
done
r ramp-engine "$engine" --style docs/beyond/ramp.json
r checker-builtin --style docs/beyond/checker.json
r hatch-engine "$engine" --style docs/beyond/hatch.json
r segment-components "$car" --segment components --width 800 --height 600
r segment-angle30 "$car" --segment angle=30 --width 800 --height 600
r bands-engine "$engine" --style docs/beyond/bands-engine.json --legend --legend-unit mm
r bands-plain "$engine" --style docs/beyond/bands-plain.json
for v in front right top iso dimetric trimetric; do
  r "view-$v-ortho" --view "$v" --projection orthographic --width 320 --height 240
  r "view-$v" --view "$v" --width 320 --height 240
done
# The options one at a time, on the built-in assembly and the engine.
for s in 1 4 36; do
  r "samples-$s" --samples "$s" --width 512 --height 384
done
r transparent --transparent --width 512 --height 384
r transparent-msaa --transparent --samples 4 --width 512 --height 384
for e in separate tile-16x16 tile-32x8; do
  r "enhance-$e" --enhance "$e" --width 512 --height 384
  r "enhance-$e-gooch" --enhance "$e" --shading gooch --width 512 --height 384
done
r separate-msaa --enhance separate --samples 4 --width 512 --height 384
r no-edges --no-edges --width 512 --height 384
r no-unsharp --no-unsharp --width 512 --height 384
r no-enhance --no-edges --no-unsharp --width 512 --height 384
r gooch-no-edges --shading gooch --no-edges --width 512 --height 384
for via in push indirect; do
  r "via-$via" --objects-via "$via" --width 512 --height 384
  r "via-$via-mixed" --objects-via "$via" --style docs/shading-mixed.json --width 512 --height 384
  r "via-$via-engine-ramp" "$engine" --objects-via "$via" --style docs/beyond/ramp.json --width 512 --height 384
done
r analytic-curves "$engine" --analytic-curves --style docs/beyond/ramp.json --width 512 --height 384
r highlight --highlight 3,5,7 --width 512 --height 384
r highlight-gooch --highlight 3,5 --shading gooch --width 512 --height 384
r highlight-separate --highlight 2 --enhance separate --width 512 --height 384
r ortho-engine "$engine" --projection orthographic --view iso --width 512 --height 384

total=0
differ=0
for a in "$out"/old/*.png; do
  n=$(basename "$a")
  b="$out/new/$n"
  total=$((total + 1))
  if cmp -s "$a" "$b"; then
    continue
  fi
  # Decoded pixels may still agree where the files differ.
  any=$(compare -metric AE "$a" "$b" null: 2>&1 || true)
  if [ "$any" = 0 ]; then
    continue
  fi
  differ=$((differ + 1))
  above=$(compare -metric AE -fuzz 0.4% "$a" "$b" null: 2>&1 || true)
  size=$(identify -format '%[fx:w*h]' "$a")
  echo "$n: $any of $size pixels differ, $above by more than 1/255"
done
echo "$total images compared, $differ differ ($out)"
