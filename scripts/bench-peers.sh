#!/usr/bin/env bash
# Compares drtk's root finder with qpmr 0.1.0 (the Python port of QPmR, from PyPI) on the cases
# of data/reference/roots.json, on this machine: median wall times, single-threaded ratio and
# drtk's multi-threaded speed-up, as a Markdown table; then jitcdde 1.8.3 against drtk's simulator
# on the paper's experiment 2; then drtk's Python package against qpmr and tdcpy in the same
# Python process. The virtual environment lives in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=out/bench-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check "qpmr==0.1.0" "tdcpy==0.0.1" "jitcdde==1.8.3" sympy
# qpmr is single-threaded numpy; keep its BLAS to one thread for a like-for-like comparison
cargo build --release --quiet
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 "$venv/bin/python" scripts/bench_peers.py
OMP_NUM_THREADS=1 "$venv/bin/python" scripts/bench_peers.py --simulation
# Matrix systems at structure sizes: the chain series (2 to 32 masses) and the random series
# (4 to 32 states) against tdcpy, side by side, with the root sets compared to 1e-10; then the
# chains of 50 and 64 masses for drtk alone, then the structure series
"$venv/bin/python" scripts/bench_matrix.py --max-chain 32
"$venv/bin/python" scripts/bench_matrix.py --only-chains 50,64 --no-tdcpy
# structures through their undamped modes: chains of 100 to 1,000 masses, about 100 roots each
"$venv/bin/python" scripts/bench_matrix.py --structures
# controller design: drtk optimise --order 0 against tdcpy minimize_spectral_abscissa
"$venv/bin/python" scripts/bench_optimise.py
# drtk's Python package, built into the same environment, against qpmr and tdcpy in one process
"$venv/bin/pip" install --quiet --disable-pip-version-check maturin
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}" "$venv/bin/pip" install --quiet --disable-pip-version-check ./python
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 "$venv/bin/python" scripts/bench_peers.py --python
# strong stability of neutral systems: drtk.stability against tdcpy's C_D and strong abscissa
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 "$venv/bin/python" scripts/bench_strong.py
