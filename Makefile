# icgen: the two commands of the README quickstart, plus benchmarks.
#   make run    runs the main job on a shipped example
#   make test   formatting, lints and the whole test suite (what CI runs)
#   make bench  release-mode benchmarks; rewrites the README performance table

EXAMPLE ?= examples/ex4_1.toml

.PHONY: run test bench deps

deps:
	@scripts/install-system-deps.sh

run: deps
	cargo run --release --quiet -p icgen -- check $(EXAMPLE)
	cargo run --release --quiet -p icgen -- sets $(EXAMPLE)
	cargo run --release --quiet -p icgen -- law $(EXAMPLE)
	cargo run --release --quiet -p icgen -- --target c $(EXAMPLE) -o out

test: deps
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --quiet -- -D warnings
	cargo test --workspace

bench: deps
	scripts/bench-to-readme.sh
