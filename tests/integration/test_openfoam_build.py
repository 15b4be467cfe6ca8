"""Our own OpenFOAM code builds against Debian's OpenFOAM v1912 and runs.

tools/setup_openfoam.sh (``make setup``) unpacks Debian's source package for
the headers and wmake; tools/build_foam_smoke.sh compiles tools/foam_smoke
with wmake, linked to Debian's installed libraries.  The physical check: the
finite-volume cell volumes of a meshed 1 x 1 x 0.1 box add up to the box
volume, in a serial run and in a 2-process MPI run (gSum over processors).
"""

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "tests" / "data" / "foam_smoke_case"
MARKER = REPO / "build" / "openfoam-src" / ".slumplab-setup-done"
FOAM_ENV = REPO / "tools" / "foam_env.sh"
BUILD = REPO / "tools" / "build_foam_smoke.sh"
EXE = REPO / "build" / "foam" / "bin" / "slumpFoamSmoke"

BOX_VOLUME = 1.0 * 1.0 * 0.1
N_CELLS = 4 * 4 * 1


def _env():
    env = dict(os.environ)
    # mpirun refuses to run as root without both of these.
    env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    return env


def _foam(cmd, cwd, log_name, timeout=300):
    """Run a shell command in the OpenFOAM environment of tools/foam_env.sh."""
    script = f'source "{FOAM_ENV}" && {cmd}'
    proc = subprocess.run(
        ["bash", "-c", script],
        cwd=cwd,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=timeout,
    )
    (Path(cwd) / log_name).write_text(proc.stdout)
    assert proc.returncode == 0, (
        f"`{cmd}` failed (exit {proc.returncode}) in {cwd}:\n{proc.stdout[-4000:]}"
    )
    return proc.stdout


def _smoke_values(output):
    values = dict(re.findall(r"^slumpSmoke (\w+) (\S+)\s*$", output, re.M))
    for key in ("nProcs", "parRun", "mpiInitialised", "nCells", "totalVolume"):
        assert key in values, f"no 'slumpSmoke {key}' line in output:\n{output[-3000:]}"
    return values


@pytest.fixture(scope="module")
def smoke_exe():
    if not MARKER.is_file():
        pytest.fail(
            f"OpenFOAM build setup has not been done ({MARKER.relative_to(REPO)} "
            "missing): run `make setup` (tools/setup_openfoam.sh) first",
            pytrace=False,
        )
    for tool in ("blockMesh", "decomposePar", "mpirun"):
        if shutil.which(tool) is None:
            pytest.fail(f"`{tool}` not on PATH: run `make setup`", pytrace=False)
    proc = subprocess.run(
        ["bash", str(BUILD)],
        cwd=REPO,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=1200,
    )
    assert proc.returncode == 0, f"build_foam_smoke.sh failed:\n{proc.stdout[-6000:]}"
    assert EXE.is_file() and os.access(EXE, os.X_OK), f"{EXE} was not built"
    return EXE


@pytest.fixture
def case(tmp_path):
    dst = tmp_path / "case"
    shutil.copytree(CASE, dst)
    _foam("blockMesh", dst, "log.blockMesh")
    return dst


def test_links_to_debian_libraries(smoke_exe):
    out = subprocess.run(
        ["ldd", str(smoke_exe)], stdout=subprocess.PIPE, text=True, check=True
    ).stdout
    libs = dict(re.findall(r"^\s*(lib\S+\.so[.\d]*) => (\S+)", out, re.M))
    for lib in ("libOpenFOAM.so", "libfiniteVolume.so", "libPstream.so"):
        assert lib in libs, f"{lib} not linked:\n{out}"
        resolved = os.path.realpath(libs[lib])
        owner = subprocess.run(
            ["dpkg-query", "-S", resolved], stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True,
        )
        # dpkg knows /usr/lib/x; ldd may report /lib/x (merged /usr).
        if owner.returncode != 0 and resolved.startswith("/lib/"):
            owner = subprocess.run(
                ["dpkg-query", "-S", "/usr" + resolved], stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT, text=True,
            )
        assert owner.returncode == 0 and owner.stdout.startswith("libopenfoam"), (
            f"{lib} resolves to {resolved}, not Debian's libopenfoam: {owner.stdout}"
        )


def test_serial_total_cell_volume(smoke_exe, case):
    out = _foam(f'"{smoke_exe}"', case, "log.slumpFoamSmoke")
    v = _smoke_values(out)
    assert int(v["nProcs"]) == 1
    assert int(v["parRun"]) == 0
    # A serial OpenFOAM run does not initialise MPI.
    assert int(v["mpiInitialised"]) == 0
    assert int(v["nCells"]) == N_CELLS
    assert float(v["totalVolume"]) == pytest.approx(BOX_VOLUME, rel=1e-12, abs=0)


def test_parallel_total_cell_volume(smoke_exe, case):
    _foam("decomposePar -force", case, "log.decomposePar")
    for proc_dir in ("processor0", "processor1"):
        assert (case / proc_dir / "constant" / "polyMesh").is_dir()
    out = _foam(
        f'mpirun --oversubscribe -np 2 "{smoke_exe}" -parallel',
        case,
        "log.slumpFoamSmoke.parallel",
    )
    v = _smoke_values(out)
    assert int(v["nProcs"]) == 2
    assert int(v["parRun"]) == 1
    assert int(v["mpiInitialised"]) == 1
    assert int(v["nCells"]) == N_CELLS
    # Each processor holds part of the box; gSum adds them up.
    local = [float(x) for x in re.findall(r"^\[\d\] slumpSmoke localCells \d+ localVolume (\S+)", out, re.M)]
    assert len(local) == 2 and all(0 < x < BOX_VOLUME for x in local), out[-3000:]
    assert float(v["totalVolume"]) == pytest.approx(BOX_VOLUME, rel=1e-12, abs=0)
