#!/usr/bin/env bash
# Checks that `cargo build --release --bins` and `cargo test --release` build every shared dependency with the
# same features. Cargo (resolver 2) turns on a dev-dependency's features only when tests are built: a shared
# crate that gets another feature set there (serde, rustix, ...) is compiled twice, and with it everything
# above it: the main job's build after the tests' (or the other way round) rebuilds the whole workspace.
# Exit 1 naming each crate whose features differ (fix: request those features in a normal dependency).
set -euo pipefail
cd "$(dirname "$0")/.."
features() { cargo tree --workspace "${@:2}" --prefix none -f '{p} [{f}]' -e "$1" | sed 's/ (\*)$//' | sort -u; }
# coop_test_support is a dev-dependency only (no binary, no crate's normal dependency): the normal build never
# compiles it, so it is no root of the normal tree (its feature `runtime` is on only where tests are built)
normal=$(features normal,build --exclude coop_test_support)
with_tests=$(features normal,build,dev)
# a crate (name and version) of the normal build whose feature set differs once the tests are built
diff=$(comm -23 <(echo "$normal") <(echo "$with_tests") | grep -v '^$' || true)
if [ -n "$diff" ]; then
  echo "check_features.sh: these crates get other features when the tests are built (each is compiled twice):" >&2
  echo "$diff" | sed 's/^/  /' >&2
  exit 1
fi
echo "check_features.sh: the normal and the test build share every dependency's features"
