# Shared by scripts/test and scripts/riser: install what is missing, then configure and build.
# Sourced, not run.

MATCHSTICK_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
MATCHSTICK_PACKAGES=(g++ cmake make libeigen3-dev catch2 libfmt-dev libbenchmark-dev
                     libcli11-dev libtomlplusplus-dev zlib1g-dev libopenmpi-dev openmpi-bin)

# ensure_packages [extra packages...]: installs the Debian packages that are missing.
ensure_packages() {
  local want=("${MATCHSTICK_PACKAGES[@]}" "$@") missing=() p
  for p in "${want[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "matchstick: installing missing Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then sudo="sudo"; else
      echo "matchstick: cannot install packages without root. Run:" >&2
      echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
      exit 1
    fi
  fi
  if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"; } >/dev/null; then
    echo "matchstick: package installation failed. Run by hand:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
}

# jobs: parallel build jobs (all cores)
matchstick_jobs() { nproc 2>/dev/null || echo 2; }

# build_preset NAME [TARGET...]: configure + build a CMake preset (all targets, or the named ones)
build_preset() {
  local preset=$1
  shift
  local targets=()
  [ $# -gt 0 ] && targets=(--target "$@")
  (cd "$MATCHSTICK_ROOT" && cmake --preset "$preset" >/dev/null && \
   cmake --build --preset "$preset" -j "$(matchstick_jobs)" "${targets[@]}")
}
