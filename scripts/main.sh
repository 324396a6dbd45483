#!/usr/bin/env bash
# Set up and run the main job: `roadtrain demo`, the A-double driving through motorway traffic
# with its predictions, its PBS assessment and a cornering optimisation; writes out/report.html
# (self-contained, interactive) and prints a summary. Extra args go to `roadtrain demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
bash scripts/setup.sh "${ROADTRAIN_EXTRAS:-}"
echo "install: $((SECONDS - start)) s" >&2
.venv/bin/roadtrain demo --out out "$@"
