#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The Debian package on a clean Debian 12 (docs/DEPLOY.md): installs corral_*.deb with
# apt-get into a fresh Debian 12 root (debootstrap --variant=minbase bookworm, made once and
# kept as a tarball in CACHE) and runs `corral launch --clock lockstep` there, in its own
# mount, PID and network namespaces (loopback only), which must capture (exit 0).
#
#   deploy/test-deb.sh corral_0.1.0_amd64.deb
#   deploy/test-deb.sh --build build      # first packs build/ (cpack, the corral package only)
#
# CACHE: $CORRAL_DEB_CACHE, else /var/cache/corral-test-deb. Mirror: $CORRAL_DEBIAN_MIRROR,
# else http://deb.debian.org/debian. Exit 0: installed and captured; 77: cannot run here
# (not root, no debootstrap or unshare, the mirror unreachable), with the reason; 1: failed.
# ctest runs it as deb_installs_and_captures (label deb).
set -euo pipefail

skip() {
  echo "test-deb: SKIPPED: $*" >&2
  exit 77
}
die() {
  echo "test-deb: FAILED: $*" >&2
  exit 1
}

[[ $# -ge 1 ]] || die "usage: $0 corral_VERSION_ARCH.deb | --build BUILD_DIR"
[[ $(id -u) -eq 0 ]] || skip "needs root (debootstrap, chroot, namespaces)"
for t in debootstrap unshare chroot mount ip tar flock; do
  command -v "$t" >/dev/null 2>&1 || skip "no $t here (Debian: apt-get install debootstrap iproute2)"
done
mirror=${CORRAL_DEBIAN_MIRROR:-http://deb.debian.org/debian}
security=${CORRAL_DEBIAN_SECURITY:-http://deb.debian.org/debian-security}
cache=${CORRAL_DEB_CACHE:-/var/cache/corral-test-deb}
mkdir -p "$cache"
work=$(mktemp -d "$cache/run.XXXXXX")
cleanup() {
  # The mounts were made in a private mount namespace that is gone by now; never remove
  # through a mount that is still there.
  if findmnt -rn -o TARGET | grep -q "^$work/"; then
    echo "test-deb: $work still has mounts, left in place" >&2
  else
    rm -rf "$work"
  fi
}
trap cleanup EXIT

if [[ $1 == --build ]]; then
  [[ $# -ge 2 && -f $2/CPackConfig.cmake ]] || die "--build needs a configured build folder (CPackConfig.cmake)"
  echo "test-deb: packing $2 (cpack, the corral package)" >&2
  (cd "$work" && cpack --config "$(realpath "$2")/CPackConfig.cmake" -B "$work/pack" \
    -D CPACK_COMPONENTS_ALL=corral >"$work/cpack.log" 2>&1) || {
    tail -30 "$work/cpack.log" >&2
    die "cpack failed"
  }
  debs=("$work"/pack/corral_*.deb)
  [[ -f ${debs[0]} ]] || die "cpack made no corral_*.deb: $(ls "$work/pack")"
  deb=${debs[0]}
else
  deb=$(realpath "$1")
  [[ -f $deb ]] || die "no such package: $1"
fi

/usr/lib/apt/apt-helper download-file "$mirror/dists/bookworm/Release" "$work/Release" >/dev/null 2>&1 ||
  skip "Debian's mirror $mirror is not reachable (set CORRAL_DEBIAN_MIRROR)"

# The clean root, made once (about 2 minutes) and unpacked afresh for every run.
base=$cache/bookworm-minbase.tar
(
  flock 9
  if [[ ! -f $base ]]; then
    echo "test-deb: debootstrap --variant=minbase bookworm (once, into $base)" >&2
    boot=$(mktemp -d "$cache/boot.XXXXXX")
    if ! debootstrap --variant=minbase bookworm "$boot" "$mirror" >"$cache/debootstrap.log" 2>&1; then
      tail -20 "$cache/debootstrap.log" >&2
      rm -rf "$boot"
      die "debootstrap failed ($cache/debootstrap.log)"
    fi
    tar -C "$boot" -cf "$base.tmp" . && mv "$base.tmp" "$base"
    rm -rf "$boot"
  fi
) 9>"$cache/.lock"

root=$work/root
mkdir "$root"
tar -C "$root" -xf "$base"
cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
cp /etc/resolv.conf "$root/etc/resolv.conf"
cp "$deb" "$root/tmp/"
pkg=/tmp/$(basename "$deb")

# In a chroot of its own mount namespace: /proc, /dev, a fresh /dev/shm.
in_root() {
  unshare --mount --pid --fork --propagation private bash -c '
    set -e
    root=$1; shift
    mount -t proc proc "$root/proc"
    mount --rbind /dev "$root/dev"
    mount -t tmpfs tmpfs "$root/dev/shm"
    exec "$@"' in_root "$root" "$@"
}

echo "test-deb: apt-get install $(basename "$deb") into a clean Debian 12 root" >&2
start=$(date +%s)
if ! in_root chroot "$root" /bin/sh -c "export DEBIAN_FRONTEND=noninteractive; apt-get update -qq &&
    apt-get install -y -qq --no-install-recommends $pkg" >"$work/apt.log" 2>&1; then
  tail -30 "$work/apt.log" >&2
  die "apt-get install $pkg failed"
fi
echo "test-deb: installed in $(($(date +%s) - start)) s" >&2

size=$(stat -c %s "$root/usr/bin/corral")
((size < 20 * 1024 * 1024)) || die "/usr/bin/corral is $size bytes, not under 20 MB"
for f in dds/udp-multicast.xml dds/discovery-server-host.xml plot/corral_plot.py scenarios/paper-5.2.yaml; do
  [[ -f $root/usr/share/corral/$f ]] || die "/usr/share/corral/$f is not installed"
done
[[ -f $root/usr/share/man/man1/corral.1.gz ]] || die "no man page"
[[ -f $root/usr/lib/systemd/system/corral-world.service ]] || die "no systemd units"

# The run: a PID namespace (every process reaped with it), a network namespace with its
# loopback only (DDS on 127.0.0.1, nothing on the host's network), the package's corral.
start=$(date +%s)
set +e
unshare --net --mount --pid --fork --propagation private bash -c '
  set -e
  root=$1
  ip link set lo up
  mount -t proc proc "$root/proc"
  mount --rbind /dev "$root/dev"
  mount -t tmpfs tmpfs "$root/dev/shm"
  chroot "$root" /usr/bin/corral --version
  exec chroot "$root" /usr/bin/corral launch --clock lockstep -q --out /tmp/run' run "$root" >"$work/launch.log" 2>&1
rc=$?
set -e
cat "$work/launch.log" >&2
((rc == 0)) || die "corral launch --clock lockstep in the clean root exited $rc (0: captured)"
grep -q "^corral [0-9.]* (commit " "$work/launch.log" || die "corral --version names no commit"
[[ -f $root/tmp/run/result.json ]] || die "the run wrote no result.json"
echo "test-deb: ok: $(basename "$deb") ($((size / 1024)) KiB binary) installed on a clean Debian 12;" \
  "corral launch --clock lockstep captured (exit 0) in $(($(date +%s) - start)) s" >&2
