#!/usr/bin/env bash
# Checks the Rust toolchain before `make setup` builds anything: cargo at least the workspace's
# rust-version, with rustfmt and clippy. Debian 12's own rustc is too old, so the toolchain comes
# from rustup. Prints what is missing and how to install it; exit 1 when something is.
set -u
cd "$(dirname "$0")/.."
need=$(sed -n 's/^rust-version *= *"\([0-9.]*\)".*/\1/p' Cargo.toml | head -n 1)
how="install rustup (Debian 13 and later: apt-get install rustup; otherwise the rustup installer from the Rust
       project's website), then: rustup toolchain install stable --component rustfmt --component clippy"
if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo (Rust >= $need) is not on PATH." >&2
  echo "setup: $how" >&2
  echo "setup: if it is installed, put ~/.cargo/bin on PATH." >&2
  exit 1
fi
have=$(cargo --version | awk '{print $2}')
if [ "$(printf '%s\n%s\n' "$need" "${have%%-*}" | sort -V | head -n 1)" != "$need" ]; then
  echo "setup: cargo $have is older than the workspace's rust-version $need." >&2
  echo "setup: rustup update stable (or: $how)" >&2
  exit 1
fi
for c in fmt clippy; do
  if ! cargo "$c" --version >/dev/null 2>&1; then
    echo "setup: cargo $c is missing (component $([ $c = fmt ] && echo rustfmt || echo clippy))." >&2
    echo "setup: rustup component add $([ $c = fmt ] && echo rustfmt || echo clippy)" >&2
    exit 1
  fi
done
