#!/usr/bin/env bash
# CI stage 4: the tests that solve with Capytaine (issue 17), in a venv of their own.
# Capytaine 3.0.0 pins pandas < 3, while osom's test extra runs on pandas 3 (its CSV round
# trips are bit-exact there), so Capytaine is the `bem` extra, not the `test` one. This
# stage installs it beside the osom that setup.sh installed (the venv sees the system's
# packages; its own pandas 2 shadows pandas 3 inside it only) and runs the hydro tests with
# OSOM_REQUIRE_CAPYTAINE=1, under which a missing Capytaine fails them instead of skipping
# (test_reliability_fix12.py: its mesh readers' checks need Capytaine too).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${OSOM_BEM_VENV:-${TMPDIR:-/tmp}/osom-bem-venv}"
PY="${PYTHON:-python3}"
[ -x "$VENV/bin/python" ] || "$PY" -m venv --system-site-packages "$VENV"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check "capytaine>=2.2"
"$VENV/bin/python" -P -c "import osom, capytaine; print('bem stage: osom', osom.__version__, 'capytaine', capytaine.__version__)"
OSOM_REQUIRE_CAPYTAINE=1 "$VENV/bin/python" -P -m pytest -q -p no:cacheprovider tests/test_hydro_bem.py tests/test_hydro_wamit.py tests/test_hydro_database.py tests/test_reliability_fix12.py
echo "=== bem: the Capytaine tests passed"
