#!/usr/bin/env bash
# ROM/RAM of the emitted C per target: the golden files of tests/golden compiled with
# gcc -O2 for x86-64 and with clang for Cortex-M4F (single-precision FPU) and Cortex-M7
# (double-precision FPU); prints a Markdown table (text = code + const tables, data + bss
# = RAM of the file itself; the workspace of an implicit law is the caller's) and the
# soft-float helpers a double law pulls in on the M4F. Ex. 4.1 in float is generated
# here (release build of icgen).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
sed 's/^real = "double"/real = "float"/; s/^prefix = "ex4_1"/prefix = "ex4_1_float"/' examples/ex4_1.toml > "$out/ex4_1_float.toml"
cargo run --release --quiet -p icgen -- --target c "$out/ex4_1_float.toml" -o "$out/gen" > /dev/null
m4="--target=thumbv7em-none-eabi -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffreestanding"
m7="--target=thumbv7em-none-eabi -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -ffreestanding"
echo "| law (golden file) | real | x86-64 gcc -O2: text, data+bss bytes | Cortex-M4F clang -O2: text, data+bss | Cortex-M7 clang -O2: text, data+bss | soft-float helpers on the M4F |"
echo "|---|---|---:|---:|---:|---|"
for law in ex4_1 ex4_1_float ex5_2_implicit ex4_1_implicit ex4_4_implicit; do
    dir=tests/golden
    [ -f "$dir/$law.c" ] || dir=$out/gen
    src=$dir/$law.c
    real=$(grep -q "typedef float" "$dir/$law.h" && echo float || echo double)
    fig() { size "$1" | awk 'NR == 2 { printf "%d, %d", $1, $2 + $3 }'; }
    gcc -std=c99 -O2 -c "$src" -I"$dir" -o "$out/x86.o"
    # shellcheck disable=SC2086
    clang $m4 -std=c99 -O2 -c "$src" -I"$dir" -o "$out/m4.o"
    # shellcheck disable=SC2086
    clang $m7 -std=c99 -O2 -c "$src" -I"$dir" -o "$out/m7.o"
    soft=$(nm -u "$out/m4.o" | awk '/__aeabi_d|__aeabi_[fi]2d|__aeabi_d2/ { print $2 }' | sort -u | tr '\n' ' ')
    echo "| $law | $real | $(fig "$out/x86.o") | $(fig "$out/m4.o") | $(fig "$out/m7.o") | ${soft:-none} |"
done
