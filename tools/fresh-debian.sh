#!/usr/bin/env bash
# What a new user on a bare Debian 12 meets: builds a minimal Debian 12 (bookworm) tree with
# mmdebstrap, copies in a Rust toolchain and a clone of this repository, and runs the README's
# commands inside it with chroot. Anything the run had to install by hand, other than `make`
# and the Rust toolchain, is a bug in `make setup`.
#
#   sudo tools/fresh-debian.sh [TARGET...]     # default: setup demo test
#
# Needs root (chroot, bind mounts) and mmdebstrap (installed from Debian if missing). The Rust
# toolchain is copied from the invoking user's rustup installation ($RUSTUP_HOME or ~/.rustup,
# and the proxies in $CARGO_HOME/bin or ~/.cargo/bin): no package registry serves one, and
# Debian 12's rustc is older than the workspace's rust-version. The clone is of this checkout's
# HEAD (commit first). The tree is left in place for a look inside; its path is printed.
set -u
repo=$(cd "$(dirname "$0")/.." && pwd)
targets=("$@"); [ ${#targets[@]} -gt 0 ] || targets=(setup demo test)
[ "$(id -u)" = 0 ] || { echo "fresh-debian: run as root (chroot needs it)" >&2; exit 2; }
rustup_home=${RUSTUP_HOME:-$HOME/.rustup}; cargo_home=${CARGO_HOME:-$HOME/.cargo}
[ -d "$rustup_home/toolchains" ] || { echo "fresh-debian: no rustup toolchain in $rustup_home" >&2; exit 2; }
command -v mmdebstrap >/dev/null || apt-get install -y -qq mmdebstrap >/dev/null \
  || { echo "fresh-debian: could not install mmdebstrap" >&2; exit 1; }

work=$(mktemp -d /var/tmp/vigil-fresh.XXXXXX); root=$work/root; log=$work/log
# The bare tree is made once and kept as a tarball (mmdebstrap takes minutes); each run unpacks
# a fresh copy of it. Delete the tarball to start from Debian's current packages.
cache=${VIGIL_FRESH_CACHE:-/var/tmp/vigil-bookworm-minbase.tar}
if [ ! -s "$cache" ]; then
  echo "fresh-debian: building a minimal Debian 12 (mmdebstrap --variant=minbase bookworm) into $cache"
  mmdebstrap --variant=minbase --format=tar bookworm "$cache.part" >"$work/mmdebstrap.log" 2>&1 && mv "$cache.part" "$cache" \
    || { echo "fresh-debian: mmdebstrap failed (see $work/mmdebstrap.log)" >&2; exit 1; }
fi
mkdir -p "$root" "$log" && tar -C "$root" -xf "$cache" || { echo "fresh-debian: cannot unpack $cache" >&2; exit 1; }
echo "fresh-debian: a bare Debian 12 in $root"
# The host's CA bundle (the machine may reach the registries through its own CA), pointed at
# by environment variables rather than installed into the tree.
mkdir -p "$root/etc/ssl" && cp /etc/ssl/certs/ca-certificates.crt "$root/etc/ssl/host-ca.pem"
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null
mkdir -p "$root/root/.cargo"
cp -a "$rustup_home" "$root/root/.rustup"
cp -a "$cargo_home/bin" "$root/root/.cargo/bin"
git clone -q "$repo" "$root/root/vigil" || { echo "fresh-debian: clone failed" >&2; exit 1; }
# /dev/pts too: a bind mount of /dev does not carry its submounts, and the progress-bar tests
# open a pseudo-terminal (a Debian machine has one).
for m in proc sys dev dev/pts; do mount --bind "/$m" "$root/$m"; done
trap 'for m in dev/pts dev sys proc; do umount -l "$root/$m" 2>/dev/null; done' EXIT
trap 'exit 130' INT TERM

in_tree() {
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 PATH=/root/.cargo/bin:/usr/local/bin:/usr/bin:/bin \
    SSL_CERT_FILE=/etc/ssl/host-ca.pem PIP_CERT=/etc/ssl/host-ca.pem REQUESTS_CA_BUNDLE=/etc/ssl/host-ca.pem \
    CARGO_HTTP_CAINFO=/etc/ssl/host-ca.pem GIT_SSL_CAINFO=/etc/ssl/host-ca.pem bash -c "$1"
}
echo "fresh-debian: the bare tree has $(in_tree 'dpkg-query -W | wc -l') Debian packages;" \
  "python3: $(in_tree 'command -v python3 || echo none'), cc: $(in_tree 'command -v cc || echo none')"
# The README's prerequisite: make itself (it cannot install itself).
in_tree "apt-get update -qq && apt-get install -y -qq make >/dev/null" >"$log/make.log" 2>&1 \
  || { echo "fresh-debian: could not install make (see $log/make.log)" >&2; exit 1; }
before=$(in_tree 'dpkg-query -W -f="\${Package}\n" | sort')
status=0
for t in "${targets[@]}"; do
  start=$(date +%s)
  in_tree "cd /root/vigil && make $t" >"$log/make-$t.log" 2>&1; rc=$?
  echo "fresh-debian: make $t: exit $rc in $(( $(date +%s) - start )) s (log: $log/make-$t.log)"
  if [ $rc != 0 ]; then tail -n 15 "$log/make-$t.log" | sed 's/^/    /'; status=1; break; fi
done
after=$(in_tree 'dpkg-query -W -f="\${Package}\n" | sort')
echo "fresh-debian: make setup installed $(comm -13 <(echo "$before") <(echo "$after") | wc -l) Debian packages" \
  "(list: $work/installed.txt)"
comm -13 <(echo "$before") <(echo "$after") >"$work/installed.txt"
echo "fresh-debian: the tree stays in $work; remove it with: rm -rf $work"
exit $status
