#!/usr/bin/env bash
# Build the OpenFOAM smoke application tools/foam_smoke with wmake (headers
# from Debian's source package, libraries from Debian's libopenfoam).
# The executable goes to build/foam/bin/slumpFoamSmoke.  wmake is incremental,
# so rerunning is cheap.  Needs tools/setup_openfoam.sh (make setup) first.
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
MARKER="$REPO_ROOT/build/openfoam-src/.slumplab-setup-done"
if [ ! -f "$MARKER" ]; then
    echo "build_foam_smoke.sh: OpenFOAM build setup not done ($MARKER missing); run 'make setup' (tools/setup_openfoam.sh)" >&2
    exit 2
fi

# shellcheck source=foam_env.sh disable=SC1091
source "$REPO_ROOT/tools/foam_env.sh"

cd "$REPO_ROOT/tools/foam_smoke"
wmake "$@"

exe="$FOAM_USER_APPBIN/slumpFoamSmoke"
[ -x "$exe" ] || { echo "build_foam_smoke.sh: $exe was not built" >&2; exit 1; }
echo "built $exe"
