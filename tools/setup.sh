#!/usr/bin/env bash
# slumplab set-up: Debian packages, OpenFOAM headers + wmake, Python venv.  Idempotent: a second
# run with nothing to do takes seconds (each step checks before it acts).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"

# ---- 1. Debian packages ----
pkgs=(liggghts libliggghts-dev openfoam openmpi-bin libopenmpi-dev build-essential flex bison
      dpkg-dev python3-venv)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
fi

# ---- 2. OpenFOAM v1912 headers from Debian's source package, wmake ready ----
bash "$root/tools/setup_openfoam.sh"

# ---- 3. Python virtual environment ----
stamp=.venv/.requirements.sha
want=$(cat requirements.txt pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r requirements.txt
  # our packages (slumpcore, slumplab, analysis, studies), editable: no sys.path edits anywhere
  .venv/bin/pip install -q --no-deps -e .
  echo "$want" > "$stamp"
fi
echo "setup: ready (LIGGGHTS $(command -v liggghts), $(mpirun --version 2>/dev/null | head -n1))"
