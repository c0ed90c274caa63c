#!/usr/bin/env bash
# Installs the Debian packages foamcouple needs (as root); only checks when they are already there.
# openfoam (+ openmpi-bin for --np, openfoam-examples for the DPMFoam peer benchmark): the gas solver; g++ + dpkg-dev: build the fvOption library against 'apt-get source openfoam';
# paraview + python3-paraview: pvbatch opens case.foam and the particle series in the smoke tests.
set -euo pipefail
need=()
for pkg in openfoam openfoam-examples openmpi-bin g++ dpkg-dev paraview python3-paraview; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
src_list=/etc/apt/sources.list.d/foamcouple-src.sources
added_src=0
if ! grep -rqsE '^(Types:.*deb-src|deb-src )' /etc/apt/sources.list /etc/apt/sources.list.d/; then
  if [ "$(id -u)" -ne 0 ]; then echo "foamcouple: need root to add a deb-src entry ($src_list)" >&2; exit 2; fi
  cat > "$src_list" <<SRC
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  added_src=1
fi
if [ ${#need[@]} -gt 0 ] || [ $added_src -eq 1 ]; then
  if [ "$(id -u)" -ne 0 ]; then echo "foamcouple: missing Debian packages ${need[*]}; run 'sudo make system'" >&2; exit 2; fi
  echo "foamcouple: installing ${need[*]:-(deb-src index)}"
  apt-get update -qq
  [ ${#need[@]} -gt 0 ] && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
exit 0
