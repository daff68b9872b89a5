#!/usr/bin/env bash
# Set-up on a fresh machine (idempotent): SUNDIALS and SuiteSparse's KLU (the sparse
# Newton matrix) from Debian, then osom with its test dependencies from PyPI.  Used by
# both README commands and by CI.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f /usr/include/cvode/cvode.h ] || [ ! -f /usr/include/suitesparse/klu.h ]; then
  if command -v apt-get >/dev/null 2>&1; then
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq libsundials-dev libsuitesparse-dev >/dev/null
  else
    echo "osom needs SUNDIALS (CVODE): install libsundials-dev or SUNDIALS 6.4+/7.x" >&2
    exit 1
  fi
fi
python3 -m pip install -q --disable-pip-version-check ".[test]"
