#!/usr/bin/env bash
# Installs the packages the studies need beyond the build (Debian 12):
#   liggghts                    LIGGGHTS 3.8.0, for the cross-check in validation/liggghts/
#   python3-numpy               the cross-check's generator and analysis scripts
# Not needed to build or test hxdem (scripts/setup.sh does that), and not run by
# CI: liggghts pulls in OpenMPI and VTK.
# Usage: scripts/setup-study.sh     Safe to run again: installs only what is missing.
set -euo pipefail
packages=(liggghts python3-numpy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "hxdem setup-study: all present (${packages[*]})"
  exit 0
fi
echo "hxdem setup-study: installing ${missing[*]}"
sudo=
[ "$(id -u)" -eq 0 ] || sudo=sudo
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
