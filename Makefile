# icgen: the two commands of the README quickstart, plus benchmarks.
#   make run    runs the main job on a shipped example
#   make test   formatting, lints and the whole test suite (what CI runs)
#   make bench  release-mode benchmarks; rewrites the README performance table
#   make static a release binary without the OpenBLAS/gfortran shared libraries

EXAMPLE ?= examples/ex4_1.toml

.PHONY: run test bench static deps deps-run

# What running needs (make run) and what testing needs (make test, make bench).
deps-run:
	@scripts/install-system-deps.sh run

deps:
	@scripts/install-system-deps.sh test

run: deps-run
	cargo run --release --quiet -p icgen -- check $(EXAMPLE)
	cargo run --release --quiet -p icgen -- sets $(EXAMPLE)
	cargo run --release --quiet -p icgen -- law $(EXAMPLE)
	cargo run --release --quiet -p icgen -- --target c $(EXAMPLE) -o out

# Property tests draw their cases from a fixed seed here, so CI cannot turn red on a rare
# random case; plain `cargo test` keeps proptest's random seeds for exploring.
PROPTEST_SEED ?= 20261213

test: deps
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --quiet -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps
	PROPTEST_RNG_SEED=$(PROPTEST_SEED) cargo test --workspace

bench: deps
	scripts/bench-to-readme.sh

# The binary with OpenBLAS, libgfortran and libquadmath linked in (feature static-blas);
# fails when ldd still lists one of them.
static:
	@scripts/install-system-deps.sh static
	cargo build --release --quiet -p icgen --features static-blas
	@if ldd target/release/icgen | grep -E 'openblas|gfortran|quadmath'; then \
		echo "target/release/icgen still links a shared BLAS/Fortran library" >&2; exit 1; \
	else ls -l target/release/icgen; fi
