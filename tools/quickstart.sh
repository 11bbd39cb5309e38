#!/usr/bin/env bash
# The README's first command: install the dependencies, build rave and run it on the recorded
# excerpt that ships in tests/data (RadarScenes seq. 108, radar 3, first 80 scans), then score it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
tools/install-dependencies.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
excerpt=tests/data/radarscenes_108_radar3_excerpt
build/bin/rave estimate --config configs/default.toml --scans "$excerpt" --out build/quickstart_estimates.csv
build/bin/rave eval --estimates build/quickstart_estimates.csv --truth "$excerpt/truth.csv"
