#!/usr/bin/env bash
# Runs every test of fibra: the Rust workspace (GPU tests on Mesa's llvmpipe through EGL, the
# viewer under Xvfb) and the Python checks of the exports (OpenUSD, Mitsuba 3).
# Installs what it needs: Debian packages (with apt-get, as root or through sudo) and the pinned
# Python packages of python/requirements.txt into .venv.
set -euo pipefail
cd "$(dirname "$0")/.."

# libllvm19 lets Mitsuba 3 use its fast llvm_ad_rgb variant (scalar_rgb works without it).
# ffmpeg encodes `fibra render -o out.mp4` (and its tests decode it back with ffprobe/ffmpeg).
packages=(libegl1 libegl-mesa0 libgl1-mesa-dri xvfb xauth python3-venv libllvm19 ffmpeg)
missing=()
for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "installing Debian packages: ${missing[*]}"
    if [ "$(id -u)" = 0 ]; then
        apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
    elif command -v sudo >/dev/null; then
        sudo apt-get update -q && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
    else
        echo "warning: cannot install ${missing[*]} (not root, no sudo)" >&2
    fi
fi

if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --disable-pip-version-check -r python/requirements.txt

cargo test --workspace --all-targets --no-fail-fast
# --all-targets leaves doctests out (the compile_fail one of fibra-headless among them).
cargo test --workspace --doc --no-fail-fast
# -rs prints the reason of every skipped test.
.venv/bin/python -m pytest -q -rs python/tests --ignore=python/tests/test_blender_usd.py

# Blender (bpy, 374 MB, pins numpy<2) opens the USD export as hair curves: its own environment.
if [ ! -x .venv-blender/bin/python ]; then
    python3 -m venv .venv-blender
fi
.venv-blender/bin/python -m pip install -q --disable-pip-version-check -r python/requirements-blender.txt
FIBRA_BLENDER=1 .venv-blender/bin/python -m pytest -q -rs python/tests/test_blender_usd.py
