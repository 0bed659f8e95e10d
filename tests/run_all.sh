#!/usr/bin/env bash
# Runs every test of the project on a fresh machine (Rust and Python 3 present): formatting and
# lints, one release build of the FMU, the Rust tests (model and native host), and the Python
# tests (scipy references, fmpy, libcosimpy) in a local virtual environment with pinned versions.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

step() { printf '\n==> %s\n' "$*"; }

step "Python environment (.venv, tests/python/requirements.txt)"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

step "valgrind (for the memcheck test)"
if ! command -v valgrind > /dev/null; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind > /dev/null
  else
    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind > /dev/null
  fi
fi
valgrind --version

step "cargo fmt --check, cargo clippy -D warnings"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings

step "Release build: library, FMU, examples"
cargo build --release --workspace --examples
cargo run --release -p fmu_build
fmu=target/fmu/MarsRover.fmu
sum1=$(sha256sum "$fmu" | cut -d' ' -f1)
cargo run --release -q -p fmu_build -- --no-cargo > /dev/null
sum2=$(sha256sum "$fmu" | cut -d' ' -f1)
if [ "$sum1" != "$sum2" ]; then
  echo "rebuilding the FMU changed its bytes ($sum1 -> $sum2)" >&2
  exit 1
fi
echo "rebuilt FMU is byte-identical: sha256 $sum1"
if ! git diff --quiet -- modelDescription/ docs/variables.md 2>/dev/null; then
  echo "modelDescription/ or docs/variables.md changed when rebuilt: commit the generated files" >&2
  git --no-pager diff --stat -- modelDescription/ docs/variables.md >&2
  exit 1
fi

step "Test-only build with panic injection (never shipped)"
CARGO_TARGET_DIR=target/panic-injection cargo build --release --lib --features panic-injection

step "Rust tests (release)"
cargo test --release --workspace

step "Benchmarks, quick mode (figures only, no thresholds: BENCHMARKS.md has the full runs)"
cargo run --release -q --example bench -- --quick
.venv/bin/python tests/python/bench_fmpy.py --quick

step "Python tests"
MARS_ROVER_FMU="$root/$fmu" MARS_ROVER_TERRAIN_FMU="$root/target/fmu/Terrain.fmu" \
  .venv/bin/python -m pytest -q -p no:cacheprovider tests/python
