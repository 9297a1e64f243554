#!/usr/bin/env bash
# One-shot GPU benchmark: installs nothing, prints one table per command, appends the records
# (with their provenance: commit, versions, command, date, card) to one JSON-lines file per card.
# Usage, from the repository root on a machine with a CUDA jax already installed:
#   bash benchmarks/gpu.sh [OUT_DIR]
# The uniform block at 1e5 to 4e6 particles (jsph's cell list), then the impact scene at
# dx = 2.5 mm (about 1.65 M particles) for a few RK4 steps.
set -euo pipefail
out="${1:-benchmarks/results}"
mkdir -p "$out"
kind=$(python -c "from jsph import provenance; print(provenance.machine_kind())")
echo "device: $kind"
python -m jsph.cli bench block --n 100000 1000000 4000000 --format cells --steps 5 --json "$out/$kind.jsonl"
python -m jsph.cli bench impact --dx 0.0025 --format cells --steps 5 --json "$out/$kind.jsonl"
