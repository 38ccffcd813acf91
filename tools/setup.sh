#!/usr/bin/env bash
# One-time (idempotent) set-up on a fresh Debian 12 / Python 3.11 machine, as root:
#   - YADE and LIGGGHTS from Debian (the cross-check engines), if missing;
#   - a virtual environment at .venv with the pinned requirements and this project.
# Re-running is cheap: each step is skipped when already done.
set -euo pipefail
cd "$(dirname "$0")/.."

# EXTRA_APT: optional Debian packages (CI: slurm-wlm munge for the one-node SLURM test)
need=""
command -v yade >/dev/null 2>&1 || need="$need yade"
command -v liggghts >/dev/null 2>&1 || need="$need liggghts"
extra=""
for p in ${EXTRA_APT:-}; do dpkg -s "$p" >/dev/null 2>&1 || extra="$extra $p"; done
if [ -n "$need$extra" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "[setup] installing from Debian:$need$extra" >&2
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $need $extra >/dev/null \
            || { [ -n "$extra" ] && echo "[setup] optional packages failed:$extra" >&2 && [ -n "$need" ] \
                 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $need >/dev/null; } \
            || [ -z "$need" ]
    else
        echo "[setup] warning:$need$extra missing and apt-get unavailable (not root?): cross-checks will be skipped" >&2
    fi
fi

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    echo "[setup] creating .venv" >&2
    "$PY" -m venv .venv
fi
stamp=.venv/.requirements.sha256
want=$(cat requirements.txt pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    echo "[setup] installing pinned requirements into .venv" >&2
    .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
    .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -e .
    echo "$want" > "$stamp"
fi

# Compile every step-loop variant into the JIT cache once (~1.5 min cold on 2 cores, ~2 s when
# cached), so that a first run steps within seconds and parallel first runs share a warm cache.
echo "[setup] compiling the engine's step loops (cached; once per source change)" >&2
.venv/bin/python -m native_model compile --quiet
