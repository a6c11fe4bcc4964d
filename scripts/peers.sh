#!/usr/bin/env bash
# The peers of the MPC figures (PPOPT's geometric mpQP, DAQP) on the QPs icgen solves:
# dumps them with the mpc benchmark, installs ppopt and daqp from PyPI into a virtual
# environment under target/ (nothing outside the checkout), and runs scripts/peers.py.
# Not part of `make test` or `make bench` (it needs the network); about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/peers-venv
dump=target/mpc-dump
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet ppopt daqp numpy
fi
ICGEN_MPC_DUMP="$dump" cargo bench --quiet -p icgen --bench mpc -- implicit > /dev/null
"$venv/bin/python" scripts/peers.py "$dump" 2>/dev/null | grep '^|'
