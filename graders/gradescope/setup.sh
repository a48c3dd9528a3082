#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image. It installs
# virtwork: a prebuilt binary in bin/virtwork if the autograder zip has one, else it builds the
# virtwork source tree the zip carries in virtwork/ (Cargo.toml at its top) with rustup's Rust.
set -euo pipefail
SRC="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ -x "$SRC/bin/virtwork" ]; then
  install -m 0755 "$SRC/bin/virtwork" /usr/local/bin/virtwork
elif [ -f "$SRC/virtwork/Cargo.toml" ]; then
  if ! command -v cargo >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq curl build-essential >/dev/null
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal
    # shellcheck disable=SC1091
    . "$HOME/.cargo/env"
  fi
  cargo install --locked --path "$SRC/virtwork" --root /usr/local
else
  echo "setup.sh: put a virtwork binary in bin/virtwork or the source tree in virtwork/" >&2
  exit 1
fi
virtwork --version
