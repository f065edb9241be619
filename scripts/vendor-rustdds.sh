#!/usr/bin/env bash
# Recreates vendor/rustdds: rustdds 0.15.1 exactly as published on crates.io (checksum
# verified, the one Cargo.lock recorded before the patch), minus files the build does not
# use (interop/, scripts/, shell scripts, its Cargo.lock), plus
# patches/rustdds-0.15.1-held-heartbeat.patch. Cargo.toml's [patch.crates-io] points the
# rustdds that ros2-client uses there. Needs network (or the crate in cargo's cache).
#   usage: bash scripts/vendor-rustdds.sh          rewrite vendor/rustdds
#          bash scripts/vendor-rustdds.sh --check  compare with vendor/rustdds, change nothing
set -euo pipefail
cd "$(dirname "$0")/.."
SHA=42683a88b9dc025d7d45771b88d20846443b4901ec4b045ca78b8dd316ab616f
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
crate=$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/rustdds-0.15.1.crate 2>/dev/null | head -1 || true)
if [ -z "$crate" ]; then
  crate=$tmp/rustdds-0.15.1.crate
  curl -sSfL -o "$crate" https://static.crates.io/crates/rustdds/rustdds-0.15.1.crate
fi
echo "$SHA  $crate" | sha256sum -c --quiet -
tar -xzf "$crate" -C "$tmp"
src=$tmp/rustdds-0.15.1
rm -rf "$src/interop" "$src/scripts" "$src"/*.sh "$src/Cargo.lock" "$src/.cargo_vcs_info.json"
sed -n '/^From /,$p' patches/rustdds-0.15.1-held-heartbeat.patch | (cd "$src" && patch -p1 --quiet)
if [ "${1:-}" = "--check" ]; then
  diff -r "$src" vendor/rustdds && echo "vendor/rustdds is rustdds 0.15.1 + the patch"
  exit
fi
rm -rf vendor/rustdds && mkdir -p vendor && cp -r "$src" vendor/rustdds
echo "vendor/rustdds: rustdds 0.15.1 + patches/rustdds-0.15.1-held-heartbeat.patch"
