#!/usr/bin/env bash
# Installs the Debian packages the build needs, only those missing.
# MuJoCo 2.2.2 (libmujoco-dev), libclang for bindgen, fontconfig + fonts for
# the PNG plots' text; python3 with venv for the Python package
# (scripts/python-test.sh, `pip install ./python`).
set -euo pipefail
packages=(libmujoco-dev libclang-dev pkg-config libfontconfig1-dev fonts-dejavu-core)
command -v python3 >/dev/null || packages+=(python3)
# Debian's python3 makes venvs only with python3-venv (ensurepip).
python3 -c "import ensurepip, venv" 2>/dev/null || packages+=(python3-venv)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi
