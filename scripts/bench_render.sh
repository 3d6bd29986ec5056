#!/usr/bin/env bash
# Frame times of the real-time renderer (issue 3's benchmark): three shared models at
# 1280x720, automatic full-view camera, all components on, LOD on and off. Prints one line per
# run from `fibra render --stats` (steady-state wall time per frame after a warm-up frame) and
# the process CPU time (user + sys, from /usr/bin/time when installed: the steadier figure on
# a shared machine). FIBRA=path/to/fibra benchmarks another build (e.g. a copy of an older one);
# ARGS="--no-halo" adds options to every render.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${FIBRA_DATA:-../shared/data}"
frames="${FRAMES:-4}"
fibra="${FIBRA:-./target/release/fibra}"
[ -n "${FIBRA:-}" ] || cargo build --release -q -p fibra
timer=()
[ -x /usr/bin/time ] && timer=(/usr/bin/time -f 'cpu %U+%S s' -o /tmp/bench_time.txt)
for m in openwork_trellis_pattern glove alien_sweater_cables; do
    for lod in "" "--no-lod"; do
        printf '%-26s %-9s ' "$m" "${lod:---lod}"
        "${timer[@]}" "$fibra" render "$data/bcc/$m.bcc" -o "/tmp/bench_$m.png" \
            --width 1280 --height 720 --frames "$frames" --stats $lod ${ARGS:-} 2>&1 | grep '^patches' | tr -d '\n'
        [ ${#timer[@]} -gt 0 ] && printf ' | %s' "$(cat /tmp/bench_time.txt)"
        echo
    done
done
