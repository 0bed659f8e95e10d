#!/usr/bin/env bash
# Runs every test of the project on a fresh machine (Rust and Python 3 present): formatting and
# lints, one release build of the FMU (its libraries linked by zig against glibc 2.17), their
# symbol-version audit and a load on Debian 11, the Rust tests (model and native host), and the
# Python tests (scipy references, fmpy, libcosimpy) in a local virtual environment with pinned
# versions. The tests drive the shipped libraries (target/fmu/).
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

step "cargo fmt --check, cargo clippy -D warnings, cargo doc -D warnings"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings
# The FMI 3.0 libraries are the same crate with other features.
cargo clippy --lib --features single-version,fmi3 -- -D warnings
cargo clippy --lib --features single-version,terrain-fmu,fmi3 -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace
# The study runner's Python module: a crate of its own (PyO3 needs Python at build time).
cargo fmt --manifest-path study/python/Cargo.toml -- --check
PYO3_PYTHON="$root/.venv/bin/python" cargo clippy --release --manifest-path study/python/Cargo.toml -- -D warnings

step "Release build: library, FMU, examples"
cargo build --release --workspace --examples
cargo run --release -p fmu_build
fmu=target/fmu/MarsRover.fmu
archives=(target/fmu/MarsRover.fmu target/fmu/Terrain.fmu target/fmu/MarsRover-fmi3.fmu target/fmu/Terrain-fmi3.fmu)
sum1=$(sha256sum "${archives[@]}")
cargo run --release -q -p fmu_build -- --no-cargo > /dev/null
sum2=$(sha256sum "${archives[@]}")
if [ "$sum1" != "$sum2" ]; then
  echo "rebuilding the FMUs changed their bytes:" >&2
  diff <(echo "$sum1") <(echo "$sum2") >&2
  exit 1
fi
echo "rebuilt FMUs are byte-identical (sha256):"
echo "$sum1"
if ! git diff --quiet -- modelDescription/ docs/variables.md 2>/dev/null; then
  echo "modelDescription/ or docs/variables.md changed when rebuilt: commit the generated files" >&2
  git --no-pager diff --stat -- modelDescription/ docs/variables.md >&2
  exit 1
fi
# The packed descriptions are the checked-in ones dated with the HEAD commit's time.
if [ -z "${SOURCE_DATE_EPOCH:-}" ] && git rev-parse -q --verify HEAD > /dev/null 2>&1; then
  want=$(date -u -d "@$(git log -1 --format=%ct)" +%Y-%m-%dT%H:%M:%SZ)
  for m in MarsRover:modelDescription Terrain:modelDescription/Terrain \
      MarsRover-fmi3:modelDescription/fmi3 Terrain-fmi3:modelDescription/fmi3/Terrain; do
    packed=target/fmu/${m%%:*}/modelDescription.xml
    if ! diff <(sed "s/ generationDateAndTime=\"$want\"//" "$packed") "${m#*:}/modelDescription.xml" > /dev/null; then
      echo "$packed is not ${m#*:}/modelDescription.xml dated $want" >&2
      exit 1
    fi
  done
  echo "packed descriptions dated $want (the HEAD commit)"
fi

step "The study runner's Python module (pip install ./study: maturin builds study/python)"
# (maturin, pinned in requirements.txt, is run from the venv: its bin on PATH)
PATH="$root/.venv/bin:$PATH" .venv/bin/python -m pip install --quiet --disable-pip-version-check \
  --no-build-isolation ./study
.venv/bin/python -c "import fmi_study; print('fmi_study', fmi_study.__file__)"

step "Shipped libraries: symbol-version audit (glibc <= 2.17, system libraries only)"
shipped=(target/fmu/MarsRover/binaries/linux64/MarsRover.so target/fmu/Terrain/binaries/linux64/Terrain.so
  target/fmu/MarsRover-fmi3/binaries/x86_64-linux/MarsRover.so target/fmu/Terrain-fmi3/binaries/x86_64-linux/Terrain.so)
bash tests/portability/audit_libs.sh "${shipped[@]}"
# No path of this machine in them (fmu_build remaps the cargo home): their bytes must not
# depend on where they were built.
for lib in "${shipped[@]}"; do
  for p in "$PWD" "${CARGO_HOME:-$HOME/.cargo}"; do
    if grep -aqF "$p" "$lib"; then
      echo "$lib names the build machine's path $p" >&2
      exit 1
    fi
  done
done
# Every FMU stays under 400,000 bytes, zipped.
for a in "${archives[@]}"; do
  bytes=$(stat -c %s "$a")
  echo "$a: $bytes bytes (limit 400,000)"
  if [ "$bytes" -ge 400000 ]; then
    echo "$a is $bytes bytes: not under 400,000" >&2
    exit 1
  fi
done

step "Debian 11 (glibc 2.31): the FMUs loaded and run with its own python3 in a chroot"
bash tests/portability/debian11_load.sh target/fmu/MarsRover target/fmu/Terrain \
  target/fmu/MarsRover-fmi3 target/fmu/Terrain-fmi3

step "Test-only builds with panic injection (never shipped)"
# FMI 3.0 (tests/robustness3.rs) first, in the same target directory, so that only the crate is
# compiled again; its library is kept where the tests look for it.
CARGO_TARGET_DIR=target/panic-injection cargo build --release --lib --features panic-injection,fmi3
mkdir -p target/panic-injection-fmi3/release
cp target/panic-injection/release/libmars_rover.so target/panic-injection-fmi3/release/
CARGO_TARGET_DIR=target/panic-injection cargo build --release --lib --features panic-injection
# The audit must see a fault: this test-only library is the same crate linked natively, so it
# needs this machine's glibc.
native=target/panic-injection/release/libmars_rover.so
if audit=$(bash tests/portability/audit_libs.sh "$native" 2>&1) || ! grep -q 'needs GLIBC_2' <<< "$audit"; then
  echo "the audit does not reject $native (linked against $(ldd --version | sed -n 1p)) for its glibc versions:" >&2
  echo "$audit" >&2
  exit 1
fi
echo "the audit rejects the natively linked $native: ${audit#*: }"

step "Rust tests (release)"
cargo test --release --workspace

step "Benchmarks, quick mode (figures only, no thresholds: BENCHMARKS.md has the full runs)"
cargo run --release -q --example bench -- --quick
.venv/bin/python tests/python/bench_fmpy.py --quick
.venv/bin/python tests/python/bench_study.py --quick

step "Python tests"
MARS_ROVER_FMU="$root/$fmu" MARS_ROVER_TERRAIN_FMU="$root/target/fmu/Terrain.fmu" \
  MARS_ROVER_FMU3="$root/target/fmu/MarsRover-fmi3.fmu" \
  MARS_ROVER_TERRAIN_FMU3="$root/target/fmu/Terrain-fmi3.fmu" \
  .venv/bin/python -m pytest -q -p no:cacheprovider tests/python

# The identities (GUID, instantiation token) of the built FMUs and their dependency tables,
# for the builds below that should embed them as fmu_build's do (else an instrumented build
# measures the tables when first asked: about 12 s of the rover's fuzz minute).
export_identities() {
  export MARSROVER_GUID=$(sed -n 's/.* guid="\([^"]*\)".*/\1/p' target/fmu/MarsRover/modelDescription.xml | head -1)
  export TERRAIN_GUID=$(sed -n 's/.* guid="\([^"]*\)".*/\1/p' target/fmu/Terrain/modelDescription.xml | head -1)
  export MARSROVER_TOKEN=$(sed -n 's/.* instantiationToken="\([^"]*\)".*/\1/p' target/fmu/MarsRover-fmi3/modelDescription.xml | head -1)
  export TERRAIN_TOKEN=$(sed -n 's/.* instantiationToken="\([^"]*\)".*/\1/p' target/fmu/Terrain-fmi3/modelDescription.xml | head -1)
  eval "$("$root/target/release/fmu_build" --dependencies)"
}

# Coverage-guided fuzzing and AddressSanitizer need the nightly toolchain. Without it these two
# stages are skipped, and the line below says so: they never pass silently.
if ! cargo +nightly --version > /dev/null 2>&1; then
  step "Fuzzing and AddressSanitizer"
  echo "SKIPPED: no nightly toolchain (cargo +nightly): the fuzz targets and the AddressSanitizer run of fmi_host and robustness did not run"
else
  step "Fuzzing: each target of fuzz/ for 60 s with its corpus and dictionary, then its regression inputs (fails on a crash, leak or timeout)"
  fuzz_version=0.13.2
  if ! cargo fuzz --version 2> /dev/null | grep -q " $fuzz_version\$"; then
    cargo install --locked cargo-fuzz --version "$fuzz_version"
  fi
  # The fuzz build embeds the FMUs' GUIDs and dependency tables as fmu_build's builds do (else
  # each target computes them first, which instrumented takes most of its minute).
  export_identities
  (cd fuzz && cargo fmt -- --check && cargo +nightly fuzz build -O)
  unset MARSROVER_GUID TERRAIN_GUID MARSROVER_TOKEN TERRAIN_TOKEN MARSROVER_DEPENDENCIES \
    TERRAIN_DEPENDENCIES
  work=target/fuzz
  mkdir -p "$work"
  for t in fmu_state call_sequence string_args; do
    # New inputs go to a scratch directory; the checked-in corpus is only read.
    rm -rf "${work:?}/$t"
    mkdir -p "$work/$t"
    cat fuzz/dict/fmi2.dict fuzz/dict/fmi3.dict "fuzz/dict/$t.dict" > "$work/$t.dict"
    # The timeout catches a call that never returns; a legitimate slow input (an accepted state
    # whose euler steps take the most internal steps allowed) takes about 20 s instrumented.
    if ! fuzz/target/x86_64-unknown-linux-gnu/release/$t -max_total_time=60 -timeout=60 \
        -print_final_stats=1 -dict="$work/$t.dict" -artifact_prefix="$work/$t-" \
        "$work/$t" "fuzz/corpus/$t" > "$work/$t.log" 2>&1; then
      tail -60 "$work/$t.log" >&2
      echo "fuzz target $t failed: its input is in $work/ (replay: fuzz/target/x86_64-unknown-linux-gnu/release/$t FILE)" >&2
      exit 1
    fi
    echo "$t: $(grep -E '^stat::number_of_executed_units' "$work/$t.log" | awk '{print $2}') executions in 60 s, $(grep -oE 'cov: [0-9]+' "$work/$t.log" | tail -1), 0 crashes"
    # The inputs that once failed (fuzz/regressions/, see fuzz/README.md), each run once.
    if [ -d "fuzz/regressions/$t" ]; then
      if ! fuzz/target/x86_64-unknown-linux-gnu/release/$t -runs=1 -timeout=60 \
          fuzz/regressions/$t/* > "$work/$t-regressions.log" 2>&1; then
        tail -60 "$work/$t-regressions.log" >&2
        echo "fuzz target $t failed on a regression input of fuzz/regressions/$t (its log: $work/$t-regressions.log)" >&2
        exit 1
      fi
      echo "$t: $(ls fuzz/regressions/$t | wc -l) regression inputs replayed"
    fi
  done

  step "AddressSanitizer + LeakSanitizer: fmi_host, robustness, fmi3_host and robustness3 against sanitized builds of the libraries"
  asan=target/asan
  triple=x86_64-unknown-linux-gnu
  lib="$asan/$triple/release/libmars_rover.so"
  export ASAN_OPTIONS=detect_leaks=1
  # One target directory for the three libraries and the tests (the dependencies are built
  # once); without LTO and with parallel code generation, as only the checks matter here. The
  # test binaries hold the sanitizer runtime and export it to the libraries they load.
  export RUSTFLAGS="-Zsanitizer=address -Clink-arg=-Wl,--export-dynamic" CARGO_TARGET_DIR="$asan" \
    CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16
  # The unpacked FMUs of fmu_build with sanitized libraries in place of the shipped ones.
  mkdir -p "$asan/fmu"
  for m in MarsRover Terrain MarsRover-fmi3 Terrain-fmi3; do
    rm -rf "${asan:?}/fmu/$m"
    cp -r "target/fmu/$m" "$asan/fmu/$m"
  done
  # (Each build embeds the identities fmu_build gives the shipped ones.)
  export_identities
  cargo +nightly build --release --lib --target "$triple" --features single-version,terrain-fmu
  cp "$lib" "$asan/fmu/Terrain/binaries/linux64/Terrain.so"
  cargo +nightly build --release --lib --target "$triple" --features single-version,terrain-fmu,fmi3
  cp "$lib" "$asan/fmu/Terrain-fmi3/binaries/x86_64-linux/Terrain.so"
  cargo +nightly build --release --lib --target "$triple" --features panic-injection
  cp "$lib" "$asan/panic-injection.so"
  cargo +nightly build --release --lib --target "$triple" --features panic-injection,fmi3
  cp "$lib" "$asan/panic-injection-fmi3.so"
  cargo +nightly build --release --lib --target "$triple" --features single-version,fmi3
  cp "$lib" "$asan/fmu/MarsRover-fmi3/binaries/x86_64-linux/MarsRover.so"
  cargo +nightly build --release --lib --target "$triple" --features single-version
  cp "$lib" "$asan/fmu/MarsRover/binaries/linux64/MarsRover.so"
  # RUST_BACKTRACE=0: a backtrace printed for an injected panic fills std's symbol cache inside
  # the panic-injection library, which is lost when the library is unloaded (a report that is
  # not the FMU's).
  RUST_BACKTRACE=0 MARS_ROVER_FMU_DIR="$root/$asan/fmu/MarsRover" \
    MARS_ROVER_PANIC_SO="$root/$asan/panic-injection.so" \
    MARS_ROVER_PANIC3_SO="$root/$asan/panic-injection-fmi3.so" \
    cargo +nightly test --release --target "$triple" --test fmi_host --test robustness \
      --test fmi3_host --test robustness3 2>&1 |
    tee "$asan/tests.log"
  if grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer)' "$asan/tests.log"; then
    echo "AddressSanitizer/LeakSanitizer reported errors (see $asan/tests.log)" >&2
    exit 1
  fi
  echo "AddressSanitizer/LeakSanitizer: 0 reports"
  unset RUSTFLAGS CARGO_TARGET_DIR CARGO_PROFILE_RELEASE_LTO CARGO_PROFILE_RELEASE_CODEGEN_UNITS \
    MARSROVER_GUID TERRAIN_GUID MARSROVER_TOKEN TERRAIN_TOKEN MARSROVER_DEPENDENCIES \
    TERRAIN_DEPENDENCIES
fi
