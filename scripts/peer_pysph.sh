#!/usr/bin/env bash
# Peer comparison, side by side in one run: PySPH's 2D shock-tube example
# (pysph/examples/gas_dynamics/shocktube.py, its default ADKE scheme, 25 000
# particles, fixed dt = 7.5e-6 to t = 0.005) and feather's equivalent scene
# scenes/peer_shocktube.toml (standard SPH with Monaghan viscosity, 21 700
# particles on a hexagonal lattice of the same spacing), both on one thread on
# this machine. Reports time per particle-step and the L1 density error against
# the exact Riemann solution for both (scripts/peer_shocktube_l1.py).
#
#   scripts/peer_pysph.sh [OUT]     (default out/peer_pysph; not part of CI)
#
# PySPH is installed from PyPI into OUT/venv; it builds from source (several
# minutes the first time). PySPH's generated code is compiled on its first run,
# so a short warm-up run goes first and only "Run took" of the timed run counts.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/peer_pysph}
mkdir -p "$out"
venv="$out/venv"
if [ ! -x "$venv/bin/pysph" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --upgrade pip
  "$venv/bin/pip" install --quiet numpy cython mako beaker pytools setuptools wheel
  "$venv/bin/pip" install --quiet pysph
fi
export OMP_NUM_THREADS=1
example=pysph.examples.gas_dynamics.shocktube
echo "PySPH $("$venv/bin/python" -c 'import pysph; print(pysph.__version__)'): warm-up run (compiles the generated code)"
"$venv/bin/python" -m "$example" -d "$out/pysph_warmup" --tf 7.5e-5 > "$out/pysph_warmup.log" 2>&1
echo "PySPH: timed run"
"$venv/bin/python" -m "$example" -d "$out/pysph" > "$out/pysph.log" 2>&1
echo "feather: timed run"
cargo build --release --quiet -p feather-verify --bin feather
./target/release/feather run scenes/peer_shocktube.toml --out "$out/feather" --threads 1 > "$out/feather.log" 2>&1
"$venv/bin/python" scripts/peer_shocktube_l1.py "$out" | tee "$out/peer_comparison.md"
