#!/usr/bin/env bash
# Install what this machine lacks for wolfvla, then stop. Safe to run again: every
# step checks first and does nothing when it is already done.
#   1. system packages (apt): FFmpeg (torchcodec decodes LeRobot videos with it),
#      EGL/Mesa (headless MuJoCo rendering on the CPU)
#   2. a Python 3.12 virtual environment in .venv
#   3. the package with its test/notebook extras, reinstalled when pyproject.toml changes
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

say() { printf '[setup] %s\n' "$*" >&2; }

# -- 1. system packages ---------------------------------------------------------
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
missing=()
command -v ffmpeg >/dev/null 2>&1 || missing+=(ffmpeg)
have_lib 'libEGL.so.1 ' || missing+=(libegl1)
have_lib 'libEGL_mesa.so.0 ' || missing+=(libegl-mesa0)
have_lib 'libGL.so.1 ' || missing+=(libgl1)
have_lib 'libgbm.so.1 ' || missing+=(libgbm1)
if ((${#missing[@]})); then
    say "installing system packages: ${missing[*]}"
    if [ "$(id -u)" -eq 0 ]; then sudo=""; elif command -v sudo >/dev/null; then sudo="sudo"; else
        say "need root (or sudo) to install: ${missing[*]}"; exit 1; fi
    export DEBIAN_FRONTEND=noninteractive
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# -- 2. Python 3.12 and the virtual environment -----------------------------------
find_python() {  # the first candidate that really runs Python 3.12 (pyenv shims may not)
    local candidate root=""
    command -v pyenv >/dev/null 2>&1 && root=$(pyenv root)
    for candidate in "$root"/versions/3.12*/bin/python3.12 "$HOME"/.pyenv/versions/3.12*/bin/python3.12 \
                     python3.12 /usr/local/bin/python3.12 /usr/bin/python3.12; do
        if "$candidate" -c 'import sys; assert sys.version_info[:2] == (3, 12)' >/dev/null 2>&1; then
            echo "$candidate"; return 0
        fi
    done
    return 1
}
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c 'import sys; assert sys.version_info[:2] == (3, 12)' 2>/dev/null; then
    python=$(find_python) || { say "Python 3.12 not found (tried PATH and pyenv); install it first"; exit 1; }
    say "creating .venv with $python"
    rm -rf .venv
    "$python" -m venv .venv
fi

# -- 3. the package ------------------------------------------------------------------
stamp=.venv/.wolfvla-setup-stamp
wanted=$(cat pyproject.toml plugins/lerobot_*/pyproject.toml scripts/setup.sh | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$wanted" ]; then
    say "installing wolfvla and its dependencies into .venv (first time: a few minutes)"
    .venv/bin/python -m pip install -q --upgrade pip
    .venv/bin/python -m pip install -q -e ".[dev,ray]"
    .venv/bin/python -m pip install -q --no-deps -e plugins/lerobot_env_wolfvla  # lerobot-eval plugin
    .venv/bin/python -m pip install -q --no-deps -e plugins/lerobot_policy_wolfvla  # policy type wolfvla
    echo "$wanted" > "$stamp"
fi
say "ready: $(.venv/bin/python --version), wolfvla $(.venv/bin/python -c 'import wolfvla; print(wolfvla.__version__)')"
