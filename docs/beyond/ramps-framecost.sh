#!/usr/bin/env bash
# Frame cost of colour ramps and textures against the plain gradient, interleaved
# (docs/beyond/ramps.md). Run from the repository root after cargo build --release.
# Prints: scene style round gbuffer_gpu_ms frame_gpu_ms (medians over 10 frames).
p=target/release/projtex
models="${PROJTEX_MODELS:-$(pwd)/../shared/models}"
engine="$models/2CylinderEngine/2CylinderEngine.gltf"
for round in 1 2 3; do
  for scene in builtin engine; do
    for style in plain ramp checker hatch; do
      args=()
      [ "$scene" = engine ] && args+=("$engine")
      [ "$style" != plain ] && args+=(--style "docs/beyond/$style.json")
      $p render "${args[@]}" --frames 10 --json --out "${TMPDIR:-/tmp}/projtex-framecost.png" | python3 -c "
import json,sys; d=json.load(sys.stdin); ps=d['passes']
g=[x['gpu_ms'] for x in ps if x['name']=='gbuffer'][0]; t=sum(x['gpu_ms'] for x in ps)
print('$scene $style $round %.2f %.2f' % (g, t))"
    done
  done
done
