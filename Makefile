# icgen: the two commands of the README quickstart, plus benchmarks.
#   make run    runs the main job on a shipped example
#   make test   formatting, lints and the whole test suite (what CI runs)
#   make bench  release-mode benchmarks; rewrites the README performance table

EXAMPLE ?= examples/ex4_1.toml

.PHONY: run test bench deps deps-run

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
