# Shared by the workflow scripts: find the project, install what is missing, build.
# Source it; it defines functions only.

ql_root() { cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd; }

# Installs the Debian packages listed in workflows/lib/packages.txt (and any given as
# arguments) that are not installed yet. As root it runs apt-get; otherwise it prints the exact
# command to run and fails.
ql_ensure_packages() {
  local root missing=() pkg
  root=$(ql_root)
  local wanted
  wanted=$(grep -v '^#' "$root/workflows/lib/packages.txt" | sed '/^$/d')
  for pkg in $wanted "$@"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -eq 0 ]; then
    echo "installing: ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >&2 || return 1
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 || return 1
  else
    echo "missing packages; run as root:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    return 1
  fi
}

# Configures and builds a CMake preset (default: release).
ql_build() {
  local preset=${1:-release} root
  root=$(ql_root)
  (cd "$root" && cmake --preset "$preset" >/dev/null && cmake --build --preset "$preset" -j "$(nproc)") || return 1
}

# The quadlasso command of a preset's build.
ql_bin() { echo "$(ql_root)/build/${1:-release}/bin/quadlasso"; }
