# shellcheck shell=bash
# slumplab OpenFOAM environment.  Use:   source tools/foam_env.sh
#
# Debian's package `openfoam` (v1912) ships binaries (/usr/bin), libraries
# (/usr/lib) and etc/ (/usr/share/openfoam/etc), but no headers and no wmake.
# tools/setup_openfoam.sh unpacks Debian's own source package (same version)
# into build/openfoam-src/OpenFOAM-v1912 and prepares wmake there.  This file
#   1. sources Debian's etc/bashrc (base settings: Gcc, DP, Int32, Opt,
#      SYSTEMOPENMPI; its second half fails quietly, see below),
#   2. points wmake (WM_PROJECT_DIR, WM_DIR, LIB_SRC, ...) at the source tree,
#   3. keeps linking/running on Debian's installed binaries and libraries
#      (FOAM_APPBIN, FOAM_LIBBIN, FOAM_MPI as Debian lays them out),
#   4. puts our own solvers/libraries in the repo's ignored build/foam/.
# Safe to source from shells with `set -euo pipefail`; sourcing twice is fine.
# Returns 1 (without exiting the shell) when the source tree is missing.

_slump_env_main() {
    local here repo tree debian_etc libfile libdir mpilibdir d
    here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)"
    repo="$(dirname "$here")"
    tree="$repo/build/openfoam-src/OpenFOAM-v1912"
    debian_etc=/usr/share/openfoam/etc

    if [ ! -f "$debian_etc/bashrc" ]; then
        echo "foam_env.sh: Debian's OpenFOAM is not installed ($debian_etc/bashrc missing); run 'make setup'" >&2
        return 1
    fi
    if [ ! -d "$tree/wmake" ] || [ ! -d "$tree/src/OpenFOAM" ]; then
        echo "foam_env.sh: OpenFOAM source tree missing ($tree); run 'make setup'" >&2
        return 1
    fi

    # -- 1. Debian's bashrc.  It looks for $WM_PROJECT_DIR/bin/foamEtcFile and
    # bin/foamCleanPath, which Debian does not ship: every such call prints
    # "No such file or directory" and does nothing (PATH stays untouched).  So
    # only its first half (the WM_* base configuration) takes effect; its noise
    # is dropped.  It must be sourced at this level (it reads BASH_SOURCE).
    # shellcheck disable=SC1090,SC1091
    . "$debian_etc/bashrc" 2>/dev/null || true

    # Base settings, in case Debian's bashrc did not provide them.
    export WM_PROJECT=OpenFOAM
    export WM_PROJECT_VERSION="${WM_PROJECT_VERSION:-v1912}"
    export WM_COMPILER_TYPE="${WM_COMPILER_TYPE:-system}"
    export WM_COMPILER="${WM_COMPILER:-Gcc}"
    export WM_PRECISION_OPTION="${WM_PRECISION_OPTION:-DP}"
    export WM_LABEL_SIZE="${WM_LABEL_SIZE:-32}"
    export WM_COMPILE_OPTION="${WM_COMPILE_OPTION:-Opt}"
    export WM_MPLIB="${WM_MPLIB:-SYSTEMOPENMPI}"
    export WM_OSTYPE=POSIX
    export FOAM_API=1912

    # -- 2. wmake: rules, scripts, headers from the unpacked source tree.
    case "$(uname -m)" in
        x86_64)  WM_ARCH=linux64;     export WM_COMPILER_LIB_ARCH=64 ;;
        aarch64) WM_ARCH=linuxARM64;  export WM_COMPILER_LIB_ARCH=64 ;;
        ppc64le) WM_ARCH=linuxPPC64le; export WM_COMPILER_LIB_ARCH=64 ;;
        i?86)    WM_ARCH=linux ;;
        *)       WM_ARCH=linux64 ;;
    esac
    export WM_ARCH
    export WM_PROJECT_DIR="$tree"                 # wmake: LIB_SRC, WMAKE_BIN derive from it
    export WM_DIR="$tree/wmake"                   # wmake rules and scripts
    export WM_THIRD_PARTY_DIR="$tree/ThirdParty"  # none; a dummy like Debian's
    export WM_LABEL_OPTION="Int$WM_LABEL_SIZE"
    export WM_OPTIONS="$WM_ARCH$WM_COMPILER$WM_PRECISION_OPTION$WM_LABEL_OPTION$WM_COMPILE_OPTION"
    export WM_CC=gcc WM_CXX=g++
    export WM_CFLAGS="-fPIC" WM_CXXFLAGS="-fPIC -std=c++11" WM_LDFLAGS=""
    export FOAM_SRC="$tree/src"
    export LIB_SRC="$FOAM_SRC"
    export FOAM_APP="$tree/applications"
    export FOAM_SOLVERS="$FOAM_APP/solvers"
    export FOAM_UTILITIES="$FOAM_APP/utilities"
    export FOAM_ETC="$tree/etc"                   # same files as Debian's etc (diffed), plus bin/ tools

    # -- 3. Debian's installed libraries and binaries.
    libdir=""
    libfile="$(dpkg-query -L libopenfoam 2>/dev/null | grep -m1 '/libOpenFOAM\.so$' || true)"
    [ -n "$libfile" ] && libdir="$(dirname "$libfile")"
    [ -n "$libdir" ] || libdir=/usr/lib
    export FOAM_LIBBIN="$libdir"                  # libOpenFOAM.so, libfiniteVolume.so, ...
    export FOAM_EXT_LIBBIN="$libdir"
    export FOAM_APPBIN=/usr/bin                   # blockMesh, decomposePar, interFoam, ...
    export FOAM_MPI=openmpi-system                # $FOAM_LIBBIN/openmpi-system/libPstream.so
    mpilibdir="$(mpicc --showme:libdirs 2>/dev/null | awk '{print $1}' || true)"
    if [ -n "$mpilibdir" ]; then
        export MPI_ARCH_PATH="${mpilibdir%/lib}"
    fi
    if [ -d /usr/share/doc/openfoam-examples/examples ]; then
        export FOAM_TUTORIALS=/usr/share/doc/openfoam-examples/examples
    else
        export FOAM_TUTORIALS="$tree/tutorials"
    fi

    # -- 4. Our own applications and libraries stay inside the repo.
    export WM_PROJECT_USER_DIR="$repo/build/foam"
    export FOAM_USER_APPBIN="$repo/build/foam/bin"
    export FOAM_USER_LIBBIN="$repo/build/foam/lib"
    export FOAM_RUN="$repo/build/foam/run"
    unset FOAM_SITE_APPBIN FOAM_SITE_LIBBIN

    # PATH: ours first, then wmake; the tree's bin/ (foamEtcFile, RunFunctions,
    # ...: scripts Debian lacks) last, so Debian's /usr/bin always wins.
    for d in "$WM_DIR" "$FOAM_USER_APPBIN"; do
        case ":$PATH:" in *":$d:"*) ;; *) PATH="$d:$PATH" ;; esac
    done
    case ":$PATH:" in *":$tree/bin:"*) ;; *) PATH="$PATH:$tree/bin" ;; esac
    export PATH
    # Debian's libraries live in the default linker path; only ours are added.
    # (Never add $FOAM_LIBBIN/dummy: its libPstream.so has no MPI.)
    case ":${LD_LIBRARY_PATH:-}:" in
        *":$FOAM_USER_LIBBIN:"*) ;;
        *) LD_LIBRARY_PATH="$FOAM_USER_LIBBIN${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ;;
    esac
    export LD_LIBRARY_PATH
    export SLUMPLAB_FOAM_TREE="$tree"
    return 0
}

# Debian's bashrc (and its helpers) use unset variables and commands that
# fail: drop -e/-u while sourcing and restore the caller's options afterwards.
# (Read $- directly: "$(set +o)" would report errexit off, as bash clears -e
# inside command substitutions.)
_slump_env_flags="$-"
set +eu
_slump_env_main
_slump_env_rc=$?
case "$_slump_env_flags" in *e*) set -e ;; esac
case "$_slump_env_flags" in *u*) set -u ;; esac
unset _slump_env_flags
unset -f _slump_env_main
if [ "$_slump_env_rc" -ne 0 ]; then
    unset _slump_env_rc
    return 1 2>/dev/null || exit 1
fi
unset _slump_env_rc
