# Sourced by scripts/demo and scripts/test: installs what the build and the tests need.
#   need_libclang  - libclang-dev (the `fmi` crate's bindgen, tests only), through apt
#   need_venv      - .venv with the pinned Python packages of tests/python/requirements.txt
#   need_valgrind  - valgrind and a C compiler (the memory test's driver), through apt

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null 2>&1; then sudo "$@"; else
    echo "need root (or sudo) to run: $*" >&2; return 1; fi
}

apt_install() {
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@"
}

need_libclang() {
  if ls /usr/lib/llvm-*/lib/libclang*.so* /usr/lib/x86_64-linux-gnu/libclang*.so* >/dev/null 2>&1; then return 0; fi
  echo "== installing libclang-dev (apt)"
  apt_install libclang-dev
}

need_valgrind() {
  local missing=()
  command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
  command -v cc >/dev/null 2>&1 || missing+=(gcc)
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  echo "== installing ${missing[*]} (apt)"
  apt_install "${missing[@]}"
}

need_venv() {
  local req=tests/python/requirements.txt
  if [ ! -x .venv/bin/python ]; then
    echo "== creating .venv"
    if ! python3 -m venv .venv 2>/dev/null; then
      rm -rf .venv
      echo "== python3 -m venv failed; installing python3-venv (apt)"
      apt_install python3-venv
      python3 -m venv .venv
    fi
  fi
  if ! cmp -s "$req" .venv/.requirements.installed 2>/dev/null; then
    echo "== installing pinned Python packages ($req)"
    .venv/bin/python -m pip install -q --disable-pip-version-check -r "$req"
    cp "$req" .venv/.requirements.installed
  fi
}
