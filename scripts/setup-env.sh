# Sourced by scripts/demo, scripts/test and scripts/cosim: installs what the build and the tests
# need. Each check tests the very thing that is used later, never a look-alike:
#   need_libclang  - the libclang that bindgen (the `fmi` crate's fmi-sys, tests only) loads:
#                    scripts/libclang.py repeats clang-sys's search, loads the file it picks and
#                    parses a C file with it; if that fails, libclang-dev through apt
#   need_valgrind  - `valgrind` (memcheck) runs a program, and the C compiler the memory test
#                    uses ($CC or cc) compiles that test's driver with its flags; else apt
#   need_venv      - .venv whose python imports every package of tests/python/requirements.txt
#                    at the pinned version (python3-venv through apt if venv creation fails), and
#                    the package ringtire from this checkout's python/ringtire (pip install -e)
#   need_zig       - .venv's cargo-zigbuild and zig (scripts/build-requirements.txt) at the pinned
#                    versions, each run: the very programs scripts/build-fmu links with
#   need_win64     - what the win64 build and its Wine tests use: /usr/bin/cargo and /usr/bin/rustc
#                    from Debian's cargo-web/rustc-web with the standard library's source
#                    (rust-web-src) where -Zbuild-std looks for it, x86_64-w64-mingw32-gcc linking
#                    a DLL, wine64 running; else apt (without recommends)
#   need_debootstrap - what tests/python/test_glibc.py builds its Debian 11 root with:
#                    `debootstrap --version` runs, gpgv (with which debootstrap checks the Release
#                    file's signature) runs, and the keyring the test passes
#                    (/usr/share/keyrings/debian-archive-keyring.gpg) exists; else debootstrap and
#                    debian-archive-keyring through apt

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null 2>&1; then sudo "$@"; else
    echo "need root (or sudo) to run: $*" >&2; return 1; fi
}

apt_install() {
  echo "== apt-get install $*"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y "$@"
}

need_libclang() {
  local found
  if found=$(python3 scripts/libclang.py); then
    echo "== libclang: $found"
    return 0
  fi
  apt_install libclang-dev
  found=$(python3 scripts/libclang.py) || { echo "libclang still unusable after installing libclang-dev" >&2; return 1; }
  echo "== libclang: $found"
}

# Compiles fmu/ringtire-robustness/c/driver.c as tests/memory.rs does (same compiler and flags).
driver_compiles() {
  local out
  out=$(mktemp) || return 1
  "${CC:-cc}" -std=c11 -O1 -g -Wall -Wextra -Werror -o "$out" fmu/ringtire-robustness/c/driver.c -ldl -lm \
    >/dev/null 2>&1
  local rc=$?
  rm -f "$out"
  return $rc
}

valgrind_runs() {
  valgrind --tool=memcheck --error-exitcode=99 -q true >/dev/null 2>&1
}

need_valgrind() {
  local missing=()
  valgrind_runs || missing+=(valgrind)
  driver_compiles || missing+=(gcc libc6-dev)
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  apt_install "${missing[@]}"
  valgrind_runs || { echo "valgrind does not run after installing it" >&2; return 1; }
  driver_compiles || { echo "${CC:-cc} cannot compile the memory test's driver (c/driver.c)" >&2; return 1; }
}

# True when .venv's python imports each pinned package at its pinned version.
venv_complete() {
  [ -x .venv/bin/python ] && .venv/bin/python - "$1" <<'EOF' >/dev/null 2>&1
import sys
from importlib.metadata import version
for line in open(sys.argv[1]):
    line = line.split("#")[0].strip()
    if line:
        name, pinned = line.split("==")
        if version(name) != pinned:
            sys.exit(1)
import fmpy, numpy, pytest, libcosimpy, pyopencrg, scipy.stats.qmc, dask, distributed, pyarrow.parquet, matplotlib  # noqa: E401,F401  the modules the tests import
EOF
}

# True when .venv imports the package ringtire from this checkout's python/ringtire (the editable
# install: the very files, not a copy) with its modules, and has its command ringtire-sweep.
package_complete() {
  [ -x .venv/bin/python ] && .venv/bin/python - "$PWD/python/ringtire/__init__.py" <<'EOF' >/dev/null 2>&1
import os, sys
import ringtire, ringtire.cosim, ringtire.metrics, ringtire.sweep  # noqa: E401,F401
sys.exit(0 if os.path.samefile(ringtire.__file__, sys.argv[1]) else 1)
EOF
  [ -x .venv/bin/ringtire-sweep ]
}

need_pinned_venv() {
  local req=tests/python/requirements.txt
  if venv_complete "$req"; then return 0; fi
  if [ ! -x .venv/bin/python ] || ! .venv/bin/python -m pip --version >/dev/null 2>&1; then
    echo "== creating .venv"
    rm -rf .venv
    if ! python3 -m venv .venv; then
      rm -rf .venv
      echo "== python3 -m venv failed; installing python3-venv"
      apt_install python3-venv
      python3 -m venv .venv
    fi
  fi
  echo "== installing the pinned Python packages of $req into .venv"
  .venv/bin/python -m pip install --disable-pip-version-check --progress-bar off -r "$req"
  venv_complete "$req" || { echo ".venv still lacks a package of $req" >&2; return 1; }
}

# need_pinned_venv, then python/ringtire installed editable (its dependencies are the pins above;
# the build backend, flit_core pinned in python/pyproject.toml, is fetched into pip's isolated
# build environment).
need_venv() {
  need_pinned_venv || return 1
  if package_complete; then return 0; fi
  echo "== installing python/ringtire into .venv (editable)"
  .venv/bin/python -m pip install --disable-pip-version-check --progress-bar off --no-deps -e python
  package_complete || { echo ".venv does not import ringtire from $PWD/python/ringtire after installing it" >&2; return 1; }
}

# True when .venv's cargo-zigbuild and ziglang's zig run at the versions build-requirements.txt pins.
zig_complete() {
  local req=scripts/build-requirements.txt
  [ -x .venv/bin/cargo-zigbuild ] && [ -x .venv/bin/python ] || return 1
  local want_cz want_zig
  want_cz=$(sed -n 's/^cargo-zigbuild==//p' "$req")
  want_zig=$(sed -n 's/^ziglang==//p' "$req")
  [ "$(.venv/bin/cargo-zigbuild --version 2>/dev/null)" = "cargo-zigbuild $want_cz" ] || return 1
  [ "$(.venv/bin/python -m ziglang version 2>/dev/null)" = "$want_zig" ] || return 1
}

need_zig() {
  need_venv
  if zig_complete; then return 0; fi
  echo "== installing cargo-zigbuild and zig (scripts/build-requirements.txt) into .venv"
  .venv/bin/python -m pip install --disable-pip-version-check --progress-bar off -r scripts/build-requirements.txt
  zig_complete || { echo ".venv's cargo-zigbuild or zig does not run at the pinned version" >&2; return 1; }
}

# The win64 toolchain: Debian's rustc-web and cargo-web (not the rustup toolchain, which has no
# standard library for x86_64-pc-windows-gnu), rust-web-src, mingw-w64's gcc, and Wine for the tests.
WIN64_PACKAGES=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine64)

win64_complete() {
  /usr/bin/rustc --version 2>/dev/null | grep -q '^rustc 1\.96' || return 1
  /usr/bin/cargo --version 2>/dev/null | grep -q '^cargo 1\.96' || return 1
  [ -f "$(/usr/bin/rustc --print sysroot)/lib/rustlib/src/rust/library/std/Cargo.toml" ] || return 1
  local dir
  dir=$(mktemp -d) || return 1
  printf '__declspec(dllexport) int f(void) { return 1; }\n' > "$dir/f.c"
  x86_64-w64-mingw32-gcc -shared -o "$dir/f.dll" "$dir/f.c" >/dev/null 2>&1
  local rc=$?
  rm -rf "$dir"
  [ $rc -eq 0 ] || return 1
  wine64_bin --version >/dev/null 2>&1
}

# Debian's wine64 package puts the loader in /usr/lib/wine (the `wine` package adds /usr/bin/wine64).
wine64_bin() {
  if command -v wine64 >/dev/null 2>&1; then wine64 "$@"; else /usr/lib/wine/wine64 "$@"; fi
}

need_win64() {
  if win64_complete; then return 0; fi
  echo "== apt-get install --no-install-recommends ${WIN64_PACKAGES[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${WIN64_PACKAGES[@]}"
  win64_complete || { echo "the win64 toolchain (${WIN64_PACKAGES[*]}) still does not work after installing it" >&2; return 1; }
}

# The keyring tests/python/test_glibc.py hands to debootstrap (--keyring) to check bullseye's Release file.
DEBIAN_KEYRING=/usr/share/keyrings/debian-archive-keyring.gpg

debootstrap_complete() {
  debootstrap --version >/dev/null 2>&1 || return 1
  gpgv --version >/dev/null 2>&1 || return 1
  [ -f "$DEBIAN_KEYRING" ]
}

need_debootstrap() {
  if ! debootstrap_complete; then
    apt_install debootstrap debian-archive-keyring gpgv
    debootstrap_complete || { echo "debootstrap, gpgv or $DEBIAN_KEYRING still missing after installing them" >&2; return 1; }
  fi
  echo "== $(debootstrap --version), keyring $DEBIAN_KEYRING"
}
