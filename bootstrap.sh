#!/usr/bin/env bash
# Set up the project's environment from environment.lock, then run something in it.
#
#   bash bootstrap.sh run [snakemake args...]   # the whole default reproduction, its
#                                               # ablation (config/ablation.yaml) and its
#                                               # report, results/<experiment>/report.html;
#                                               # with --configfile: that experiment only
#   bash bootstrap.sh test [pytest args...]     # the test suite
#   bash bootstrap.sh env                       # only set up .venv
#
# Needs only Python 3.11 and pip. Works as root or not; running it twice installs
# nothing the second time. Environment variables: RLIAC_VENV (default .venv),
# RLIAC_PYTHON (default: python3.11, else python3; an environment made by another
# interpreter than the one it names is made again).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

venv=${RLIAC_VENV:-.venv}
stamp="$venv/.rliac-lock.sha256"

say() { printf '[bootstrap] %s\n' "$*" >&2; }

find_python() {
  if [ -n "${RLIAC_PYTHON:-}" ]; then
    if ! interpreter "$RLIAC_PYTHON" >/dev/null; then
      say "RLIAC_PYTHON=$RLIAC_PYTHON does not run as a Python interpreter"; exit 1
    fi
    echo "$RLIAC_PYTHON"; return
  fi
  for c in python3.11 python3; do
    if command -v "$c" >/dev/null 2>&1; then echo "$c"; return; fi
  done
  say "no python3.11 or python3 on PATH"; exit 1
}

# Open3D 0.20 needs libusb-1.0.so.0. As root, install Debian's libusb-1.0-0; otherwise
# (or if apt fails) the pinned PyPI package libusb-package ships the library and
# rliac loads it before importing open3d.
system_libs() {
  if ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then return; fi
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing Debian package libusb-1.0-0 (needed by open3d)"
    if ! { apt-get install -y --no-install-recommends libusb-1.0-0 >/dev/null 2>&1 ||
           { apt-get update >/dev/null 2>&1 &&
             apt-get install -y --no-install-recommends libusb-1.0-0 >/dev/null 2>&1; }; }; then
      say "apt-get could not install libusb-1.0-0; using the copy from libusb-package"
    fi
  else
    say "libusb-1.0 not installed system-wide; using the copy from libusb-package"
  fi
}

lock_hash() { cat environment.lock pyproject.toml | sha256sum | cut -d' ' -f1; }

# The interpreter a Python runs on: its base prefix and version (for a venv's python, the
# interpreter the venv was made with).
interpreter() { "$1" -c 'import sys; print(sys.base_prefix, sys.version)' 2>/dev/null; }

setup_env() {
  system_libs
  local want; want=$(lock_hash)
  # an environment made by another interpreter than the one RLIAC_PYTHON names is made again
  local other=no
  if [ -x "$venv/bin/python" ] && [ -n "${RLIAC_PYTHON:-}" ] &&
     [ "$(interpreter "$RLIAC_PYTHON")" != "$(interpreter "$venv/bin/python")" ]; then
    other=yes
  fi
  if [ "$other" = no ] && [ -x "$venv/bin/python" ] && [ -f "$stamp" ] &&
     [ "$(cat "$stamp")" = "$want" ]; then
    say "environment $venv is up to date"
    return
  fi
  local py; py=$(find_python)
  local ver; ver=$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
  if [ "$ver" != "3.11" ]; then
    say "environment.lock is for Python 3.11, but $py is Python $ver (set RLIAC_PYTHON)"; exit 1
  fi
  say "creating $venv from environment.lock (about 1.6 GB, a few minutes)"
  rm -f "$stamp"
  if [ "$other" = yes ]; then
    say "$venv was made with another Python than RLIAC_PYTHON=$RLIAC_PYTHON: making it again"
    "$py" -m venv --clear "$venv"
  else
    "$py" -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install --quiet --require-hashes --no-deps -r environment.lock
  "$venv/bin/python" -m pip install --quiet --no-deps --no-build-isolation -e .
  "$venv/bin/python" -m pip check >&2
  "$venv/bin/python" -c 'from rliac._open3d import import_open3d; import_open3d()'
  echo "$want" > "$stamp"
  say "environment ready: source $venv/bin/activate"
}

cmd=${1:-env}
[ $# -gt 0 ] && shift
case "$cmd" in
  env) setup_env ;;
  run)
    setup_env
    export PATH="$(cd "$venv" && pwd)/bin:$PATH"
    # the default experiment and its ablation, unless the arguments name a configuration
    own_config=no
    for a in "$@"; do
      case "$a" in --configfile|--configfiles|--configfile=*|--configfiles=*) own_config=yes ;; esac
    done
    if [ "$own_config" = no ]; then
      set -- --configfile config/ablation.yaml "$@"
      say "the default experiment and its ablation (config/ablation.yaml)"
    fi
    # Snakemake's own message for a broken, empty or list YAML names no file: read them first
    rliac config experiment -- "$@" >/dev/null
    snakemake --cores 2 "$@"
    # then the experiment's HTML report (not after a dry run, a lint or a report of its own)
    for a in "$@"; do
      case "$a" in
        -n|-np|-nq|--dry-run|--dryrun|--lint|--report|--report=*|--list*|--summary|-D) exit 0 ;;
      esac
    done
    exp=$(rliac config experiment -- "$@")
    say "building the report: results/$exp/report.html"
    exec snakemake --report "results/$exp/report.html" "$@" ;;
  test)
    setup_env
    export PATH="$(cd "$venv" && pwd)/bin:$PATH"
    exec python -m pytest "$@" ;;
  *) say "unknown command '$cmd' (use: env, run, test)"; exit 2 ;;
esac
