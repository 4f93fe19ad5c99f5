#!/usr/bin/env bash
# The project's test command: setup, formatting, lints, then the test suite in release mode
# (the physics tests are heavy and are ignored in debug builds).
#
#   bash scripts/test.sh                  # everything
#   bash scripts/test.sh dam_break        # extra arguments go to `cargo test --release`
#   bash scripts/test.sh -- --nocapture
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

step() { printf '\n==> %s\n' "$*"; }

step "bash scripts/setup.sh"
bash scripts/setup.sh

step "cargo fmt --check"
cargo fmt --check

step "cargo clippy --all-targets --release -- -D warnings"
cargo clippy --all-targets --release -- -D warnings

step "cargo test --release $*"
cargo test --release "$@"
