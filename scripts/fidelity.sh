#!/usr/bin/env bash
# fibra's fidelity suite: how close is the real-time picture to the fibers it stands for?
#
#   scripts/fidelity.sh [--ci | --docs | --full] [--out DIR] [--only NAME] [--publish] [--reuse-exact] [--seeds N]
#
# For each scene (a straight yarn of every fitted preset, the built-in knit swatch, a close,
# middle and far view of openwork_trellis, and a middle and far view of the glove and of the
# alien sweater) it renders
#   rt        fibra render (all components on: core texture, LOD, culling)
#   rt_nolod  fibra render --no-lod
#   rt_nocore fibra render --no-core (only the real fibers the GPU builds, no core texture)
#   rt_fiberlod fibra render --yarn-lod-px 0 (fiber LOD only, no one-ribbon yarns)
#   rt_pbr    fibra render --pbr --shadows --self-shadows (the physically based options)
#   exact     fibra reference --exact (every fiber real, same rasterizer and shading), seed 1
#   exact_s2  the same with --seed 2: another draw of the same fibers, as true as the first
#   pt        fibra reference (Mitsuba 3 path tracer, hair BSDF)
# and reports mean LDR-FLIP at 67 ppd (fibra compare) between them, and the fiber segments
# generated with LOD on and off (fibra render --stats). The yardstick is the seed floor,
# FLIP(exact, exact_s2): two pictures that differ only in the fibers' random draw are as far
# apart as two equally true pictures can be, so every real-time result is also reported as a
# ratio to it (1 is as close as possible; the goal is <= 1.25). Next to it: the mean linear
# luminance and the covered fraction of pixels (a channel more than 8/255 off the background)
# of the real-time picture, relative to the exact one's (fibra compare --stats), and the same of
# the second exact draw (lum_s2_pct, cover_s2_pct: how far the seed alone moves them; a single
# yarn's covered fraction moves by up to 6 %). The swatch also gets the path tracer's
# components: diffuse BSDF with direct light only (--max-depth 2), diffuse with multiple
# scattering, and hair.
#
# Modes: --ci (default) 160x120, 16 spp, no path-traced trellis views (3 min on 2 cores, and
# about 30 more for the glove and sweater, whose exact references are large); --docs 320x240, 64 spp
# (the pictures in docs/fidelity and the numbers in FIDELITY.md); --full 800x600, 256 spp
# (a workstation: expect hours on two cores). --only NAME runs the scenes whose name contains
# NAME (yarn_, swatch, trellis, glove, alien). --reuse-exact keeps exact.png and exact_s2.png
# already in the output folder (they depend only on the model, the view and the exact pass).
# --seeds N (2 or more) also draws each straight yarn N times, exact and real-time at seeds 1 … N,
# and writes straight_seeds.tsv: the mean luminance and covered fraction of the real-time
# pictures against the exact ones', with the standard error of that difference (a single
# yarn's covered fraction moves by 2 to 4 % from one seed to the next, so one seed cannot tell
# a 2 % bias; --ci --only yarn_ --seeds 32 took 3.6 minutes on 2 cores).
# --publish writes one picture strip per scene and the tables to docs/fidelity (what
# FIDELITY.md shows).
# Needs a release build (built if missing), Mitsuba 3 for the path-traced column
# (pip install -r python/requirements.txt; skipped loudly without it) and the shared data
# (FIBRA_DATA, default ../shared/data; the trellis scenes skip loudly without it, and fail
# under CI=true).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
# Under CI (CI=true or CI=1, as the Rust tests read it) a missing prerequisite fails.
in_ci() { case "${CI:-}" in true | 1) return 0 ;; *) return 1 ;; esac; }
MODE=ci
OUT=""
PUBLISH=0
ONLY=""
REUSE=0
SEEDS=0
while [ $# -gt 0 ]; do
    case "$1" in
        --ci | --docs | --full) MODE="${1#--}" ;;
        --out) OUT="$2"; shift ;;
        --publish) PUBLISH=1 ;;
        --only) ONLY="$2"; shift ;;
        --reuse-exact) REUSE=1 ;;
        --seeds)
            SEEDS="${2:-}"; shift
            [[ "$SEEDS" =~ ^[0-9]+$ ]] && [ "$SEEDS" -ge 2 ] || { echo "error: --seeds needs a whole number of 2 or more, not '$SEEDS'" >&2; exit 2; } ;;
        *) echo "usage: $0 [--ci|--docs|--full] [--out DIR] [--only NAME] [--publish] [--reuse-exact] [--seeds N]" >&2; exit 2 ;;
    esac
    shift
done
case "$MODE" in
    ci) W=160; H=120; SPP=16; PT_TRELLIS=0 ;;
    docs) W=320; H=240; SPP=64; PT_TRELLIS=1 ;;
    full) W=800; H=600; SPP=256; PT_TRELLIS=1 ;;
esac
OUT="${OUT:-$ROOT/target/fidelity/$MODE}"
mkdir -p "$OUT"
FIBRA="${FIBRA:-$ROOT/target/release/fibra}"
if [ ! -x "$FIBRA" ]; then
    (cd "$ROOT" && cargo build -q --release -p fibra)
fi
PY="${FIBRA_PYTHON:-python3}"
[ -x "$ROOT/.venv/bin/python" ] && [ -z "${FIBRA_PYTHON:-}" ] && PY="$ROOT/.venv/bin/python"
export FIBRA_PYTHON="$PY"
HAVE_MITSUBA=1
if ! "$PY" -c "import mitsuba, numpy" 2>/dev/null; then
    in_ci && { echo "error: Mitsuba 3 is required under CI=true: pip install mitsuba" >&2; exit 1; }
    echo "SKIPPED: path-traced column (python cannot import mitsuba: pip install mitsuba)" >&2
    HAVE_MITSUBA=0
fi
DATA="${FIBRA_DATA:-$ROOT/../shared/data}"
TRELLIS="$DATA/bcc/openwork_trellis_pattern.bcc"
GLOVE="$DATA/bcc/glove.bcc"
ALIEN="$DATA/bcc/alien_sweater.bcc"

# The first palette colour for every yarn: the path tracer has one material per scene.
COLORS="$OUT/colors.txt"
echo "0.78 0.33 0.18" > "$COLORS"
VIEW=(--width "$W" --height "$H" --colors "$COLORS")
RESULTS="$OUT/results.tsv"
printf 'scene\tsegs_lod\tsegs_nolod\tcut\tsegs_exact\tflip_rt_exact\tflip_nolod_exact\tlod_delta\tflip_nocore_exact\tsegs_fiberlod\tflip_fiberlod_exact\tflip_pt_exact\tflip_pt_rt\tflip_pt_rtpbr\tsecs_exact\tsecs_pt\tfloor\tratio\tratio_nolod\tlum_exact\tlum_rt_pct\tcover_exact\tcover_rt_pct\tlum_s2_pct\tcover_s2_pct\n' > "$RESULTS"

flip() { "$FIBRA" compare "$1" "$2" ${3:+-o "$3"} 2>/dev/null; }
segments() { sed -n 's/.*fiber segments generated \([0-9]*\).*/\1/p' "$1"; }
seconds() { local t0=$1; echo $(( $(date +%s) - t0 )); }
# pct A B: A relative to B, signed percent with one decimal (0 where B is 0).
pct() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%+.1f", (b > 0 ? 100 * (a / b - 1) : 0) }'; }

# scene NAME PT(0|1) MODEL_ARGS... : every render and comparison of one scene.
scene() {
    local name="$1" pt="$2"; shift 2
    local d="$OUT/$name"
    [[ -z "$ONLY" || "$name" == *"$ONLY"* ]] || return 0
    mkdir -p "$d"
    echo "== $name" >&2
    "$FIBRA" render "$@" "${VIEW[@]}" -o "$d/rt.png" --stats 2> "$d/rt.log"
    "$FIBRA" render "$@" "${VIEW[@]}" -o "$d/rt_nolod.png" --no-lod --stats 2> "$d/rt_nolod.log"
    "$FIBRA" render "$@" "${VIEW[@]}" -o "$d/rt_nocore.png" --no-core 2> /dev/null
    "$FIBRA" render "$@" "${VIEW[@]}" -o "$d/rt_fiberlod.png" --yarn-lod-px 0 --stats 2> "$d/rt_fiberlod.log"
    local t0; t0=$(date +%s)
    if [ "$REUSE" = 0 ] || [ ! -f "$d/exact.png" ] || [ ! -s "$d/exact.log" ]; then
        "$FIBRA" reference --exact "$@" "${VIEW[@]}" -o "$d/exact.png" 2> "$d/exact.log"
    fi
    local se; se=$(seconds "$t0")
    if [ "$REUSE" = 0 ] || [ ! -f "$d/exact_s2.png" ]; then
        "$FIBRA" reference --exact "$@" "${VIEW[@]}" --seed 2 -o "$d/exact_s2.png" 2> /dev/null
    fi
    local fpe=- fpr=- fpp=- sp=-
    if [ "$pt" = 1 ] && [ "$HAVE_MITSUBA" = 1 ]; then
        t0=$(date +%s)
        "$FIBRA" reference "$@" "${VIEW[@]}" -o "$d/pt.png" --spp "$SPP" 2> "$d/pt.log"
        sp=$(seconds "$t0")
        fpe=$(flip "$d/exact.png" "$d/pt.png" "$d/err_pt_exact.png")
        fpr=$(flip "$d/pt.png" "$d/rt.png" "$d/err_pt_rt.png")
        "$FIBRA" render "$@" "${VIEW[@]}" -o "$d/rt_pbr.png" --pbr --shadows --self-shadows 2> /dev/null
        fpp=$(flip "$d/pt.png" "$d/rt_pbr.png" "$d/err_pt_rtpbr.png")
    fi
    local sl sn
    sl=$(segments "$d/rt.log"); sn=$(segments "$d/rt_nolod.log")
    local sx
    sx=$(sed -n 's/.* \([0-9]*\) fiber segments.*/\1/p' "$d/exact.log")
    # One comparison each of exact against real time and against the second seed: FLIP, then
    # both pictures' luminance and covered fraction (fibra compare --stats).
    local fr lum_x lum_p cov_x cov_p floor lum_s cov_s
    read -r fr lum_x lum_p cov_x cov_p <<< "$("$FIBRA" compare --stats "$d/exact.png" "$d/rt.png" -o "$d/err_rt_exact.png" 2>/dev/null)"
    read -r floor _ lum_s _ cov_s <<< "$("$FIBRA" compare --stats "$d/exact.png" "$d/exact_s2.png" 2>/dev/null)"
    local fn fc
    fn=$(flip "$d/exact.png" "$d/rt_nolod.png")
    fc=$(flip "$d/exact.png" "$d/rt_nocore.png")
    local sf ff
    sf=$(segments "$d/rt_fiberlod.log")
    ff=$(flip "$d/exact.png" "$d/rt_fiberlod.png")
    local ratio ratio_n
    ratio=$(awk -v a="$fr" -v b="$floor" 'BEGIN { printf "%.2f", (b > 0 ? a / b : 0) }')
    ratio_n=$(awk -v a="$fn" -v b="$floor" 'BEGIN { printf "%.2f", (b > 0 ? a / b : 0) }')
    # Relative to exact seed 1, %: the real-time picture, and the second seed's (a real-time
    # result cannot be expected closer than the seed alone moves it).
    lum_p=$(pct "$lum_p" "$lum_x"); cov_p=$(pct "$cov_p" "$cov_x")
    lum_s=$(pct "$lum_s" "$lum_x"); cov_s=$(pct "$cov_s" "$cov_x")
    local cut delta
    cut=$(awk -v a="$sn" -v b="$sl" 'BEGIN { printf "%.1f", (b > 0 ? a / b : 0) }')
    delta=$(awk -v a="$fr" -v b="$fn" 'BEGIN { printf "%+.4f", a - b }')
    printf '%s\t%s\t%s\t%s\t%s\t%.4f\t%.4f\t%s\t%.4f\t%s\t%.4f\t%s\t%s\t%s\t%s\t%s\t%.4f\t%s\t%s\t%.4f\t%s\t%.4f\t%s\t%s\t%s\n' "$name" "$sl" "$sn" \
        "$cut" "$sx" "$fr" "$fn" "$delta" "$fc" "$sf" "$ff" "$fpe" "$fpr" "$fpp" "$se" "$sp" \
        "$floor" "$ratio" "$ratio_n" "$lum_x" "$lum_p" "$cov_x" "$cov_p" "$lum_s" "$cov_s" >> "$RESULTS"
}

# The path tracer's components on one scene: what each costs against the exact reference.
components() {
    local name="$1"; shift
    local d="$OUT/$name"
    [ "$HAVE_MITSUBA" = 1 ] || return 0
    [[ -z "$ONLY" || "$name" == *"$ONLY"* ]] || return 0
    echo "== $name: path tracer components" >&2
    "$FIBRA" reference --exact "$@" "${VIEW[@]}" -o "$d/exact_noao.png" --no-ao 2> /dev/null
    "$FIBRA" reference "$@" "${VIEW[@]}" -o "$d/pt_diffuse_direct.png" --spp "$SPP" --bsdf diffuse --max-depth 2 2> /dev/null
    "$FIBRA" reference "$@" "${VIEW[@]}" -o "$d/pt_diffuse.png" --spp "$SPP" --bsdf diffuse 2> /dev/null
    "$FIBRA" reference --exact "$@" "${VIEW[@]}" -o "$d/exact_pbr.png" --pbr --shadows --self-shadows 2> /dev/null
    "$FIBRA" reference "$@" "${VIEW[@]}" -o "$d/pt_4x.png" --spp $((4 * SPP)) 2> /dev/null
    {
        printf 'pair\tflip\n'
        printf 'pt hair vs pt hair at 4x spp (noise floor)\t%s\n' "$(flip "$d/pt_4x.png" "$d/pt.png")"
        printf 'exact vs exact --no-ao\t%s\n' "$(flip "$d/exact.png" "$d/exact_noao.png")"
        printf 'exact vs pt diffuse, direct light only\t%s\n' "$(flip "$d/exact.png" "$d/pt_diffuse_direct.png")"
        printf 'pt diffuse direct vs pt diffuse, multiple scattering\t%s\n' "$(flip "$d/pt_diffuse.png" "$d/pt_diffuse_direct.png")"
        printf 'pt diffuse vs pt hair (the BSDF)\t%s\n' "$(flip "$d/pt.png" "$d/pt_diffuse.png")"
        printf 'exact vs pt hair\t%s\n' "$(flip "$d/exact.png" "$d/pt.png")"
        printf 'exact --pbr --shadows --self-shadows vs pt hair\t%s\n' "$(flip "$d/pt.png" "$d/exact_pbr.png")"
        printf 'rt --pbr --shadows --self-shadows vs pt hair\t%s\n' "$(flip "$d/pt.png" "$d/rt_pbr.png")"
    } > "$OUT/components_$name.tsv"
}

# seeds NAME MODEL_ARGS...: the scene drawn exact and real-time at seeds 1 … SEEDS, one line of
# straight_seeds.tsv: both pictures' mean luminance and covered fraction, the real-time means
# relative to the exact ones (%) and the standard error of each difference (%; the two sets
# independent).
seeds() {
    local name="$1"; shift
    [[ -z "$ONLY" || "$name" == *"$ONLY"* ]] || return 0
    local d="$OUT/$name/seeds"
    mkdir -p "$d"
    echo "== $name: $SEEDS seeds" >&2
    local s ex rt
    for s in $(seq 1 "$SEEDS"); do
        # Seed 1 (the default) is the scene's own pair, seed 2 its second exact draw.
        ex="$d/exact_s$s.png"
        rt="$d/rt_s$s.png"
        case "$s" in
            1) ex="$OUT/$name/exact.png"; rt="$OUT/$name/rt.png" ;;
            2) ex="$OUT/$name/exact_s2.png" ;;
        esac
        [ -f "$ex" ] || "$FIBRA" reference --exact "$@" "${VIEW[@]}" --seed "$s" -o "$ex" 2> /dev/null
        [ -f "$rt" ] || "$FIBRA" render "$@" "${VIEW[@]}" --seed "$s" -o "$rt" 2> /dev/null
        "$FIBRA" compare --stats "$ex" "$rt" 2> /dev/null
    done | awk -v name="$name" '
        { n++; lx += $2; lr += $3; cx += $4; cr += $5; lx2 += $2 * $2; lr2 += $3 * $3; cx2 += $4 * $4; cr2 += $5 * $5 }
        function var(s, s2) { return (s2 - s * s / n) / (n - 1) }
        function se(sx, sx2, sr, sr2, mx) { return 100 * sqrt((var(sx, sx2) + var(sr, sr2)) / n) / mx }
        END {
            mlx = lx / n; mlr = lr / n; mcx = cx / n; mcr = cr / n
            printf "%s\t%d\t%.4f\t%.4f\t%+.2f\t%.2f\t%.4f\t%.4f\t%+.2f\t%.2f\n", name, n, mlx, mlr, 100 * (mlr / mlx - 1), se(lx, lx2, lr, lr2, mlx), mcx, mcr, 100 * (mcr / mcx - 1), se(cx, cx2, cr, cr2, mcx)
        }' >> "$OUT/straight_seeds.tsv"
}

START=$(date +%s)
STRAIGHT="$OUT/straight.txt"
printf 'type catmull-rom\nup y\n-0.6 0 0\n0.6 0 0\n' > "$STRAIGHT"
if [ "$SEEDS" -ge 2 ]; then
    printf 'scene\tseeds\tlum_exact\tlum_rt\tlum_rt_pct\tlum_se_pct\tcover_exact\tcover_rt\tcover_rt_pct\tcover_se_pct\n' > "$OUT/straight_seeds.tsv"
fi
for preset in cotton1 cotton2 polyester1 rayon1 rayon2 rayon3 rayon4 silk1 silk2; do
    scene "yarn_$preset" 1 "$STRAIGHT" --yarn "$preset" --yarn-radius 0.1
    if [ "$SEEDS" -ge 2 ]; then
        seeds "yarn_$preset" "$STRAIGHT" --yarn "$preset" --yarn-radius 0.1
    fi
done
SWATCH="$OUT/knit.bcc"
"$FIBRA" sample knit -o "$SWATCH" 2> /dev/null
scene swatch 1 "$SWATCH"
components swatch "$SWATCH"
if [ -f "$TRELLIS" ]; then
    # Views by the yarn's width on screen: close 40 px, middle 12 px, far the whole model
    # (the yarn is 0.18 units wide; the framed view is about 21.9 units across at zoom 1).
    zoom() { awk -v w="$W" -v px="$1" 'BEGIN { printf "%.4f", w * 0.18 / (px * 21.9) }'; }
    scene trellis_close "$PT_TRELLIS" "$TRELLIS" --zoom "$(zoom 40)"
    scene trellis_middle "$PT_TRELLIS" "$TRELLIS" --zoom "$(zoom 12)"
    scene trellis_far "$PT_TRELLIS" "$TRELLIS"
else
    in_ci && { echo "error: $TRELLIS is missing (FIBRA_DATA) under CI=true" >&2; exit 1; }
    echo "SKIPPED: trellis views ($TRELLIS not found; set FIBRA_DATA)" >&2
fi
# A middle view (yarn about 12 px at 160 px wide, the cores' LOD; the camera stays outside the
# model) and the whole model (yarns under a pixel: whole-yarn ribbons) of two garments.
# Their exact references draw 134 M (glove) and 306 M (sweater) vertices: minutes each.
for garment in "glove:$GLOVE:0.2" "alien:$ALIEN:0.17"; do
    IFS=: read -r gname gpath gzoom <<< "$garment"
    if [ -f "$gpath" ]; then
        scene "${gname}_middle" 0 "$gpath" --zoom "$gzoom"
        scene "${gname}_far" 0 "$gpath"
    else
        [ "${CI:-}" = true ] && { echo "error: $gpath is missing (FIBRA_DATA) under CI=true" >&2; exit 1; }
        echo "SKIPPED: $gname views ($gpath not found; set FIBRA_DATA)" >&2
    fi
done

if [ "$PUBLISH" = 1 ]; then
    # One JPEG strip per scene, side by side: rt | rt --no-lod | exact | path-traced | FLIP map
    # of rt against exact (straight yarns cropped to the yarn's rows).
    DOCS="$ROOT/docs/fidelity"
    mkdir -p "$DOCS"
    "$PY" - "$OUT" "$DOCS" <<'PYEOF'
import os, sys
import numpy as np
import mitsuba as mi
mi.set_variant("scalar_rgb")
out, docs = sys.argv[1], sys.argv[2]
cols = ["rt", "rt_nolod", "exact", "pt", "err_rt_exact"]
for name in sorted(os.listdir(out)):
    d = os.path.join(out, name)
    if not os.path.isfile(os.path.join(d, "exact.png")):
        continue
    imgs = []
    for c in cols:
        f = os.path.join(d, c + ".png")
        imgs.append(np.array(mi.Bitmap(f))[:, :, :3] if os.path.isfile(f) else None)
    ref = imgs[2]
    blank = np.zeros_like(ref)
    imgs = [blank if i is None else i for i in imgs]
    if name.startswith("yarn_"):
        rows = np.where(np.abs(ref.astype(int) - ref[0, 0].astype(int)).sum(axis=(1, 2)) > 0)[0]
        lo, hi = max(rows.min() - 4, 0), min(rows.max() + 5, ref.shape[0])
        imgs = [i[lo:hi] for i in imgs]
    strip = np.concatenate([np.pad(i, ((0, 0), (0, 2), (0, 0)), constant_values=255) for i in imgs], axis=1)
    mi.Bitmap(np.ascontiguousarray(strip)).write(os.path.join(docs, name + ".jpg"), quality=85)
PYEOF
    cp "$RESULTS" "$DOCS/results_$MODE.tsv"
    if [ "$SEEDS" -ge 2 ]; then
        cp "$OUT/straight_seeds.tsv" "$DOCS/straight_seeds_$MODE.tsv"
    fi
    for c in "$OUT"/components_*.tsv; do [ -f "$c" ] && cp "$c" "$DOCS/"; done
fi
echo "fidelity ($MODE, ${W}x${H}, $SPP spp) in $(seconds "$START") s: $RESULTS" >&2
column -t -s "$(printf '\t')" "$RESULTS"
for c in "$OUT"/components_*.tsv; do [ -f "$c" ] && column -t -s "$(printf '\t')" "$c"; done
if [ "$SEEDS" -ge 2 ]; then
    column -t -s "$(printf '\t')" "$OUT/straight_seeds.tsv"
fi
exit 0
