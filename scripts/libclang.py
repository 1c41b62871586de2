#!/usr/bin/env python3
"""Finds the libclang that the build loads, and checks that it works.

The `fmi` crate's `fmi-sys` runs bindgen in its build script; bindgen loads libclang at run time
through clang-sys (its `runtime` feature). This script repeats clang-sys 1.9's search
(build/common.rs and build/dynamic.rs) so that it tests the very file the build will load:

- directories, in order of preference: $LIBCLANG_PATH alone if it is set; otherwise the `bin`,
  `lib` and `lib64` directories of `llvm-config --prefix` ($LLVM_CONFIG_PATH or `llvm-config`),
  the directories of $LD_LIBRARY_PATH and $LIBRARY_PATH, then /usr/local/llvm*/lib*,
  /usr/local/lib*/*/*, /usr/local/lib*/*, /usr/local/lib*, /usr/lib*/*/*, /usr/lib*/*, /usr/lib*;
- file names libclang.so, libclang-*.so, libclang.so.*, libclang-*.so.*, but never one that
  contains "-cpp." (libclang-cpp.so.14 is the C++ library, not libclang);
- a 64-bit ELF file; among those, the highest version in the file name wins (the first found
  among equals).

The chosen library is then loaded (with its own dependencies) and parses a C file that includes
<stddef.h> and <stdint.h>, as bindgen does with the FMI headers: that needs clang's built-in
headers too (Debian's libclang-common-N-dev). Exit status 0 and the library's path on standard
output when all of that works; otherwise status 1 and the reason on standard error.
"""

from __future__ import annotations

import ctypes
import glob
import os
import shutil
import subprocess
import sys
import tempfile

FILE_PATTERNS = ["libclang.so", "libclang-*.so", "libclang.so.*", "libclang-*.so.*"]
DIRECTORY_PATTERNS = [
    "/usr/local/llvm*/lib*",
    "/usr/local/lib*/*/*",
    "/usr/local/lib*/*",
    "/usr/local/lib*",
    "/usr/lib*/*/*",
    "/usr/lib*/*",
    "/usr/lib*",
]


def search_directory(directory: str) -> list[tuple[str, str]]:
    found = []
    for pattern in FILE_PATTERNS:
        for path in sorted(glob.glob(os.path.join(glob.escape(directory), pattern))):
            name = os.path.basename(path)
            if "-cpp." not in name:
                found.append((directory, name))
    return found


def candidates() -> list[tuple[str, str]]:
    env = os.environ.get("LIBCLANG_PATH")
    if env is not None:
        parent, name = os.path.split(env.rstrip("/"))
        if parent and any(n == name for _, n in search_directory(parent)):
            return [(parent, name)]
        return search_directory(env)
    found = []
    llvm_config = os.environ.get("LLVM_CONFIG_PATH", "llvm-config")
    if shutil.which(llvm_config):
        try:
            out = subprocess.run([llvm_config, "--prefix"], capture_output=True, text=True, check=True).stdout
            prefix = out.splitlines()[0] if out else ""
            for sub in ("bin", "lib", "lib64"):
                found += search_directory(os.path.join(prefix, sub))
        except (OSError, subprocess.CalledProcessError):
            pass
    for var in ("LD_LIBRARY_PATH", "LIBRARY_PATH"):
        for directory in filter(None, os.environ.get(var, "").split(os.pathsep)):
            found += search_directory(directory)
    for pattern in DIRECTORY_PATTERNS:
        for directory in sorted(glob.glob(pattern)):
            if os.path.isdir(directory):
                found += search_directory(directory)
    return found


def elf_class(path: str) -> int | None:
    try:
        with open(path, "rb") as f:
            head = f.read(5)
    except OSError:
        return None
    return head[4] if len(head) == 5 and head[:4] == b"\x7fELF" else None


def version(name: str) -> list[int]:
    if name.startswith("libclang.so."):
        text = name[len("libclang.so.") :]
    elif name.startswith("libclang-"):
        text = name[len("libclang-") : -3]
    else:
        return []
    return [int(s) if s.isdigit() else 0 for s in text.split(".")]


def chosen() -> str | None:
    """The library clang-sys picks: the highest version, the first found among equals."""
    best, best_version = None, None
    for directory, name in candidates():
        path = os.path.join(directory, name)
        if elf_class(path) != 2:
            continue
        v = version(name)
        if best_version is None or v > best_version:
            best, best_version = path, v
    return best


def parses(path: str) -> str | None:
    """None if `path` loads and parses a C file with standard headers; the reason otherwise."""
    try:
        lib = ctypes.CDLL(path)
    except OSError as e:
        return f"cannot load {path}: {e}"
    vp, cp = ctypes.c_void_p, ctypes.c_char_p
    try:
        lib.clang_createIndex.restype = vp
        lib.clang_createIndex.argtypes = [ctypes.c_int, ctypes.c_int]
        lib.clang_parseTranslationUnit.restype = vp
        lib.clang_parseTranslationUnit.argtypes = [vp, cp, ctypes.POINTER(cp), ctypes.c_int, vp, ctypes.c_uint, ctypes.c_uint]
        lib.clang_getNumDiagnostics.argtypes = [vp]
        lib.clang_getDiagnostic.restype = vp
        lib.clang_getDiagnostic.argtypes = [vp, ctypes.c_uint]
        lib.clang_getDiagnosticSeverity.argtypes = [vp]
    except AttributeError as e:
        return f"{path} is not libclang: {e}"
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "probe.c")
        with open(src, "w") as f:
            f.write("#include <stddef.h>\n#include <stdint.h>\nsize_t probe(uint32_t x) { return x; }\n")
        index = lib.clang_createIndex(0, 0)
        unit = lib.clang_parseTranslationUnit(index, src.encode(), None, 0, None, 0, 0)
        if not unit:
            return f"{path} could not parse a C file"
        errors = 0
        for i in range(lib.clang_getNumDiagnostics(unit)):
            if lib.clang_getDiagnosticSeverity(lib.clang_getDiagnostic(unit, i)) >= 3:  # CXDiagnostic_Error
                errors += 1
        if errors:
            return f"{path} loads but cannot parse a C file with <stddef.h>: clang's built-in headers are missing"
    return None


def main() -> int:
    path = chosen()
    if path is None:
        print("no libclang where clang-sys looks for it (libclang.so, libclang-N.so, libclang.so.N)", file=sys.stderr)
        return 1
    problem = parses(path)
    if problem is not None:
        print(problem, file=sys.stderr)
        return 1
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
