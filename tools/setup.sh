#!/usr/bin/env bash
# Idempotent set-up for Debian 12: system packages, the Python dependencies for
# FreeCAD's own interpreter, and the workbench link in FreeCAD's user Mod folder.
# Usage: tools/setup.sh [--test]   (--test adds the test-only Python packages)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
want_test=0; [ "${1:-}" = "--test" ] && want_test=1

# Debian 12 (bookworm) packages; the upstream version each must have is pinned here.
apt_pins=(
  "freecad 0.20.2"
  "freecad-python3 0.20.2"
  "gmsh 4.8.4"
  "python3-numpy 1:1.24"
  "python3-scipy 1.10.1"
  "python3-nlopt 2.7.1"
  "python3-pytest 7.2.1"
  "python3-hypothesis 6.67.1"
  "python3-matplotlib 3.6.3"
  "python3-meshio 7.0.0"          # tests: reads the Abaqus, Nastran and VTK exports back
  "python3-pip 23.0.1"
  "xvfb 2:21.1.7"
  "xauth 1:1.1.2"
  "cmake 3.25.1"
  "g++ 4:12.2.0"
  "make 4.3"
)
# PyPI packages for FreeCAD's interpreter (not in Debian): name==version.
pip_runtime=("openmesh==1.2.1")
pip_test=("dynakw==1.7.0")

say() { printf 'setup: %s\n' "$*"; }

missing=()
for pin in "${apt_pins[@]}"; do
  set -- $pin
  have="$(dpkg-query -W -f='${Status} ${Version}' "$1" 2>/dev/null || true)"
  case "$have" in
    "install ok installed $2"*) ;;
    "install ok installed "*) say "warning: $1 is ${have##* }, this project is pinned to $2*";;
    *) missing+=("$1");;
  esac
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    echo "setup: missing Debian packages: ${missing[*]}; run as root (or: sudo apt-get install ${missing[*]})" >&2
    exit 1
  fi
  say "installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >/dev/null
  for pin in "${apt_pins[@]}"; do
    set -- $pin
    v="$(dpkg-query -W -f='${Version}' "$1")"
    case "$v" in "$2"*) ;; *) echo "setup: $1 $v installed, expected $2*" >&2; exit 1;; esac
  done
fi

py="$repo/tools/freecad-python"
# FreeCAD's user data folder (it adds AdditionalPythonPackages to sys.path at start-up).
userdir="$("$py" -c 'import sys, os; sys.path.append(os.environ["FREECAD_LIBDIR"]); import FreeCAD; print(FreeCAD.getUserAppDataDir())' 2>/dev/null | tail -n1)"
[ -n "$userdir" ] && [ -d "$(dirname "$userdir")" ] || { echo "setup: could not ask FreeCAD for its user data folder" >&2; exit 1; }
vendor="${userdir%/}/AdditionalPythonPackages"
mkdir -p "$vendor"

pip_into() {  # pip_into DIR pkg==ver...
  local dir="$1"; shift
  local spec name ver
  for spec in "$@"; do
    name="${spec%%==*}"; ver="${spec##*==}"
    if PYTHONPATH="$dir" "$py" -c "import importlib.metadata as m, sys; sys.exit(m.version('$name') != '$ver')" 2>/dev/null; then
      continue
    fi
    say "installing $spec into $dir"; [ "$name" = openmesh ] && say "(OpenMesh compiles from source: a couple of minutes)"
    # --no-deps: numpy/scipy come from Debian; a pip numpy 2.x would shadow them.
    "$py" -m pip install --quiet --disable-pip-version-check --no-deps --upgrade \
      --target "$dir" "$spec"
  done
}
pip_into "$vendor" "${pip_runtime[@]}"
if [ $want_test = 1 ]; then
  mkdir -p "$repo/.deps/test"
  pip_into "$repo/.deps/test" "${pip_test[@]}"
fi

# Make the workbench visible to FreeCAD: link this checkout into the user Mod folder.
mods="${userdir%/}/Mod"; link="$mods/AirbagFold"
mkdir -p "$mods"
if [ -e "$link" ] && [ ! -L "$link" ]; then
  echo "setup: $link exists and is not a link; move it away, then run again" >&2
  exit 1
fi
if [ "$(readlink "$link" 2>/dev/null)" != "$repo" ]; then
  ln -sfn "$repo" "$link"
  say "linked $link -> $repo"
fi
say "ready (FreeCAD $("$py" -c 'import sys, os; sys.path.append(os.environ["FREECAD_LIBDIR"]); import FreeCAD; print(".".join(FreeCAD.Version()[:3]))' 2>/dev/null | tail -n1), user folder $userdir)"
