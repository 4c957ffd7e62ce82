#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs every build and test dependency of cinetrack from Debian 12's packages.
# Safe to run again: when everything is present it changes nothing and exits at once.
#
# The Vulkan backend runs without a GPU on Mesa's lavapipe, but lavapipe has ray tracing
# only from Mesa 24.1 on, which Debian 12 ships in bookworm-backports. The backports
# entry is derived from the machine's own Debian source entry (whatever mirror it uses),
# so no host name is written anywhere.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config clang clang-tidy libclang-rt-14-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libembree-dev libbullet-dev nlohmann-json3-dev libtbb-dev libassimp-dev
  libvulkan-dev glslc vulkan-validationlayers
  mono-mcs mono-runtime python3 python3-numpy python3-matplotlib python3-jsonschema ffmpeg libpng-dev
  patchelf abigail-tools
)
backport_packages=(mesa-vulkan-drivers)
min_mesa=24.1

# --- Godot engine tests (engines/godot) ---
# godot3-server runs the engine tests headless. Godot's C headers are in no binary
# package: scripts/godot-headers.sh takes them from Debian's source package, below.
packages+=(godot3-server)
# --- end Godot ---

log() { printf 'setup-deps: %s\n' "$*" >&2; }

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

mesa_ok=0
mesa_version=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
if [ -n "$mesa_version" ] && dpkg --compare-versions "$mesa_version" ge "$min_mesa"; then
  mesa_ok=1
fi

# --- Godot engine tests: GDNative headers into an ignored cache (no-op once there), here
# when every package is present (the script exits below), else after the installs, which
# bring the python3 the header generator needs ---
godot_headers() { bash "$(dirname "${BASH_SOURCE[0]}")/godot-headers.sh"; }
if [ ${#missing[@]} -eq 0 ] && [ $mesa_ok = 1 ]; then godot_headers; fi
# --- end Godot ---

if [ ${#missing[@]} -eq 0 ] && [ $mesa_ok = 1 ]; then
  log "all dependencies present"
  exit 0
fi

if [ "$(id -u)" != 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    log "missing packages (${missing[*]:-} mesa-vulkan-drivers>=$min_mesa) and not root: run as root"
    exit 1
  fi
else
  SUDO=
fi

. /etc/os-release
codename=${VERSION_CODENAME:?cannot tell the Debian codename from /etc/os-release}
backports="${codename}-backports"

# Finds the URI of the machine's main Debian entry: the deb822 file first, then the
# one-line format. Only entries that carry the release's own suite count.
debian_uri() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk -v suite="$codename" '
      BEGIN { RS=""; FS="\n" }
      {
        uri=""; ok=0; deb=0
        for (i = 1; i <= NF; i++) {
          if ($i ~ /^URIs:/)   { sub(/^URIs:[ \t]*/, "", $i); split($i, u, /[ \t]+/); uri=u[1] }
          if ($i ~ /^Types:/ && $i ~ /(^|[ \t])deb([ \t]|$)/) deb=1
          if ($i ~ /^Suites:/) { n=split($i, s, /[ \t]+/); for (j = 2; j <= n; j++) if (s[j] == suite) ok=1 }
        }
        if (ok && deb && uri != "") { print uri; exit }
      }' "$f" && return 0
  done
  local lists=(/etc/apt/sources.list /etc/apt/sources.list.d/*.list)
  local l
  for l in "${lists[@]}"; do
    [ -f "$l" ] || continue
    awk -v suite="$codename" '$1 == "deb" {
        i = 2; if ($i ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
        if ($(i+1) == suite) { print $i; exit } }' "$l"
  done
}

if ! apt-cache policy 2>/dev/null | grep -q "$backports"; then
  uri=$(debian_uri | head -n 1)
  [ -n "$uri" ] || { log "no Debian source entry for '$codename' found to derive $backports from"; exit 1; }
  log "adding $backports from the machine's own Debian entry"
  printf 'Types: deb\nURIs: %s\nSuites: %s\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
    "$uri" "$backports" | $SUDO tee /etc/apt/sources.list.d/cinetrack-backports.sources >/dev/null
fi

export DEBIAN_FRONTEND=noninteractive
log "updating package lists"
$SUDO apt-get update -q
if [ ${#missing[@]} -gt 0 ]; then
  log "installing ${missing[*]}"
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
if [ $mesa_ok = 0 ]; then
  log "installing ${backport_packages[*]} from $backports (lavapipe with ray tracing)"
  $SUDO apt-get install -y -q --no-install-recommends -t "$backports" "${backport_packages[@]}"
fi
# --- Godot engine tests: the headers, now that python3 is installed ---
godot_headers
# --- end Godot ---
log "done"
