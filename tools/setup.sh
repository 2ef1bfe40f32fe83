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
  "python3-meshio 7.0.0"          # runtime: imported Nastran/VTK/Gmsh/MED bag meshes; tests: reads exports back
  "python3-pip 23.0.1"
  "xvfb 2:21.1.7"
  "xauth 1:1.1.2"
  "cmake 3.25.1"
  "g++ 4:12.2.0"
  "make 4.3"
)
# PyPI packages for FreeCAD's interpreter (not in Debian): name==version. gmsh: PyPI's Gmsh
# (libgmsh and its Python API), the default mesher (README "Gmsh").
pip_runtime=("openmesh==1.2.1" "gmsh==4.15.2")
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
# Only root can install Debian packages: a user without them gets the command to ask for,
# and everything else that does not need the missing packages is still done.
need_root=""
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    need_root="missing Debian packages: ${missing[*]}; as root run: apt-get install ${missing[*]}"
    echo "setup: $need_root" >&2
  else
    say "installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >/dev/null
    for pin in "${apt_pins[@]}"; do
      set -- $pin
      v="$(dpkg-query -W -f='${Version}' "$1")"
      case "$v" in "$2"*) ;; *) echo "setup: $1 $v installed, expected $2*" >&2; exit 1;; esac
    done
  fi
fi
finish_for_root() {  # the non-root user's run ends here when FreeCAD or pip is missing
  echo "setup: stopped before: $1 (${need_root})" >&2; exit 1
}

py="$repo/tools/freecad-python"
# FreeCAD's user data folder (it adds AdditionalPythonPackages and Mod to sys.path at
# start-up). FreeCAD names it (~/.local/share/FreeCAD/ on Linux) but does not create it,
# and on a new machine not even its parent exists: create it here.
ask_freecad='import sys, os; sys.path.append(os.environ["FREECAD_LIBDIR"]); import FreeCAD; print(FreeCAD.getUserAppDataDir())'
if ! answer="$("$py" -c "$ask_freecad" 2>&1)"; then
  [ -n "$need_root" ] && finish_for_root "asking FreeCAD for its user data folder"
  echo "setup: could not ask FreeCAD for its user data folder: $(tail -n1 <<<"$answer")" >&2
  exit 1
fi
userdir="$(tail -n1 <<<"$answer")"
case "$userdir" in
  /*) ;;
  *) echo "setup: FreeCAD named no absolute user data folder (got '$userdir')" >&2; exit 1;;
esac
mkdir -p "$userdir" || { echo "setup: cannot create FreeCAD's user data folder $userdir" >&2; exit 1; }
vendor="${userdir%/}/AdditionalPythonPackages"
mkdir -p "$vendor"
"$py" -m pip --version >/dev/null 2>&1 || { [ -n "$need_root" ] && finish_for_root "installing Python packages with pip"; }

pip_into() {  # pip_into DIR pkg==ver...
  local dir="$1"; shift
  local spec name ver
  for spec in "$@"; do
    name="${spec%%==*}"; ver="${spec##*==}"
    if PYTHONPATH="$dir" "$py" -c "import importlib.metadata as m, sys; sys.exit(m.version('$name') != '$ver')" 2>/dev/null \
       && { [ "$name" != gmsh ] || gmsh_loads_its_own "$dir"; }; then
      continue
    fi
    say "installing $spec into $dir"; [ "$name" = openmesh ] && say "(OpenMesh compiles from source: a couple of minutes)"
    # --no-deps: numpy/scipy come from Debian; a pip numpy 2.x would shadow them.
    if [ "$name" = gmsh ]; then pip_gmsh "$dir" "$spec"; continue; fi
    "$py" -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
      --no-deps --upgrade \
      --target "$dir" "$spec"
  done
}
gmsh_loads_its_own() {  # gmsh.py in DIR loads the libgmsh beside it
  PYTHONPATH="$1" "$py" -c "import gmsh, os, sys; sys.exit(not gmsh.libpath.startswith(os.path.realpath('$1')))" >/dev/null 2>&1
}
pip_gmsh() {  # pip_gmsh DIR gmsh==ver: pip's --target drops the wheel's data folder lib/,
  # which holds libgmsh (gmsh.py would then load whatever libgmsh the system has): the
  # wheel is fetched, installed, and its lib/ unpacked beside gmsh.py, where gmsh.py looks.
  local dir="$1" spec="$2" wheels
  wheels="$(mktemp -d)"
  "$py" -m pip download --quiet --disable-pip-version-check --no-deps -d "$wheels" "$spec"
  "$py" -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
    --no-deps --upgrade --target "$dir" "$wheels"/gmsh-*.whl
  "$py" - "$dir" "$wheels"/gmsh-*.whl <<'PY'
import os, sys, zipfile
target, wheel = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(wheel) as archive:
    for name in archive.namelist():
        parts = name.split("/")
        if len(parts) == 4 and parts[3] and parts[0].endswith(".data") and parts[1:3] == ["data", "lib"]:
            os.makedirs(os.path.join(target, "lib"), exist_ok=True)
            with archive.open(name) as src, open(os.path.join(target, "lib", parts[3]), "wb") as dst:
                dst.write(src.read())
PY
  rm -rf "$wheels"
  gmsh_loads_its_own "$dir" || { echo "setup: PyPI's gmsh in $dir does not load its own libgmsh" >&2; exit 1; }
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
if [ -n "$need_root" ]; then
  echo "setup: done but for what only root can install: $need_root" >&2
  exit 1
fi
say "ready (FreeCAD $("$py" -c 'import sys, os; sys.path.append(os.environ["FREECAD_LIBDIR"]); import FreeCAD; print(".".join(FreeCAD.Version()[:3]))' 2>/dev/null | tail -n1), user folder $userdir)"
