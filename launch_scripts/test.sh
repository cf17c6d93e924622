#!/usr/bin/env bash
# The test suite: Rust unit/integration tests, then the Python tests that hold our
# binaries against independent references (rclpy/Fast DDS, Pinocchio, MCAP readers).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup_venv.sh
export COOP_VENV="$PWD/.venv"
cargo build --release --workspace --bins
cargo test --release --workspace
if compgen -G "tests/python/test_*.py" > /dev/null; then
  .venv/bin/python -m pytest -q tests/python
fi
