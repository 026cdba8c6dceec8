#!/usr/bin/env bash
# The one test command (README "Test"): installs what it needs, then runs every check.
#
#   ./scripts/test.sh            everything: lints, docs, Rust tests, Python build and
#                                tests, criterion benchmarks in a short mode
#   BENCH=0 ./scripts/test.sh    the same without the benchmarks
#
# Needs: cargo (rustup toolchain), python3 (>= 3.9) with venv, network access to
# crates.io and PyPI on the first run.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

step() { printf '\n==> %s\n' "$*"; }

step "Python virtual environment (.venv) with the test tools"
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r python/requirements-dev.txt
export VIRTUAL_ENV="$root/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
export PYO3_PYTHON="$VIRTUAL_ENV/bin/python"

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (all targets, -D warnings)"
cargo clippy --workspace --all-targets --release -- -D warnings

step "rustdoc (-D warnings)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

step "Rust tests (release: the statistical tests draw millions of samples)"
cargo test --release

if [ -f pyproject.toml ]; then
    step "Python extension (maturin develop --release)"
    maturin develop --release --quiet
    step "pytest"
    python -m pytest -q python/tests
    step "type stubs (mypy.stubtest)"
    python -m mypy.stubtest pyalign._pyalign
    step "the wheel as a user installs it, alone in a fresh venv: examples/quickstart.py"
    rm -rf target/wheels target/wheel-venv
    maturin build --release --strip --quiet --out target/wheels
    python -m venv target/wheel-venv
    wheels=(target/wheels/gyroalign-*.whl)
    target/wheel-venv/bin/python -m pip install --quiet "${wheels[0]}[plot,pandas]"
    smoke=$(mktemp -d)
    # From an empty folder, so that `import pyalign` can only find the installed wheel.
    (cd "$smoke" && "$root/target/wheel-venv/bin/python" -c \
        'import sys, pyalign; assert pyalign.__file__.startswith(sys.prefix), pyalign.__file__' \
        && "$root/target/wheel-venv/bin/python" "$root/examples/quickstart.py" > stdout.txt \
        && test -s fig8.png && grep -q two_stage stdout.txt)
    rm -rf "$smoke"
fi

if [ "${BENCH:-1}" != "0" ]; then
    step "criterion benchmarks, short mode (figures are printed; they do not gate)"
    cargo bench -p gyroalign-benches --benches -- --quick --noplot
fi

step "all checks passed"
