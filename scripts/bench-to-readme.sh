#!/usr/bin/env bash
# Runs the release benchmarks and rewrites the performance section of README.md
# (between the bench:start and bench:end markers) with their tables.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp)
{
    echo "Measured by \`make bench\` on $(nproc) cores ($(uname -m)), release build, median of repeated runs."
    echo
    echo "Geometry (random instances from \`icgen::testing\`, fixed seeds):"
    echo
    cargo bench --quiet -p icgen --bench geometry 2>/dev/null | grep '^|'
    echo
    echo "Invariant sets of the shipped examples (\`ProblemSets::compute\`: gain, X_c, Ω_max and the outer sets):"
    echo
    cargo bench --quiet -p icgen --bench sets 2>/dev/null | grep '^|'
    echo
    echo "Explicit laws (\`ProblemLaw::compute\` after the sets: vertex control, Cayley hull, merging, certificate) and per-call evaluation in process:"
    echo
    cargo bench --quiet -p icgen --bench law -- examples 2>/dev/null | grep '^|'
    echo
    echo "The Sect. 7.2 law (4 states, Ω_s with 326 vertices) from the problem to the point-location tree, stage by stage:"
    echo
    cargo bench --quiet -p icgen --bench law -- sect7_2 2>/dev/null | grep '^|'
    echo
    echo "Point-location trees of the explicit laws (\`bst::Tree::build\`; the walk is the in-process Rust reference of the emitted kernel):"
    echo
    cargo bench --quiet -p icgen --bench bst 2>/dev/null | grep '^|'
    echo
    echo "The whole pipeline per example, law.toml to emitted C (one run per example, each in its own process, so the peak memory is its own; merge and certificate are part of law and also timed alone):"
    echo
    cargo bench --quiet -p icgen-equivalence --bench pipeline 2>/dev/null | grep '^|'
    echo
    echo "The emitted C per call (gcc -O2, double; median over 10,000 random domain states × 51 passes; instructions counted by callgrind), next to the in-process sequential region search and the implicit LP; then the emitted implicit LP laws (the embedded dual simplex, warm along closed loops and cold, next to the in-process LP) the emitted implicit QP laws (the embedded dual active-set method, warm along nominal closed loops and cold, next to the in-process PreparedQp), and the emitted interpolations over ellipsoids (the embedded scalar method of two ellipsoids or the barrier method of three or more, at random hull states outside E(P_1), next to the same method in process and Clarabel):"
    echo
    cargo bench --quiet -p icgen-equivalence --bench emitted 2>/dev/null | awk '/^\|/ { print; blank = 0; next } NF == 0 && !blank { print; blank = 1 }'
    echo
    echo "MPC (\`cargo bench -p icgen --bench mpc\`): the explicit MPC of Ex. 4.1 (the multiparametric QP from the condensed problem to all critical regions, and the whole law), the implicit QP per step along the nominal closed loop from the book's x(0) (warm: from the previous step's working set; cold: from the unconstrained minimiser), and the explicit MPC of Sect. 7.2 up to the region cap:"
    echo
    cargo bench --quiet -p icgen --bench mpc 2>/dev/null | awk '/^\|/ { print; blank = 0; next } NF == 0 && !blank { print; blank = 1 }'
    echo
    echo "Interpolating control via QP (\`cargo bench -p icgen --bench qp_interpolation\`): the explicit law from the problem, and the QP (4.66) per step along the closed loop from the book's x(0):"
    echo
    cargo bench --quiet -p icgen --bench qp_interpolation 2>/dev/null | grep '^|'
} > "$out"
awk -v table="$out" '
    /<!-- bench:start -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
    /<!-- bench:end -->/ { skip = 0 }
    !skip { print }
' README.md > README.md.new
mv README.md.new README.md
rm -f "$out"
echo "README.md performance section updated" >&2
