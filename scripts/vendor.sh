#!/usr/bin/env bash
# Recreates a vendored crate under vendor/: the crate exactly as published on crates.io
# (checksum verified, the one Cargo.lock recorded before the patch), minus files the build
# does not use, plus its patch from patches/. Cargo.toml's [patch.crates-io] points the crate
# there. Needs network (or the crate in cargo's cache).
#   usage: bash scripts/vendor.sh rustdds|mcap          rewrite vendor/CRATE
#          bash scripts/vendor.sh rustdds|mcap --check  compare with vendor/CRATE, change nothing
#
# rustdds 0.15.1 + patches/rustdds-0.15.1-held-heartbeat.patch (a git format-patch, applied
#   from its "From " line on), without interop/, scripts/, its shell scripts and the
#   examples' logging-config.yaml;
# mcap 0.26.0 + patches/mcap-0.26.0-message-writes.patch, without tests/ (4 MB of sample
#   files), benches/, examples/ and the manifest's [[example]], [[test]] and [[bench]]
#   tables that name them.
set -euo pipefail
cd "$(dirname "$0")/.."
name=${1:?usage: bash scripts/vendor.sh rustdds|mcap [--check]}
case $name in
  rustdds)
    version=0.15.1
    sha=42683a88b9dc025d7d45771b88d20846443b4901ec4b045ca78b8dd316ab616f
    patch=patches/rustdds-0.15.1-held-heartbeat.patch
    # logging-config.yaml: the crate's own .gitignore keeps them out of this repository
    drop=(interop scripts 'examples/*/logging-config.yaml') ;;
  mcap)
    version=0.26.0
    sha=25b1b2f270daee3b73d6b723a62a3121f228387114fbd831e3727542927232b6
    patch=patches/mcap-0.26.0-message-writes.patch
    drop=(tests benches examples) ;;
  *) echo "vendor.sh: no vendored crate '$name' (rustdds, mcap)" >&2; exit 2 ;;
esac
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
crate=$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/"$name-$version.crate" 2>/dev/null | head -1 || true)
if [ -z "$crate" ]; then
  crate=$tmp/$name-$version.crate
  curl -sSfL -o "$crate" "https://static.crates.io/crates/$name/$name-$version.crate"
fi
echo "$sha  $crate" | sha256sum -c --quiet -
tar -xzf "$crate" -C "$tmp"
src=$tmp/$name-$version
for d in "${drop[@]}"; do rm -rf "${src:?}"/$d; done  # $d unquoted: it may be a glob
rm -f "$src"/*.sh "$src/Cargo.lock" "$src/.cargo_vcs_info.json"
if [ "$name" = mcap ]; then
  python3 - "$src/Cargo.toml" <<'PY'
import re, sys
p = sys.argv[1]
s = open(p).read()
s = re.sub(r'\n\[\[(example|test|bench)\]\]\n(?:[^\[\n][^\n]*\n)*', '\n', s)
open(p, 'w').write(s)
PY
fi
# a git format-patch is applied from its "From " line on; a plain diff whole (patch skips
# the description above its first hunk)
if grep -q '^From ' "$patch"; then
  sed -n '/^From /,$p' "$patch" | (cd "$src" && patch -p1 --quiet)
else
  (cd "$src" && patch -p1 --quiet) <"$patch"
fi
if [ "${2:-}" = "--check" ]; then
  diff -r "$src" "vendor/$name" && echo "vendor/$name is $name $version + $patch"
  exit
fi
rm -rf "vendor/$name" && mkdir -p vendor && cp -r "$src" "vendor/$name"
echo "vendor/$name: $name $version + $patch"
