"""The FMUs' linux64 binaries as scripts/build-fmu links them (cargo zigbuild against glibc
2.17): no dynamic symbol needs a glibc version above 2.17 (objdump -T), so they load on any
x86_64 Linux with glibc 2.17 or later, not only on the Debian 12 (glibc 2.36) they are built
on; and they load and run inside a Debian 11 root (glibc 2.31: `debootstrap --variant=minbase
bullseye`, its Release file checked against the Debian archive keyring, run with `chroot`)
exactly as on the host. A binary linked by the host's linker (scripts/demo's build) needs 2.34
and fails there. Building the root and chroot need root (or password-less sudo); without them
the tests fail, saying so (scripts/setup-env.sh's need_debootstrap installs debootstrap)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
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


# Debian 11 (bullseye, glibc 2.31): a minimal root from the Debian archive, its Release file's
# signature checked by debootstrap against the keyring apt uses.
DEBIAN = "http://deb.debian.org/debian"
KEYRING = Path("/usr/share/keyrings/debian-archive-keyring.gpg")
SBIN_PATH = os.pathsep.join([os.environ.get("PATH", ""), "/usr/local/sbin", "/usr/sbin", "/sbin"])
DEBOOTSTRAP_TIMEOUT = 900  # s (29 s here on 2026-12-22)


def program(name: str, package: str) -> str:
    found = shutil.which(name, path=SBIN_PATH)
    if not found:
        pytest.fail(f"{name} is needed (Debian: package {package}; scripts/setup-env.sh's need_debootstrap "
                    f"installs debootstrap)", pytrace=False)
    return found


def root_prefix() -> list[str]:
    """[] as root, else password-less sudo; debootstrap, chroot and umount need root."""
    if os.geteuid() == 0:
        return []
    sudo = shutil.which("sudo", path=SBIN_PATH)
    if sudo and subprocess.run([sudo, "-n", "true"], capture_output=True).returncode == 0:
        return [sudo, "-n"]
    pytest.fail("building the Debian 11 root (debootstrap) and running in it (chroot) need root: run the "
                "tests as root or with password-less sudo", pytrace=False)


def unescape(field: str) -> str:
    """A /proc/mounts field (space, tab, newline and backslash as octal escapes)."""
    return re.sub(r"\\([0-7]{3})", lambda m: chr(int(m.group(1), 8)), field)


def mounts_under(root: Path) -> list[str]:
    """Mount points at or below root, deepest first."""
    top = str(root)
    with open("/proc/mounts") as f:
        points = [unescape(line.split()[1]) for line in f if line.strip()]
    return sorted({p for p in points if p == top or p.startswith(top + "/")}, key=len, reverse=True)


def release(root: Path, sudo: list[str]) -> None:
    """Unmounts whatever is still mounted under root (debootstrap mounts /proc, /sys and may bind
    /dev in the target, and unmounts them itself unless it is killed), then removes the root;
    fails, leaving the root, if a mount stays."""
    umount = program("umount", "mount")
    for _ in range(3):
        left = mounts_under(root)
        if not left:
            break
        for point in left:
            if subprocess.run([*sudo, umount, point], capture_output=True).returncode != 0:
                subprocess.run([*sudo, umount, "-l", point], capture_output=True)  # busy: detach it
    left = mounts_under(root)
    assert not left, f"still mounted under the Debian 11 root (not removed): {left}"
    if root.exists():
        subprocess.run([*sudo, "rm", "-rf", "--one-file-system", str(root)], check=True)


@pytest.fixture(scope="module")
def bullseye(tmp_path_factory, run_fmu):
    """A Debian 11 minbase root (debootstrap) holding the driver as /run_fmu; unmounted and
    removed afterwards, whatever happens."""
    sudo = root_prefix()
    debootstrap = program("debootstrap", "debootstrap")
    assert KEYRING.is_file(), f"{KEYRING} is needed (Debian: package debian-archive-keyring)"
    base = tmp_path_factory.mktemp("bullseye").resolve()
    root, log = base / "root", base / "debootstrap.log"
    try:
        start = time.monotonic()
        with open(log, "w") as out:
            proc = subprocess.Popen(
                [*sudo, debootstrap, "--variant=minbase", "--keyring", str(KEYRING), "bullseye", str(root), DEBIAN],
                stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            )
            try:
                rc = proc.wait(timeout=DEBOOTSTRAP_TIMEOUT)
            except BaseException:  # the timeout, or ^C: let debootstrap unmount (its exit trap) first
                proc.terminate()
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
                raise
        tail = "".join(log.read_text(errors="replace").splitlines(keepends=True)[-30:])
        assert rc == 0, f"debootstrap failed (exit {rc}); the end of {log}:\n{tail}"
        assert re.search(r"^I: Valid Release signature", log.read_text(), re.M), tail
        print(f"debootstrap --variant=minbase bullseye: {time.monotonic() - start:.0f} s")
        subprocess.run([*sudo, "cp", str(run_fmu), str(root / "run_fmu")], check=True)
        yield root, sudo
    finally:
        release(root, sudo)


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


def chrooted(bullseye, so: Path, *args: str) -> subprocess.CompletedProcess:
    """The driver run inside the Debian 11 root on its own loader and C library (chroot; a clean
    environment, so no LD_* variable of the host's leaks in), with `so` copied in as /NAME.so."""
    root, sudo = bullseye
    subprocess.run([*sudo, "cp", str(so), str(root / so.name)], check=True)
    chroot = program("chroot", "coreutils")
    return subprocess.run([*sudo, chroot, str(root), "/usr/bin/env", "-i", "PATH=/usr/bin:/bin", "/run_fmu",
                           f"/{so.name}", *args], capture_output=True, text=True)


def in_bullseye(bullseye, so: Path, *args: str) -> list[str]:
    """The lines the driver prints inside the root (it must succeed)."""
    done = chrooted(bullseye, so, *args)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_binaries_load_on_debian_11s_glibc(name, bullseye, tmp_path):
    """dlopen inside the Debian 11 root, on its loader and C library (2.31; a host-linked binary
    fails here with "version `GLIBC_2.34' not found")."""
    lines = in_bullseye(bullseye, unpacked(name, tmp_path), "load")
    assert lines == ["glibc 2.31", "fmi2GetVersion 2.0"], lines


def test_the_root_refuses_a_library_linked_against_the_hosts_glibc(bullseye, run_fmu, tmp_path):
    """The control: a library the host's gcc links (pthread_key_create, in libc since 2.34)
    loads on the host but not inside the root, so the root's C library is the old one."""
    source = tmp_path / "host_linked.c"
    source.write_text(
        "#include <pthread.h>\n"
        "const char *fmi2GetVersion(void) { static pthread_key_t key; pthread_key_create(&key, 0); return \"2.0\"; }\n"
    )
    so = tmp_path / "host_linked.so"
    subprocess.run([shutil.which("cc") or "cc", "-shared", "-fPIC", "-pthread", "-o", str(so), str(source)], check=True)
    table = subprocess.run(["objdump", "-T", str(so)], check=True, capture_output=True, text=True).stdout
    assert "GLIBC_2.34" in table, table
    host = subprocess.run([str(run_fmu), str(so), "load"], capture_output=True, text=True)
    assert host.returncode == 0 and host.stdout.splitlines()[1:] == ["fmi2GetVersion 2.0"], host
    done = chrooted(bullseye, so, "load")
    assert done.returncode != 0 and "GLIBC_2.34' not found" in done.stderr, (done.returncode, done.stderr)


@pytest.mark.parametrize("name, mode", [("RingTire", "default"), ("RingTire", "forced"), ("QuarterCar", "quarter-car")])
def test_the_fmus_on_debian_11s_glibc_run_as_on_the_host(name, mode, bullseye, run_fmu, tmp_path):
    """0.2 s at h = 1e-4 s with the default parameters: RingTire unforced (hubFz = the load) and
    under a 150 Hz base force, QuarterCar under a 10 Hz hub force; the same outputs inside the
    Debian 11 root (glibc 2.31) as on the host's glibc, to 1e-12 of their peaks."""
    so, gid = unpacked(name, tmp_path), guid(name)
    host = run([str(run_fmu), str(so), gid, mode])
    old = in_bullseye(bullseye, so, gid, mode)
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
