#!/usr/bin/env bash
# Renders every picture in docs/images (the README's and docs/knit.md's) with the current
# build, by the commands that made them:
#
#   scripts/readme_pictures.sh [NAME ...]
#
# NAME is a picture's file name without extension (knit_sample, alien_sweater, …); none: all
# of them. A picture whose renderer did not change comes out byte-identical (`git status`
# shows what did). Needs a release build (built if missing) and the shared data (FIBRA_DATA,
# default ../shared/data).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
FIBRA="${FIBRA:-$ROOT/target/release/fibra}"
if [ ! -x "$FIBRA" ]; then
    (cd "$ROOT" && cargo build -q --release -p fibra)
fi
DATA="${FIBRA_DATA:-$ROOT/../shared/data}"
BCC="$DATA/bcc"
SHIRT="$DATA/meshes/shirt.obj"
OUT="$ROOT/docs/images"
for f in "$BCC/alien_sweater.bcc" "$BCC/openwork_trellis_pattern.bcc" "$BCC/glove.bcc" "$SHIRT"; do
    [ -f "$f" ] || { echo "error: $f is missing (set FIBRA_DATA)" >&2; exit 1; }
done
# The shirt knitted as the README's "Knit any garment" command knits it.
KNIT=(--course-up --knit-colors stripes --stripe-rows 10)

WANTED=("$@")
NAMES=()
LISTING=1

# picture FILE ARGS...: fibra render ARGS into docs/images/FILE, if asked for (or all are);
# while LISTING, only note its name.
picture() {
    local file="$1"; shift
    if [ "$LISTING" = 1 ]; then
        NAMES+=("${file%.*}")
        return 0
    fi
    if [ "${#WANTED[@]}" -gt 0 ] && [[ " ${WANTED[*]} " != *" ${file%.*} "* ]]; then
        return 0
    fi
    echo "== $file" >&2
    "$FIBRA" render "$@" -o "$OUT/$file"
}

# Every picture, by the command that made it.
pictures() {
    picture knit_sample.png --width 720 --height 540
    picture alien_sweater.png "$BCC/alien_sweater.bcc" --width 720 --height 540
    picture alien_sweater_closeup.png "$BCC/alien_sweater.bcc" --width 560 --height 420 --target 0,0,11.5 --zoom 0.03
    picture openwork_trellis.png "$BCC/openwork_trellis_pattern.bcc" --width 720 --height 540
    picture knit_shirt.png "$SHIRT" "${KNIT[@]}" --azimuth -25 --elevation 15 --zoom 1.05
    picture knit_shirt_seam.png "$SHIRT" "${KNIT[@]}" --width 700 --height 500 --azimuth -25 --elevation 10 --zoom 0.15 --target 0,1.1,0.17
    picture knit_turntable.gif --turntable 24 --fps 10 --width 240 --height 180 --msaa 4 --elevation 15
    picture glove_studio.png "$BCC/glove.bcc" --env builtin:studio --shadows --self-shadows --width 720 --height 540
    picture glove_overcast.png "$BCC/glove.bcc" --env builtin:overcast --shadows --self-shadows --width 720 --height 540
}

pictures
for w in "${WANTED[@]}"; do
    [[ " ${NAMES[*]} " == *" $w "* ]] || { echo "error: no picture '$w' (one of: ${NAMES[*]})" >&2; exit 2; }
done
LISTING=0
pictures
