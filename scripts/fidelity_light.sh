#!/usr/bin/env bash
# The real-time shading against the path tracer with one fiber material on both sides (issue
# 11): the nine straight yarns and the knit swatch of scripts/fidelity.sh, under the classic
# light (directional + constant ambient) and under an environment (default builtin:studio),
# real-time simple and --pbr, all with --shadows --self-shadows, against `fibra reference`
# (Mitsuba 3, hair BSDF of the same FiberMaterial). The exact-geometry reference (simple
# shading as `reference --exact` defaults, and --pbr with --shadows --self-shadows) is measured
# under both lights (under the environment with its lights, their shadow maps, SH and ambient
# table, as the real-time pass).
# Prints a TSV: FLIP against the path tracer at --spp (default 64), and FLIP of a 16-spp path
# trace against it (the Monte Carlo noise at 16 spp).
# --trellis adds the trellis middle view (openwork_trellis_pattern.bcc from FIBRA_DATA, default
# ../shared/data; --zoom 0.0913) under the environment only: about 15 minutes more here (the
# exact --pbr pass draws 28.7 M segments into eight shadow layers; Mitsuba loads 1.3 GB).
# --views LIST adds views of scripts/fidelity.sh under the environment only, with its framing
# (comma-separated: trellis_close, trellis_middle, trellis_far, glove_middle, glove_far,
# alien_middle, alien_far; the trellis zooms by the yarn's width on screen as fidelity.sh,
# 0.0329 / 0.1096 at 160 px; glove middle --zoom 0.2, alien middle 0.17, far: the whole model).
# Expensive: the exact --pbr pass took 4-31 min per trellis / glove view on 2 cores; the alien
# sweater's path trace (323 M vertices) needs more than the 23 GB of memory that machine has.
#   scripts/fidelity_light.sh [--out DIR] [--spp N] [--size WxH] [--env SPEC] [--trellis]
#                             [--views LIST]
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="$ROOT/target/fidelity/light"; SPP=64; W=160; H=120; ENV=builtin:studio; TRELLIS=0; VIEWS=""
while [ $# -gt 0 ]; do
    case "$1" in
        --out) OUT="$2"; shift ;;
        --spp) SPP="$2"; shift ;;
        --size) W="${2%x*}"; H="${2#*x}"; shift ;;
        --env) ENV="$2"; shift ;;
        --trellis) TRELLIS=1 ;;
        --views) VIEWS="$2"; shift ;;
        *) echo "usage: $0 [--out DIR] [--spp N] [--size WxH] [--env SPEC] [--trellis] [--views LIST]" >&2; exit 2 ;;
    esac
    shift
done
BCC="${FIBRA_DATA:-$ROOT/../shared/data}/bcc"
TRELLIS_BCC="$BCC/openwork_trellis_pattern.bcc"
if [ "$TRELLIS" = 1 ] && [ ! -f "$TRELLIS_BCC" ]; then
    echo "error: --trellis: $TRELLIS_BCC not found (set FIBRA_DATA)" >&2; exit 1
fi
# scripts/fidelity.sh's trellis zoom: the yarn (0.18 units) PX pixels wide at W.
zoom() { awk -v w="$W" -v px="$1" 'BEGIN { printf "%.4f", w * 0.18 / (px * 21.9) }'; }
# view_args NAME: the model and framing of a --views entry (one per line).
view_args() {
    case "$1" in
        trellis_close) printf '%s\n' "$TRELLIS_BCC" --zoom "$(zoom 40)" ;;
        trellis_middle) printf '%s\n' "$TRELLIS_BCC" --zoom "$(zoom 12)" ;;
        trellis_far) printf '%s\n' "$TRELLIS_BCC" ;;
        glove_middle) printf '%s\n' "$BCC/glove.bcc" --zoom 0.2 ;;
        glove_far) printf '%s\n' "$BCC/glove.bcc" ;;
        alien_middle) printf '%s\n' "$BCC/alien_sweater.bcc" --zoom 0.17 ;;
        alien_far) printf '%s\n' "$BCC/alien_sweater.bcc" ;;
        *) return 1 ;;
    esac
}
EXTRA=()
if [ -n "$VIEWS" ]; then
    IFS=, read -r -a EXTRA <<< "$VIEWS"
    for v in "${EXTRA[@]}"; do
        if ! mapfile -t args < <(view_args "$v") || [ "${#args[@]}" = 0 ]; then
            echo "error: --views: unknown view '$v' (trellis_close, trellis_middle, trellis_far, glove_middle, glove_far, alien_middle, alien_far)" >&2
            exit 2
        fi
        [ -f "${args[0]}" ] || { echo "error: --views $v: ${args[0]} not found (set FIBRA_DATA)" >&2; exit 1; }
    done
fi
mkdir -p "$OUT"
FIBRA="${FIBRA:-$ROOT/target/release/fibra}"
[ -x "$FIBRA" ] || (cd "$ROOT" && cargo build -q --release -p fibra)
if [ -z "${FIBRA_PYTHON:-}" ] && [ -x "$ROOT/.venv/bin/python" ]; then
    export FIBRA_PYTHON="$ROOT/.venv/bin/python"
fi
echo "0.78 0.33 0.18" > "$OUT/colors.txt"
printf 'type catmull-rom\nup y\n-0.6 0 0\n0.6 0 0\n' > "$OUT/straight.txt"
"$FIBRA" sample knit -o "$OUT/knit.bcc" 2> /dev/null
V=(--width "$W" --height "$H" --colors "$OUT/colors.txt")
L=(--shadows --self-shadows)
c() { "$FIBRA" compare "$1" "$2" 2> /dev/null; }
printf 'scene\tlight\tpt_secs\tpt16_vs_pt\texact\texact_pbr\trt\trt_pbr\n'
SCENES=(cotton1 cotton2 polyester1 rayon1 rayon2 rayon3 rayon4 silk1 silk2 swatch)
[ "$TRELLIS" = 1 ] && SCENES+=(trellis_middle)
SCENES+=("${EXTRA[@]/#/view:}")
for sc in "${SCENES[@]}"; do
    LIGHTS=(classic env)
    case "$sc" in
        swatch) M=("$OUT/knit.bcc") ;;
        trellis_middle) M=("$TRELLIS_BCC" --zoom 0.0913); LIGHTS=(env) ;;
        view:*) sc="${sc#view:}"; mapfile -t M < <(view_args "$sc"); LIGHTS=(env)
            # not the --trellis row's folder: that view is framed at --zoom 0.0913
            [ "$sc" = trellis_middle ] && sc=trellis_middle_fidelity ;;
        *) M=("$OUT/straight.txt" --yarn "$sc" --yarn-radius 0.1) ;;
    esac
    d="$OUT/$sc"; mkdir -p "$d"
    for light in "${LIGHTS[@]}"; do
        E=(); [ "$light" = env ] && E=(--env "$ENV")
        t0=$(date +%s)
        "$FIBRA" reference "${M[@]}" "${V[@]}" --spp "$SPP" "${E[@]}" -o "$d/pt_$light.png" 2> /dev/null
        ts=$(( $(date +%s) - t0 ))
        "$FIBRA" reference "${M[@]}" "${V[@]}" --spp 16 "${E[@]}" -o "$d/pt16_$light.png" 2> /dev/null
        "$FIBRA" render "${M[@]}" "${V[@]}" "${L[@]}" "${E[@]}" -o "$d/rt_$light.png" 2> /dev/null
        "$FIBRA" render "${M[@]}" "${V[@]}" "${L[@]}" --pbr "${E[@]}" -o "$d/rt_pbr_$light.png" 2> /dev/null
        "$FIBRA" reference --exact "${M[@]}" "${V[@]}" "${E[@]}" -o "$d/exact_$light.png" 2> /dev/null
        "$FIBRA" reference --exact "${M[@]}" "${V[@]}" "${L[@]}" --pbr "${E[@]}" -o "$d/exact_pbr_$light.png" 2> /dev/null
        ex=$(c "$d/pt_$light.png" "$d/exact_$light.png"); exp=$(c "$d/pt_$light.png" "$d/exact_pbr_$light.png")
        printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$sc" "$light" "$ts" "$(c "$d/pt_$light.png" "$d/pt16_$light.png")" \
            "$ex" "$exp" "$(c "$d/pt_$light.png" "$d/rt_$light.png")" "$(c "$d/pt_$light.png" "$d/rt_pbr_$light.png")"
    done
done
