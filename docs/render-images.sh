#!/usr/bin/env bash
# Regenerates every rendered image in README.md and docs/ with the commands
# the pages show. Run from the repository root; models come from
# $PROJTEX_MODELS or ../shared/models.
set -euo pipefail
cd "$(dirname "$0")/.."
models="${PROJTEX_MODELS:-$(pwd)/../shared/models}"
engine="$models/2CylinderEngine/2CylinderEngine.gltf"
cargo build --release
p=target/release/projtex

# README: the built-in assembly and the engine, default style, 1024×768.
$p render --out docs/default-scene.png
$p render "$engine" --out docs/engine.png

# README: the shading models on the built-in assembly, and the Fig. 9-style mix.
for m in gradient phong gooch cel; do
  $p render --shading "$m" --width 512 --height 384 --out "docs/shading-$m.png"
done
$p render --style docs/shading-mixed.json --width 512 --height 384 --out docs/shading-mixed.png

# docs/bounds.md: the engine with each direction source.
for s in oobb aabb diameter oobb-symmetric; do
  $p render "$engine" --style "docs/bounds-$s.json" --out "docs/bounds-$s.png" --width 800 --height 600
done

# docs/interaction.md: the replay scripts (each also writes its screenshots).
for s in select manipulate gradient; do
  $p render --script "docs/scripts/$s.json" --out "docs/interaction/$s.png"
done

# docs/defaults.md: each shared model with the paper's initial styles and with auto.
for pair in "assembly:" "engine:$engine" \
            "truck:$models/OpenMATERIAL_truck/truck_example.gltf" "toycar:$models/ToyCar/ToyCar.gltf" \
            "hospital:$models/WestRiverSideHospital/electrical.gltf" \
            "gearbox:$models/GearboxAssy-draco/GearboxAssy.gltf"; do
  n=${pair%%:*}; f=${pair#*:}
  $p render $f --width 512 --height 384 --out "docs/defaults/$n-auto.png"
  $p render $f --width 512 --height 384 --out "docs/defaults/$n-paper.png" --style docs/defaults/paper.json
done

# docs/beyond/ramps.md: a colour ramp on the engine, a checker on the built-in
# assembly and a hatching texture on the engine.
$p render "$engine" --style docs/beyond/ramp.json --out docs/beyond/ramp-engine.png
$p render --style docs/beyond/checker.json --out docs/beyond/checker-builtin.png
$p render "$engine" --style docs/beyond/hatch.json --out docs/beyond/hatch-engine.png

# docs/beyond/segment.md: ToyCar as loaded and segmented.
car="$models/ToyCar/ToyCar.gltf"
$p render "$car" --out docs/beyond/segment-toycar-before.png --width 800 --height 600
$p render "$car" --segment components --out docs/beyond/segment-toycar-components.png --width 800 --height 600
$p render "$car" --segment angle=30 --out docs/beyond/segment-toycar-angle30.png --width 800 --height 600

# docs/beyond/bands.md: metric bands, contour lines and the legend on the engine.
$p render "$engine" --style docs/beyond/bands-engine.json --legend --legend-unit mm --out docs/beyond/bands-engine.png
$p render "$engine" --style docs/beyond/bands-plain.json --out docs/beyond/bands-plain.png

# README "Views, projections and figures": the named views in both
# projections, the isometric view without anti-aliasing, and transparent
# over blue.
for v in front right top iso dimetric trimetric; do
  $p render --view "$v" --projection orthographic --width 320 --height 240 --out "docs/views/$v.png"
  $p render --view "$v" --width 320 --height 240 --out "docs/views/$v-perspective.png"
done
$p render --view iso --samples 1 --width 320 --height 240 --out docs/views/iso-aliased.png
$p render --view iso --transparent --width 320 --height 240 --out docs/views/iso-transparent.png
convert docs/views/iso-transparent.png -background '#3a6ea5' -flatten docs/views/transparent-over-blue.png
rm docs/views/iso-transparent.png
