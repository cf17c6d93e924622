#!/usr/bin/env bash
# The test suite: Rust unit/integration tests, then the Python tests that hold our
# binaries against independent references (rclpy/Fast DDS, Pinocchio, MCAP readers).
set -euo pipefail
cd "$(dirname "$0")/.."
echo "[test.sh $(date +%T)] venv"
bash .ci/setup_venv.sh
export COOP_VENV="$PWD/.venv"
echo "[test.sh $(date +%T)] cargo build --release --workspace --bins"
cargo build --release --workspace --bins
# unit and integration tests. Left out: the examples (clippy --all-targets compiles them in CI) and
# the binaries as test harnesses (a main.rs holds no tests, tests/tests/integration/architecture.rs
# checks it); the doc tests run on their own below
# With cargo-nextest (on the CI machine), scheduled by .config/nextest.toml: each test its own process,
# two at a time, what judges wall-clock time alone at the end; without it, cargo test (one binary after
# another, the team tests one at a time: slower, same tests)
if cargo nextest --version > /dev/null 2>&1; then
  echo "[test.sh $(date +%T)] cargo nextest run --release --workspace --lib --test '*'"
  cargo nextest run --release --workspace --lib --test '*'
else
  echo "[test.sh $(date +%T)] cargo test --release --workspace --lib --test '*' (no cargo-nextest)"
  cargo test --release --workspace --lib --test '*'
fi
echo "[test.sh $(date +%T)] cargo test --release --workspace --doc"
cargo test --release --workspace --doc
if compgen -G "tests/python/test_*.py" > /dev/null; then
  echo "[test.sh $(date +%T)] pytest tests/python"
  .venv/bin/python -m pytest -q tests/python
fi
