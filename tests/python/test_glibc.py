"""The FMUs' linux64 binaries as scripts/build-fmu links them (cargo zigbuild against glibc
2.17): no dynamic symbol needs a glibc version above 2.17 (objdump -T), so they load on any
x86_64 Linux with glibc 2.17 or later, not only on the Debian 12 (glibc 2.36) they are built
on; and they load and run on Debian 11's glibc 2.31 (its libc6 from the Debian archive, run
through its own loader) exactly as on the host's. A binary linked by the host's linker
(scripts/demo's build) needs 2.34 and fails here."""

from __future__ import annotations

import hashlib
import lzma
import re
import shutil
import subprocess
import sys
import urllib.request
import zipfile
from pathlib import Path

import numpy as np
import pytest

from ringtire_fmu import FMU_PATH

FMUS = {"RingTire": FMU_PATH, "QuarterCar": FMU_PATH.with_name("QuarterCar.fmu")}
OLDEST = (2, 17)


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_linux64_binary_needs_no_glibc_above_2_17(name, tmp_path):
    objdump = shutil.which("objdump")
    assert objdump, "objdump (binutils) is needed to read the binary's symbol versions"
    with zipfile.ZipFile(FMUS[name]) as z:
        so = tmp_path / f"{name}.so"
        so.write_bytes(z.read(f"binaries/linux64/{name}.so"))
    table = subprocess.run([objdump, "-T", str(so)], check=True, capture_output=True, text=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"\bGLIBC_(\d+\.\d+(?:\.\d+)?)\b", table)}
    assert versions, f"no GLIBC symbol versions in {name}.so: not a glibc-linked binary?\n{table[:2000]}"
    newest = max(versions)
    assert newest <= OLDEST, (
        f"{name}.so needs GLIBC_{'.'.join(map(str, newest))} (> 2.17): build the FMUs with scripts/build-fmu "
        f"(cargo zigbuild), not the host's linker"
    )
    # It imports from the C library and the loader only (no libgcc_s, no libstdc++).
    needed = set(re.findall(r"NEEDED\s+(\S+)", subprocess.run([objdump, "-p", str(so)], check=True,
                                                               capture_output=True, text=True).stdout))
    assert needed <= {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1", "ld-linux-x86-64.so.2"}, needed


# Debian 11 (bullseye, glibc 2.31): its C library from the Debian archive, checked against the
# archive's signed release file (the keyring apt uses).
DEBIAN = "http://deb.debian.org/debian"
KEYRING = Path("/usr/share/keyrings/debian-archive-keyring.gpg")


def fetch(url: str) -> bytes:
    with urllib.request.urlopen(url, timeout=120) as r:
        return r.read()


def checked(data: bytes, sha256: str, what: str) -> bytes:
    assert hashlib.sha256(data).hexdigest() == sha256, f"{what}: SHA256 mismatch"
    return data


@pytest.fixture(scope="module")
def bullseye(tmp_path_factory):
    """Debian 11's libc6 unpacked into a folder: (its dynamic loader, its library folder)."""
    root = tmp_path_factory.mktemp("bullseye")
    for tool in ("gpgv", "dpkg-deb"):
        assert shutil.which(tool), f"{tool} is needed (Debian: packages gpgv, dpkg)"
    signed = root / "InRelease"
    signed.write_bytes(fetch(f"{DEBIAN}/dists/bullseye/InRelease"))
    release = subprocess.run(
        ["gpgv", "--keyring", str(KEYRING), "--output", "-", str(signed)], check=True, capture_output=True
    ).stdout.decode()
    sums = release.split("SHA256:")[1]
    entry = re.search(r"^ ([0-9a-f]{64})\s+\d+ main/binary-amd64/Packages.xz$", sums, re.M)
    assert entry, "bullseye's Release lists no main/binary-amd64/Packages.xz"
    packages = lzma.decompress(
        checked(fetch(f"{DEBIAN}/dists/bullseye/main/binary-amd64/Packages.xz"), entry.group(1), "Packages.xz")
    ).decode()
    stanza = next(s for s in packages.split("\n\n") if s.startswith("Package: libc6\n"))
    fields = dict(line.split(": ", 1) for line in stanza.splitlines() if ": " in line)
    deb = root / "libc6.deb"
    deb.write_bytes(checked(fetch(f"{DEBIAN}/{fields['Filename']}"), fields["SHA256"], fields["Filename"]))
    subprocess.run(["dpkg-deb", "-x", str(deb), str(root / "fs")], check=True)
    libdir = root / "fs" / "lib" / "x86_64-linux-gnu"
    loader = libdir / "ld-linux-x86-64.so.2"
    assert loader.exists(), sorted(p.name for p in libdir.iterdir())
    return loader, libdir


@pytest.fixture(scope="module")
def run_fmu(tmp_path_factory):
    """tests/python/c/run_fmu.c compiled by zig for glibc 2.17 (it runs on either C library)."""
    exe = tmp_path_factory.mktemp("run_fmu") / "run_fmu"
    source = Path(__file__).parent / "c" / "run_fmu.c"
    subprocess.run(
        [sys.executable, "-m", "ziglang", "cc", "-target", "x86_64-linux-gnu.2.17", "-O1", "-std=c11",
         "-Wall", "-Werror", "-o", str(exe), str(source), "-ldl", "-lm"],
        check=True,
    )
    return exe


def unpacked(name: str, tmp_path: Path) -> Path:
    so = tmp_path / f"{name}.so"
    with zipfile.ZipFile(FMUS[name]) as z:
        so.write_bytes(z.read(f"binaries/linux64/{name}.so"))
    return so


def guid(name: str) -> str:
    with zipfile.ZipFile(FMUS[name]) as z:
        return re.search(r'guid="([^"]+)"', z.read("modelDescription.xml").decode()).group(1)


def run(cmd: list[str]) -> list[str]:
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_binaries_load_on_debian_11s_glibc(name, bullseye, run_fmu, tmp_path):
    """dlopen under Debian 11's loader and C library (2.31; a host-linked binary fails here with
    "version `GLIBC_2.34' not found")."""
    loader, libdir = bullseye
    lines = run([str(loader), "--library-path", str(libdir), str(run_fmu), str(unpacked(name, tmp_path)), "load"])
    assert lines == ["glibc 2.31", "fmi2GetVersion 2.0"], lines


@pytest.mark.parametrize("name, mode", [("RingTire", "default"), ("RingTire", "forced"), ("QuarterCar", "quarter-car")])
def test_the_fmus_on_debian_11s_glibc_run_as_on_the_host(name, mode, bullseye, run_fmu, tmp_path):
    """0.2 s at h = 1e-4 s with the default parameters: RingTire unforced (hubFz = the load) and
    under a 150 Hz base force, QuarterCar under a 10 Hz hub force; the same outputs on Debian
    11's glibc as on the host's, to 1e-12 of their peaks."""
    loader, libdir = bullseye
    so, gid = str(unpacked(name, tmp_path)), guid(name)
    host = run([str(run_fmu), so, gid, mode])
    old = run([str(loader), "--library-path", str(libdir), str(run_fmu), so, gid, mode])
    assert old[0] == "glibc 2.31" and host[0] != old[0], (host[0], old[0])
    a = np.array([[float(x) for x in line.split()] for line in host[1:]])
    b = np.array([[float(x) for x in line.split()] for line in old[1:]])
    assert a.shape == b.shape == (2001, 3)
    for j in (1, 2):
        scale = np.max(np.abs(a[:, j]))  # (0 for an output that stays 0: then equal exactly)
        assert np.max(np.abs(a[:, j] - b[:, j])) <= 1e-12 * scale, (name, mode, j)
    if mode == "default":
        load = a[0, 2]
        assert load > 1000.0 and np.max(np.abs(a[:, 2] - load)) <= 1e-10 * load
    elif mode == "forced":
        assert np.ptp(a[:, 2]) > 10.0  # the 100 N base force reaches the hub
    else:
        assert np.ptp(a[:, 1]) > 1e-4  # the hub moves under the 500 N swing
