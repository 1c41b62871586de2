"""The FMUs' win64 binaries (`scripts/build-fmu --platforms linux64,win64`: Debian's rustc-web
building the standard library for x86_64-pc-windows-gnu, linked by mingw) run under Wine as a
Windows simulator runs them: tests/python/c/run_fmu.c, compiled by mingw, loads the DLL from the
FMU (LoadLibrary, GetProcAddress, the FMI 2.0 calling sequence), and its outputs equal those of
the same program with the linux64 binary. Wine 8.0 lacks bcryptprimitives.dll's ProcessPrng,
which the Rust standard library imports: a stand-in (c/process_prng.c) is built into the test's
temporary folder only, and the FMU archive must not contain it."""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from ringtire_fmu import FMU_PATH

FMUS = {"RingTire": FMU_PATH, "QuarterCar": FMU_PATH.with_name("QuarterCar.fmu")}
C = Path(__file__).parent / "c"
MINGW = "x86_64-w64-mingw32-gcc"
MINGW_OBJDUMP = "x86_64-w64-mingw32-objdump"
WINE = shutil.which("wine64") or "/usr/lib/wine/wine64"

# The FMI 2.0 functions a Co-Simulation FMU exports (the standard's fmi2Functions.h: the common
# ones and those of Co-Simulation).
FMI2_FUNCTIONS = """
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus
fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus
""".split()

# Windows' own DLLs (and API sets) the DLLs may import: nothing of mingw's runtime (libgcc,
# libwinpthread) to ship.
SYSTEM_DLLS = {
    "kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll", "advapi32.dll",
    "bcrypt.dll", "bcryptprimitives.dll", "ucrtbase.dll",
}


def system_dll(name: str) -> bool:
    return name.lower() in SYSTEM_DLLS or name.lower().startswith("api-ms-win-")


def member(name: str, path: str) -> bytes:
    with zipfile.ZipFile(FMUS[name]) as z:
        return z.read(path)


def guid(name: str) -> str:
    return re.search(r'guid="([^"]+)"', member(name, "modelDescription.xml").decode()).group(1)


@pytest.fixture(scope="module")
def wine_dir(tmp_path_factory):
    """A folder with the win64 DLLs, the test program and the ProcessPrng stand-in, and a Wine
    prefix of its own."""
    for tool in (MINGW, MINGW_OBJDUMP, WINE):
        assert shutil.which(tool), f"{tool} is needed (Debian: gcc-mingw-w64-x86-64, wine64; scripts/build-fmu installs them)"
    d = tmp_path_factory.mktemp("win64")
    for name in FMUS:
        (d / f"{name}.dll").write_bytes(member(name, f"binaries/win64/{name}.dll"))
    flags = ["-O1", "-std=c11", "-Wall", "-Werror"]
    subprocess.run([MINGW, *flags, "-o", str(d / "run_fmu.exe"), str(C / "run_fmu.c")], check=True)
    subprocess.run(
        [MINGW, "-shared", *flags, "-o", str(d / "bcryptprimitives.dll"), str(C / "process_prng.c"), "-lbcrypt"],
        check=True,
    )
    return d


@pytest.fixture(scope="module")
def linux_run_fmu(tmp_path_factory):
    """The same program for the host, to run the linux64 binaries."""
    exe = tmp_path_factory.mktemp("run_fmu_linux") / "run_fmu"
    subprocess.run([os.environ.get("CC", "cc"), "-O1", "-std=c11", "-Wall", "-Werror", "-o", str(exe),
                    str(C / "run_fmu.c"), "-ldl", "-lm"], check=True)
    return exe


def wine(d: Path, *args: str) -> list[str]:
    env = dict(os.environ, WINEPREFIX=str(d / "prefix"), WINEDEBUG="-all")
    done = subprocess.run([WINE, "run_fmu.exe", *args], cwd=d, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return [line.rstrip("\r") for line in done.stdout.splitlines()]


def linux(exe: Path, tmp_path: Path, name: str, *args: str) -> list[str]:
    so = tmp_path / f"{name}.so"
    so.write_bytes(member(name, f"binaries/linux64/{name}.so"))
    done = subprocess.run([str(exe), str(so), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def table(lines: list[str]) -> np.ndarray:
    return np.array([[float(x) for x in line.split()] for line in lines[1:]])


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_archive_holds_the_dll_and_no_stand_in(name):
    with zipfile.ZipFile(FMUS[name]) as z:
        names = z.namelist()
    assert f"binaries/win64/{name}.dll" in names and f"binaries/linux64/{name}.so" in names
    assert not [n for n in names if "bcryptprimitives" in n.lower()], names


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_dll_exports_every_fmi2_function_and_imports_system_dlls_only(name, wine_dir):
    dump = subprocess.run([MINGW_OBJDUMP, "-p", str(wine_dir / f"{name}.dll")], check=True, capture_output=True,
                          text=True).stdout
    exports = dump.split("[Ordinal/Name Pointer] Table")[1] if "[Ordinal/Name Pointer] Table" in dump else ""
    exported = set(re.findall(r"\b(fmi2\w+)\b", exports))
    assert set(FMI2_FUNCTIONS) <= exported, sorted(set(FMI2_FUNCTIONS) - exported)
    imports = re.findall(r"DLL Name: (\S+)", dump)
    assert imports and all(system_dll(d) for d in imports), imports


def pe_timestamps(dll: bytes) -> dict[str, int]:
    """The link-time fields of a PE image: the COFF header's TimeDateStamp, the export
    directory's, and whether a debug directory (which carries more) is present."""
    pe = struct.unpack_from("<I", dll, 0x3C)[0]
    assert dll[pe:pe + 4] == b"PE\0\0", "not a PE image"
    coff = pe + 4
    sections, stamp, optional_size = struct.unpack_from("<HIxxxxxxxxH", dll, coff + 2)
    opt = coff + 20
    assert struct.unpack_from("<H", dll, opt)[0] == 0x20B, "not PE32+"
    directories = [struct.unpack_from("<II", dll, opt + 112 + 8 * k) for k in range(16)]

    def offset(rva: int) -> int:
        for k in range(sections):
            size, va, _, raw = struct.unpack_from("<IIII", dll, opt + optional_size + 40 * k + 8)
            if va <= rva < va + size:
                return raw + rva - va
        raise AssertionError(f"RVA {rva:#x} in no section")

    export_rva = directories[0][0]
    assert export_rva, "no export directory"
    return {
        "COFF header": stamp,
        "export directory": struct.unpack_from("<I", dll, offset(export_rva) + 4)[0],
        "debug directory present": int(directories[6][0] != 0),
    }


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_dll_carries_no_link_time(name):
    """The same sources give the same DLL (and .fmu) bytes: GNU ld writes the link time into the
    PE header and the export directory unless linked with --no-insert-timestamp."""
    stamps = pe_timestamps(member(name, f"binaries/win64/{name}.dll"))
    assert stamps == {"COFF header": 0, "export directory": 0, "debug directory present": 0}, stamps


@pytest.mark.parametrize("name", sorted(FMUS))
def test_the_dll_names_no_build_folder(name, tmp_path):
    """Nor the builder's folders: rustc's import stubs for the system DLLs the standard library
    loads (raw-dylib, made by dlltool) are named after the file dlltool writes; without
    fmu-build's dlltool-stable-names wrapper, after its path in a randomly named temporary
    folder (..._deps_rustcXXXXXX_bcryptprimitives_dll_imports_lib_iname), which changed the
    symbol names, the order of the import tables and so the DLL in every build."""
    dll = tmp_path / f"{name}.dll"
    dll.write_bytes(member(name, f"binaries/win64/{name}.dll"))
    nm = shutil.which("x86_64-w64-mingw32-nm")
    assert nm, "x86_64-w64-mingw32-nm (binutils-mingw-w64-x86-64) is needed"
    symbols = subprocess.run([nm, str(dll)], check=True, capture_output=True, text=True).stdout
    stubs = {line.split()[-1] for line in symbols.splitlines() if line.endswith("_imports_lib_iname")}
    assert stubs, "no raw-dylib import stub symbols: did the standard library stop using them?"
    dump = subprocess.run([MINGW_OBJDUMP, "-p", str(dll)], check=True, capture_output=True, text=True).stdout
    imported = re.findall(r"DLL Name: (\S+)", dump)
    named = {"__" + re.sub(r"[.-]", "_", d) + "_imports_lib_iname" for d in imported}
    assert stubs <= named, (sorted(stubs), imported)  # each stub named after the DLL it imports alone
    found = re.findall(r"\S*(?:_deps_rustc[A-Za-z0-9]{6}_|target_win64)\S*", symbols)
    assert not found, found[:5]


@pytest.mark.parametrize("name, mode", [("RingTire", "default"), ("RingTire", "forced"), ("QuarterCar", "quarter-car")])
def test_under_wine_the_outputs_equal_linux64s(name, mode, wine_dir, linux_run_fmu, tmp_path):
    """0.2 s at h = 1e-4 s: RingTire at rest (hubFz = the load) and under a 150 Hz base force,
    QuarterCar under a 10 Hz hub force; within 1e-12 of the outputs' peak magnitude (RingTire:
    of the hub force's, |(hubFx, hubFz)|; the two builds call their platforms' sin and cos, which
    may differ in the last bit)."""
    w = wine(wine_dir, f"{name}.dll", guid(name), mode)
    h = linux(linux_run_fmu, tmp_path, name, guid(name), mode)
    assert w[0] == "windows" and h[0].startswith("glibc"), (w[0], h[0])
    a, b = table(h), table(w)
    assert a.shape == b.shape == (2001, 3)
    if name == "RingTire":
        scale = np.max(np.hypot(a[:, 1], a[:, 2]))
        assert np.max(np.abs(a[:, 1:] - b[:, 1:])) <= 1e-12 * scale
        load = a[0, 2]
        if mode == "default":
            assert load > 1000.0 and np.max(np.abs(b[:, 2] - load)) <= 1e-10 * load
        else:
            assert np.ptp(b[:, 2]) > 10.0
    else:
        for j in (1, 2):
            assert np.max(np.abs(a[:, j] - b[:, j])) <= 1e-12 * np.max(np.abs(a[:, j]))
        assert np.ptp(b[:, 1]) > 1e-4


def test_misuse_under_wine_is_refused_as_on_linux(wine_dir, linux_run_fmu, tmp_path):
    """A wrong GUID, NULL pointers, a NaN input, h = 0 and h < 0: fmi2Error (or no instance)
    with a message, the same answers as the linux64 binary's."""
    w = wine(wine_dir, "RingTire.dll", guid("RingTire"), "misuse")
    h = linux(linux_run_fmu, tmp_path, "RingTire", guid("RingTire"), "misuse")
    assert w[1:] == h[1:], (w, h)
    assert len(w) == 7 and w[1] == "wrong GUID: NULL, message yes", w
    assert all(line.endswith("status 3, message yes") for line in w[2:]), w
