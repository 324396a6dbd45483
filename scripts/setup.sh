#!/usr/bin/env bash
# Create .venv (if missing) and install roadtrain into it.
#   bash scripts/setup.sh            # the package and its core dependencies only (main job)
#   bash scripts/setup.sh dev        # plus the extras named, comma-separated (tests: "dev")
# The installer is uv: the one on PATH, else one installed once with pip into
# ${ROADTRAIN_TOOLS:-~/.cache/roadtrain-tools}/uv (outside the venv, so it costs the venv no
# space). On this 2-core machine, with a warm download cache, a fresh core install takes ~8 s
# with uv against ~49 s with pip (most of pip's time is ensurepip and the resolver). uv gets
# pip's own index settings (index-url, extra-index-url, find-links, constraint from
# `pip config list`, which includes the PIP_* variables) and pip's resolution rule (the best
# version over all indexes). ROADTRAIN_INSTALLER=pip, no pip to install uv with, or uv failing,
# fall back to pip. Neither writes bytecode for the ~150 MB of library modules the job never
# imports; the install then byte-compiles what the main job imports (byte_compile below), since
# with PYTHONDONTWRITEBYTECODE set Python never writes what it compiles on first use and every
# run recompiled ~1,300 modules (about 7 s of CPU over the demo's two processes, issue 11).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
EXTRAS=${1:-}
INSTALLER=${ROADTRAIN_INSTALLER:-uv}
TOOLS=${ROADTRAIN_TOOLS:-${XDG_CACHE_HOME:-$HOME/.cache}/roadtrain-tools}
TARGET=.
if [ -n "$EXTRAS" ]; then
  TARGET=".[$EXTRAS]"
fi

pip_install() {
  if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
  fi
  if ! .venv/bin/python -m pip --version >/dev/null 2>&1; then
    .venv/bin/python -m ensurepip --quiet
  fi
  .venv/bin/python -m pip install --quiet --upgrade pip
  .venv/bin/python -m pip install --quiet --no-compile -e "$TARGET"
}

uv_binary() {
  if command -v uv >/dev/null 2>&1; then
    command -v uv
    return
  fi
  if [ ! -x "$TOOLS/uv/bin/uv" ]; then
    "$PYTHON" -m pip install --quiet --disable-pip-version-check --target "$TOOLS/uv.tmp" uv \
      >/dev/null 2>&1 || return 1
    rm -rf "$TOOLS/uv" && mv "$TOOLS/uv.tmp" "$TOOLS/uv"
  fi
  echo "$TOOLS/uv/bin/uv"
}

# pip's index settings as uv options, one per line (pip reads its config files and PIP_*).
uv_index_options() {
  "$PYTHON" -m pip config list 2>/dev/null | "$PYTHON" -c '
import shlex, sys
flags = {"index-url": "--index-url", "extra-index-url": "--extra-index-url",
         "find-links": "--find-links", "constraint": "--constraint"}
seen = set()
for line in sys.stdin:
    key, _, value = line.strip().partition("=")
    name = key.rpartition(".")[2]
    if name not in flags:
        continue
    for item in shlex.split(value):
        for part in item.split():
            if (name, part) not in seen:
                seen.add((name, part))
                print(flags[name])
                print(part)
' || true
}

uv_install() {
  local uv=$1
  if [ ! -x .venv/bin/python ]; then
    # --seed: pip in the venv too, for whoever uses it later
    "$uv" venv --quiet --seed --python "$PYTHON" .venv || return 1
  fi
  local options
  mapfile -t options < <(uv_index_options)
  "$uv" pip install --quiet --python .venv/bin/python --index-strategy unsafe-best-match \
    "${options[@]}" -e "$TARGET"
}

# The bytecode of what the main job imports, written whatever PYTHONDONTWRITEBYTECODE says:
# numba and llvmlite whole (numba imports its modules lazily while it compiles), the rest by
# importing the job's modules (no compilation, no cache written). About 4 s of CPU and 32 MB;
# best effort (a failure only costs the run its first-use compilation).
byte_compile() {
  local site
  site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])') || return 0
  env -u PYTHONDONTWRITEBYTECODE .venv/bin/python -m compileall -q -j 0 \
    "$site/numba" "$site/llvmlite" >/dev/null 2>&1 || true
  env -u PYTHONDONTWRITEBYTECODE .venv/bin/python -c '
import importlib
for name in ("roadtrain.cli.main", "roadtrain.campaign.demo", "roadtrain.viz.demo",
             "roadtrain.tsp.scenarios", "roadtrain.tsp.loop", "roadtrain.pbs", "roadtrain.sim",
             "roadtrain.models.two_track", "roadtrain.ocp", "roadtrain.ocp.gg"):
    try:
        importlib.import_module(name)
    except ImportError:  # a build without that package
        pass
' >/dev/null 2>&1 || true
}

if [ "$INSTALLER" = uv ] && UV=$(uv_binary); then
  if ! uv_install "$UV"; then
    echo "setup: uv could not install roadtrain; falling back to pip" >&2
    pip_install
  fi
else
  pip_install
fi
byte_compile
