#!/usr/bin/env bash
# A dolly from the framed knit sample into a close-up where single fibers are about 3 px wide,
# rendered with LOD on and with --no-lod, then per frame: the FLIP between consecutive frames
# (fibra compare) and the mean luma (ffmpeg signalstats YAVG) of both, and their ratios.
# A measurement for issue 10's "LOD that never pops", not a test. Needs ffmpeg.
# Usage: scripts/lod_dolly.sh [FIBRA] [OUTDIR]   (default target/release/fibra, /tmp/lod_dolly)
set -euo pipefail
F=${1:-target/release/fibra}
D=${2:-/tmp/lod_dolly}
mkdir -p "$D/on" "$D/off"
V=(--width 320 --height 240 --msaa 4 --dolly 60 --dolly-to 0.06)
"$F" render "${V[@]}" -o "$D/on/%04d.png"
"$F" render "${V[@]}" --no-lod -o "$D/off/%04d.png"
for m in on off; do
    for i in $(seq 1 59); do
        a=$(printf %04d $((i - 1)))
        b=$(printf %04d "$i")
        "$F" compare "$D/$m/$a.png" "$D/$m/$b.png" 2>&1 | grep -o "mean FLIP [0-9.]*" | awk '{print $3}'
    done >"$D/flip_$m.txt"
    ffmpeg -v error -y -i "$D/$m/%04d.png" \
        -vf "format=rgb24,signalstats,metadata=print:key=lavfi.signalstats.YAVG:file=$D/y_$m.txt" -f null -
    grep -o "YAVG=[0-9.]*" "$D/y_$m.txt" | cut -d= -f2 >"$D/yavg_$m.txt"
done
paste "$D/flip_on.txt" "$D/flip_off.txt" |
    awk '{r = $1 / $2; if (r > m) { m = r; k = NR } s += r}
         END {printf "consecutive-frame FLIP, LOD on / --no-lod: max %.3f (frames %d-%d), mean %.3f\n", m, k - 1, k, s / NR}'
paste "$D/yavg_on.txt" "$D/yavg_off.txt" |
    awk '{d = ($1 - $2) / $2 * 100; a = d < 0 ? -d : d; if (a > m) { m = a; k = NR - 1; v = d }}
         END {printf "mean luma, LOD on vs --no-lod: largest difference %+.2f %% (frame %d)\n", v, k}'
