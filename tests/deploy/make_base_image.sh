#!/usr/bin/env bash
# Builds the Debian bookworm base image locally (no registry is reachable here): debootstrap a
# minimal root file system from the apt mirror this machine is configured with, then
# `podman import` it as localhost/skygvins-base:bookworm. Does nothing if the image exists.
# Usage: tests/deploy/make_base_image.sh [IMAGE_NAME]
set -euo pipefail
image="${1:-localhost/skygvins-base:bookworm}"
if podman image exists "$image"; then
  echo "make_base_image: $image already present"
  exit 0
fi
# The mirror the host's apt uses (deb822 sources first, then the classic list).
mirror="$(grep -hE '^URIs:' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -1 | awk '{print $2}')"
if [ -z "$mirror" ]; then
  mirror="$(grep -hE '^deb ' /etc/apt/sources.list 2>/dev/null | grep -v security | head -1 | awk '{print $2}')"
fi
mirror="${mirror:-http://deb.debian.org/debian}"
root="$(mktemp -d /var/tmp/skygvins-rootfs.XXXXXX)"
trap 'rm -rf "$root"' EXIT
echo "make_base_image: debootstrap bookworm from $mirror into $root"
debootstrap --variant=minbase --include=ca-certificates bookworm "$root" "$mirror" >"$root.log" 2>&1 \
  || { tail -30 "$root.log"; echo "make_base_image: debootstrap failed (log $root.log)" >&2; exit 1; }
rm -f "$root.log"
# Same apt sources as the host inside the image (security updates included), then a small image.
cat >"$root/etc/apt/sources.list" <<SRC
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb ${mirror%/debian}/debian-security bookworm-security main
SRC
# Slim like Debian's -slim images: no manual pages, translations or docs (copyright files stay),
# now and for every package installed later.
cat >"$root/etc/dpkg/dpkg.cfg.d/90-skygvins-slim" <<'CFG'
path-exclude /usr/share/man/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/info/*
CFG
find "$root/usr/share/doc" -mindepth 2 ! -name copyright ! -type d -delete
rm -rf "$root"/usr/share/man/* "$root"/usr/share/info/*
mkdir -p "$root/usr/share/man/man1"   # openjdk's postinst (fastddsgen) links a man page there
find "$root/usr/share/locale" -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +
rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/cache/apt/*.bin "$root"/var/lib/apt/lists/*
tar -C "$root" -c . | podman import --change 'CMD ["/bin/bash"]' - "$image" >/dev/null
echo "make_base_image: imported $image"
