#!/usr/bin/env bash
# Fetch Debian's own OpenFOAM source package (same version as the installed
# binary package) into build/openfoam-src/ and prepare it so that our solvers
# compile with wmake against its headers and link to Debian's libraries.
#
# Idempotent: a marker written last makes reruns return in well under a second.
# Needs root (adds an apt source, may run apt-get update / install).
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
SRC_PARENT="$REPO_ROOT/build/openfoam-src"
FOAM_TREE="$SRC_PARENT/OpenFOAM-v1912"
MARKER="$SRC_PARENT/.slumplab-setup-done"
DEBSRC_FILE="/etc/apt/sources.list.d/slumplab-deb-src.sources"
APT_OPTS=(-o DPkg::Lock::Timeout=900 -o APT::Get::Assume-Yes=true)

# Debian packages needed: OpenFOAM itself, MPI, a compiler, flex (wmake
# rules), dpkg-dev (dpkg-source, dpkg-buildflags used by Debian's wmake rules).
NEEDED_PKGS=(openfoam libopenfoam openmpi-bin libopenmpi-dev build-essential flex bison dpkg-dev)

log() { printf '[setup_openfoam] %s\n' "$*" >&2; }
die() { printf '[setup_openfoam] ERROR: %s\n' "$*" >&2; exit 1; }

# Another apt/dpkg run (e.g. a provisioning step) holds the locks: wait for it.
wait_for_apt() {
    local waited=0
    while pgrep -x apt-get >/dev/null || pgrep -x dpkg >/dev/null || pgrep -x apt >/dev/null; do
        [ "$waited" -eq 0 ] && log "waiting for a running apt-get/dpkg to finish"
        sleep 5; waited=$((waited + 5))
        [ "$waited" -lt 1800 ] || die "apt-get/dpkg still running after 30 min"
    done
}
apt_get() { wait_for_apt; apt-get "${APT_OPTS[@]}" -q "$@" >&2; }

missing_pkgs() {
    local p
    for p in "${NEEDED_PKGS[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed' || printf '%s ' "$p"
    done
}

# ---------------------------------------------------------------------------
# 0. What is installed?  The source tree must match the binary package.
# ---------------------------------------------------------------------------
[ "$(id -u)" -eq 0 ] || [ -f "$MARKER" ] || die "run as root (needs apt)"
MISSING="$(missing_pkgs)"
if [ -n "$MISSING" ]; then
    log "installing missing Debian packages: $MISSING"
    apt_get update
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive apt_get install --no-install-recommends $MISSING
fi
SRC_PKG="$(dpkg-query -W -f='${source:Package}' openfoam)"
SRC_VER="$(dpkg-query -W -f='${source:Version}' openfoam)"
WANT_MARK="$SRC_PKG $SRC_VER"

if [ -f "$MARKER" ] && [ "$(cat "$MARKER")" = "$WANT_MARK" ] \
   && [ -f "$FOAM_TREE/src/finiteVolume/lnInclude/fvCFD.H" ]; then
    log "already set up ($WANT_MARK) in $FOAM_TREE"
    exit 0
fi
rm -f "$MARKER"

# ---------------------------------------------------------------------------
# 1. A deb-src entry derived from this machine's own (enabled, Debian) sources.
#    No host name is written in this repository: it is read from /etc/apt.
# ---------------------------------------------------------------------------
# shellcheck disable=SC1091
CODENAME="$(. /etc/os-release && printf '%s' "${VERSION_CODENAME:-}")"
[ -n "$CODENAME" ] || die "cannot read VERSION_CODENAME from /etc/os-release"

# Prints deb822 deb-src stanzas for every enabled "deb" entry whose suites are
# all Debian suites of this release (CODENAME, CODENAME-updates, -security,
# -backports, -proposed-updates) and that has no deb-src counterpart yet.
derive_deb_src() {
    local files=() f
    for f in /etc/apt/sources.list.d/*.sources; do
        [ -f "$f" ] && [ "$f" != "$DEBSRC_FILE" ] && files+=("$f")
    done
    local lists=()
    [ -f /etc/apt/sources.list ] && lists+=(/etc/apt/sources.list)
    for f in /etc/apt/sources.list.d/*.list; do
        [ -f "$f" ] && lists+=("$f")
    done
    {
        # Normalise both formats to records: TYPES<TAB>URIS<TAB>SUITES<TAB>COMPS<TAB>SIGNEDBY<TAB>ENABLED
        if [ "${#files[@]}" -gt 0 ]; then
            awk '
                function flush() {
                    if (have) printf "%s\t%s\t%s\t%s\t%s\t%s\n", v["types"], v["uris"], v["suites"], v["components"], v["signed-by"], v["enabled"]
                    delete v; have = 0; key = ""
                }
                FNR == 1 { flush() }
                /^[ \t]*#/ { next }
                /^[ \t]*$/ { flush(); next }
                /^[ \t]/ {                      # continuation line
                    if (key != "") { line = $0; sub(/^[ \t]+/, "", line); v[key] = v[key] " " line }
                    next
                }
                {
                    i = index($0, ":"); if (i == 0) next
                    key = tolower(substr($0, 1, i - 1)); val = substr($0, i + 1)
                    gsub(/^[ \t]+|[ \t]+$/, "", val); v[key] = val; have = 1
                }
                END { flush() }
            ' "${files[@]}"
        fi
        if [ "${#lists[@]}" -gt 0 ]; then
            awk '
                /^[ \t]*#/ || NF == 0 { next }
                {
                    type = $1; opts = ""; n = 2
                    if (type != "deb" && type != "deb-src") next
                    if ($2 ~ /^\[/) {                # [ key=value ... ]
                        while (n <= NF) { opts = opts " " $n; if ($n ~ /\]$/) { n++; break } n++ }
                    }
                    uri = $n; suite = $(n + 1); comps = ""
                    for (k = n + 2; k <= NF; k++) comps = comps (comps == "" ? "" : " ") $k
                    sb = ""
                    if (match(opts, /signed-by=[^] ]+/)) sb = substr(opts, RSTART + 10, RLENGTH - 10)
                    printf "%s\t%s\t%s\t%s\t%s\t%s\n", type, uri, suite, comps, sb, "yes"
                }
            ' "${lists[@]}"
        fi
    } | awk -F '\t' -v codename="$CODENAME" '
        function debian_suite(s) {
            return s ~ ("^" codename "(-updates|-security|-backports|-proposed-updates)?$")
        }
        {
            n = NF; types[NR] = $1; uris[NR] = $2; suites[NR] = $3; comps[NR] = $4; sb[NR] = $5; en[NR] = tolower($6)
            # Remember what already has deb-src, per uri+suite
            if ((" " $1 " ") ~ / deb-src / && en[NR] != "no") {
                nu = split($2, U, " "); ns = split($3, S, " ")
                for (a = 1; a <= nu; a++) for (b = 1; b <= ns; b++) hassrc[U[a] " " S[b]] = 1
            }
        }
        END {
            for (r = 1; r <= NR; r++) {
                if (en[r] == "no" || en[r] == "false") continue
                if ((" " types[r] " ") !~ / deb /) continue
                if (uris[r] == "" || suites[r] == "" || comps[r] == "") continue
                ns = split(suites[r], S, " "); ok = 1
                for (b = 1; b <= ns; b++) if (!debian_suite(S[b])) ok = 0
                if (!ok) continue
                nu = split(uris[r], U, " "); missing = 0
                for (a = 1; a <= nu; a++) for (b = 1; b <= ns; b++) if (!((U[a] " " S[b]) in hassrc)) missing = 1
                if (!missing) continue
                printf "Types: deb-src\nURIs: %s\nSuites: %s\nComponents: %s\n", uris[r], suites[r], comps[r]
                if (sb[r] != "") printf "Signed-By: %s\n", sb[r]
                printf "\n"
            }
        }
    '
}

NEED_UPDATE=0
DERIVED="$(derive_deb_src)"
if [ -n "$DERIVED" ]; then
    NEW_CONTENT="# Written by slumplab tools/setup_openfoam.sh: deb-src twins of this machine's
# own Debian apt sources (derived at run time), for 'apt-get source openfoam'.

$DERIVED"
    if [ ! -f "$DEBSRC_FILE" ] || [ "$(cat "$DEBSRC_FILE")" != "$NEW_CONTENT" ]; then
        log "writing $DEBSRC_FILE"
        printf '%s\n' "$NEW_CONTENT" > "$DEBSRC_FILE.tmp"
        mv "$DEBSRC_FILE.tmp" "$DEBSRC_FILE"
        NEED_UPDATE=1
    fi
elif [ ! -f "$DEBSRC_FILE" ]; then
    log "no Debian 'deb' source without deb-src twin found; relying on existing deb-src entries"
fi

# ---------------------------------------------------------------------------
# 2. Download and unpack Debian's source package (unless already unpacked).
# ---------------------------------------------------------------------------
have_source_pkg() {
    apt-cache showsrc --only-source "$SRC_PKG" 2>/dev/null | grep -qx "Version: $SRC_VER"
}

mkdir -p "$SRC_PARENT"
UNPACKED="$FOAM_TREE/.slumplab-unpacked"
if [ ! -f "$UNPACKED" ] || [ "$(cat "$UNPACKED")" != "$WANT_MARK" ]; then
    if [ "$NEED_UPDATE" = 1 ] || ! have_source_pkg; then
        log "apt-get update (deb-src lists)"
        apt_get update
    fi
    have_source_pkg || die "apt cannot find source package $SRC_PKG $SRC_VER (check deb-src in /etc/apt)"

    DL_DIR="$SRC_PARENT/download"
    mkdir -p "$DL_DIR"
    DSC="$DL_DIR/${SRC_PKG}_${SRC_VER#*:}.dsc"
    if [ ! -f "$DSC" ]; then
        log "apt-get source --download-only $SRC_PKG=$SRC_VER"
        # _apt cannot write into root's build folder: download unsandboxed.
        (cd "$DL_DIR" && apt_get -o APT::Sandbox::User=root \
            source --download-only "$SRC_PKG=$SRC_VER")
    fi
    [ -f "$DSC" ] || die "download failed: $DSC missing"

    log "unpacking $(basename "$DSC") (with Debian's patches)"
    # Unpack inside download/ (dpkg-source leaves an .orig link beside the
    # target), then move into place, so a half-unpacked tree is never used.
    # --no-check: apt already verified the files against the signed Sources.
    rm -rf "$FOAM_TREE" "$DL_DIR/tree.partial"
    dpkg-source --no-check -x "$DSC" "$DL_DIR/tree.partial" >&2
    printf '%s\n' "$WANT_MARK" > "$DL_DIR/tree.partial/.slumplab-unpacked"
    mv "$DL_DIR/tree.partial" "$FOAM_TREE"
fi

# ---------------------------------------------------------------------------
# 3. Prepare wmake in the tree: helper binaries + lnInclude folders.
# ---------------------------------------------------------------------------
for tool in gcc g++ make flex mpicc mpicxx; do
    command -v "$tool" >/dev/null || die "'$tool' not found (apt-get install build-essential flex libopenmpi-dev)"
done

# shellcheck source=foam_env.sh disable=SC1091
source "$REPO_ROOT/tools/foam_env.sh"

# wmkdepend (dependency scanner, pre-generated from ragel) and lemon (parser
# generator) are compiled into platforms/tools/<arch><compiler>; dirToString
# and the other helpers are shell scripts in v1912.
WMAKE_BIN="$WM_PROJECT_DIR/platforms/tools/$WM_ARCH$WM_COMPILER"
if [ ! -x "$WMAKE_BIN/wmkdepend" ] || [ ! -x "$WMAKE_BIN/lemon" ]; then
    log "building wmake helpers into $WMAKE_BIN"
    "$WM_DIR/src/Allmake" >&2
fi
[ -x "$WMAKE_BIN/wmkdepend" ] || die "wmkdepend was not built"

# lnInclude for every library of src/ (each Make/files with 'LIB ='): covers
# OpenFOAM, OSspecific/POSIX, finiteVolume, meshTools, transportModels/*,
# TurbulenceModels/*, dynamicMesh, dynamicFvMesh, sampling, fvOptions, ...
# so pimpleFoam/interFoam-like solvers (and most others) compile.
log "creating lnInclude folders under src/ (log: build/openfoam-src/lnInclude.log)"
(cd "$WM_PROJECT_DIR" && wmakeLnIncludeAll -update -j 2 src) > "$SRC_PARENT/lnInclude.log" 2>&1 \
    || die "wmakeLnIncludeAll failed, see $SRC_PARENT/lnInclude.log"

for lib in OpenFOAM OSspecific/POSIX finiteVolume meshTools fvOptions sampling \
           dynamicMesh dynamicFvMesh transportModels/incompressible \
           transportModels/twoPhaseMixture transportModels/interfaceProperties \
           transportModels/immiscibleIncompressibleTwoPhaseMixture \
           TurbulenceModels/turbulenceModels TurbulenceModels/incompressible; do
    [ -d "$LIB_SRC/$lib/lnInclude" ] || die "missing lnInclude: src/$lib"
done
[ -f "$LIB_SRC/finiteVolume/lnInclude/fvCFD.H" ] || die "fvCFD.H not found in finiteVolume/lnInclude"

# Link targets: Debian's libraries.
for lib in OpenFOAM finiteVolume meshTools fvOptions sampling dynamicFvMesh \
           incompressibleTransportModels interfaceProperties \
           immiscibleIncompressibleTwoPhaseMixture turbulenceModels \
           incompressibleTurbulenceModels; do
    [ -f "$FOAM_LIBBIN/lib$lib.so" ] || die "Debian library missing: $FOAM_LIBBIN/lib$lib.so"
done
[ -f "$FOAM_LIBBIN/$FOAM_MPI/libPstream.so" ] || log "warning: no $FOAM_LIBBIN/$FOAM_MPI/libPstream.so"

# wmake links with -L$WM_PROJECT_DIR/platforms/$WM_OPTIONS/lib: let that be
# Debian's library folder, so linking never depends on default search paths.
PLAT_LIB="$WM_PROJECT_DIR/platforms/$WM_OPTIONS/lib"
mkdir -p "$(dirname "$PLAT_LIB")"
ln -sfn "$FOAM_LIBBIN" "$PLAT_LIB"

mkdir -p "$FOAM_USER_APPBIN" "$FOAM_USER_LIBBIN"

# ---------------------------------------------------------------------------
# 4. Marker (last): reruns are instant.
# ---------------------------------------------------------------------------
printf '%s\n' "$WANT_MARK" > "$MARKER"
log "done: headers in $LIB_SRC, Debian libraries in $FOAM_LIBBIN"
