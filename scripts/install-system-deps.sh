#!/usr/bin/env bash
# Installs the Debian packages icgen needs, when they are missing.
#   scripts/install-system-deps.sh run    what building and running icgen needs:
#     libopenblas-dev  BLAS/LAPACK behind Clarabel's SDP solver (ellipsoidal sets,
#                      the Lyapunov matrices of QP interpolation)
#   scripts/install-system-deps.sh static that, and the static Fortran run-time library
#     libgfortran-12-dev for `cargo build --release --features static-blas` (a binary
#                      that runs without the OpenBLAS and gfortran shared libraries)
#   scripts/install-system-deps.sh [test] what running needs, and what the test suite needs:
#     libclang-dev     libclang for bindgen (the tests bind the emitted C headers)
#     clang            the emitted C must also compile warning-free with clang
#     valgrind         the tests run every emitted law's driver under memcheck, and the
#                      benchmarks count instructions per call with callgrind
# Safe to run repeatedly: it does nothing when everything is present.
set -euo pipefail

case "${1:-test}" in
    run) packages=(libopenblas-dev) ;;
    static) packages=(libopenblas-dev libgfortran-12-dev) ;;
    test) packages=(libopenblas-dev libclang-dev clang valgrind) ;;
    *) echo "usage: $0 [run|static|test]" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi
echo "installing system packages: ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then
        sudo="sudo"
    else
        echo "error: need root (or sudo) to install ${missing[*]}; install them and re-run" >&2
        exit 1
    fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
