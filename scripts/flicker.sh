#!/usr/bin/env bash
# Flicker on a slow wave (issue 10 point 2): the knit sample under --animate wave, rendered
# with temporal coherence (fibra's default) and with --no-coherence (arc length and frames
# rebuilt every frame), then the mean FLIP between consecutive frames (fibra compare) of each.
# A measurement, not a test.
# Usage: scripts/flicker.sh [FIBRA] [OUTDIR] [DEFORMATION AMPLITUDE]
#        (default target/release/fibra, /tmp/flicker, wave 0.02)
set -euo pipefail
F=${1:-target/release/fibra}
D=${2:-/tmp/flicker}
DEF=${3:-wave}
AMP=${4:-0.02}
N=24
mkdir -p "$D/coherent" "$D/rebuilt"
V=(--width 480 --height 360 --msaa 4 --zoom 0.3 --animate $DEF --amplitude $AMP --frames $N --period 96)
"$F" render "${V[@]}" -o "$D/coherent/%04d.png"
"$F" render "${V[@]}" --no-coherence -o "$D/rebuilt/%04d.png"
for m in coherent rebuilt; do
    for i in $(seq 1 $((N - 1))); do
        a=$(printf %04d $((i - 1)))
        b=$(printf %04d "$i")
        "$F" compare "$D/$m/$a.png" "$D/$m/$b.png" 2>&1 | grep -o "mean FLIP [0-9.]*" | awk '{print $3}'
    done >"$D/flip_$m.txt"
    awk -v m=$m '{s += $1; if ($1 > x) x = $1} END {printf "%-9s consecutive-frame FLIP: mean %.4f, max %.4f over %d pairs\n", m, s / NR, x, NR}' "$D/flip_$m.txt"
done
