#!/usr/bin/env bash
# Installs what the tests need beyond the Rust toolchain: the Python packages `vtk` and
# `numpy`, used by tests/read_vtk.py to read the written .vtp/.pvd files with the real VTK
# reader. Safe to run again: what is already there is left alone.
#
# With --paraview, also Debian's `paraview`, `python3-paraview` and `xvfb` (pvpython under
# xvfb-run, for the test that opens a run with docs/paraview/open_run.py; that test skips
# without them). About 220 packages: 5.7 min on a loaded 2-core machine, so CI leaves it out.
#
# Assumes a Debian machine with the Rust toolchain (cargo, rustfmt, clippy) and python3.
set -euo pipefail

want_paraview=0
for arg in "$@"; do
    case "$arg" in
    --paraview) want_paraview=1 ;;
    -h | --help)
        sed -n '2,12p' "$0"
        exit 0
        ;;
    *)
        printf 'setup: unknown option %s (use --paraview or nothing)\n' "$arg" >&2
        exit 2
        ;;
    esac
done

say() { printf 'setup: %s\n' "$*"; }
die() {
    printf 'setup: error: %s\n' "$*" >&2
    exit 1
}

# --- Rust toolchain --------------------------------------------------------------------------
command -v cargo >/dev/null 2>&1 || die "cargo not found: install the Rust toolchain (https://rustup.rs) first"
for pair in fmt:rustfmt clippy:clippy; do
    sub=${pair%%:*}
    component=${pair#*:}
    if ! cargo "$sub" --version >/dev/null 2>&1; then
        command -v rustup >/dev/null 2>&1 ||
            die "cargo $sub is missing and rustup is not available to add the $component component"
        say "adding the Rust component $component"
        rustup component add "$component"
    fi
done
say "Rust: $(cargo --version)"

# --- ParaView (only with --paraview) ---------------------------------------------------------
if [ "$want_paraview" -eq 1 ]; then
    if command -v pvpython >/dev/null 2>&1 && command -v xvfb-run >/dev/null 2>&1; then
        say "ParaView already present ($(pvpython --version 2>/dev/null | head -n 1))"
    elif [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
        say "installing paraview, python3-paraview and xvfb with apt-get (several minutes)"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update
        apt-get install -y --no-install-recommends paraview python3-paraview xvfb xauth
    else
        die "--paraview needs root and apt-get (Debian): apt-get install paraview python3-paraview xvfb"
    fi
fi

# --- Python: vtk and numpy -------------------------------------------------------------------
command -v python3 >/dev/null 2>&1 || die "python3 not found: install it (apt-get install python3)"

readers_work() {
    python3 -c "import numpy; from vtkmodules.vtkIOXML import vtkXMLPolyDataReader" >/dev/null 2>&1
}

if readers_work; then
    say "Python vtk and numpy already present ($(python3 -c 'import vtkmodules, numpy; print("vtk", vtkmodules.__version__, "numpy", numpy.__version__)' 2>/dev/null || echo 'versions unknown'))"
    exit 0
fi

if ! python3 -m pip --version >/dev/null 2>&1; then
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
        say "pip is missing: installing python3-pip with apt-get"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update
        apt-get install -y --no-install-recommends python3-pip
    else
        die "pip is missing for python3; install it (as root: apt-get update && apt-get install python3-pip) and run this script again"
    fi
fi

say "installing the Python packages vtk and numpy with pip"
pip_log=$(mktemp)
trap 'rm -f "$pip_log"' EXIT
if ! python3 -m pip install --quiet vtk numpy 2>"$pip_log"; then
    if grep -q "externally-managed-environment" "$pip_log"; then
        # Debian's own python3 refuses pip installs into the system site (PEP 668).
        say "the system Python is externally managed: installing with --break-system-packages"
        python3 -m pip install --quiet --break-system-packages vtk numpy
    else
        cat "$pip_log" >&2
        die "pip could not install vtk and numpy"
    fi
fi

readers_work || die "vtk and numpy were installed but 'from vtkmodules.vtkIOXML import vtkXMLPolyDataReader' still fails; run it in python3 to see why"
say "Python vtk and numpy installed"
