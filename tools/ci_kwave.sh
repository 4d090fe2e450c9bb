#!/usr/bin/env bash
# CI part 2 (called by .ci/run): the optional k-Wave cross-check in its own environment.
#
# k-wave-python 0.6.2 pins numpy < 2.3 and scipy 1.15.3, so it cannot share the main
# environment: this makes a throwaway virtual environment under a temporary directory
# (removed on exit; the main one is never touched), installs the project with the
# `kwave` extra and the `test` extra's pytest (not all of `test`: dask, hypothesis and
# ruff cost 40 % of the install and no k-Wave test uses them) from the package
# registry, and runs every test of tests/acoustics/test_kwave.py, the slow ones included
# (-m ""), with SPACED_ORIGAMI_REQUIRE_KWAVE=1, so a missing k-wave-python fails
# instead of skipping.
# No test downloads anything: k-wave-python fetches its C++ binaries from GitHub when
# it is imported, acoustics.kwave_check.import_kwave blocks that and the tests use the
# NumPy backend only (test_import_attempts_no_download imports it with sockets refused).
# Times on 2 shared cores: docs/acoustics_kwave.md.
set -euo pipefail
cd "$(dirname "$0")/.."
python="${PYTHON:-python}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/spaced-origami-kwave.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

t0=$SECONDS
"$python" -m venv "$tmp/venv"
# pytest's requirement as the `test` extra states it (its one home: pyproject.toml)
pytest_req="$("$python" -c "import re, tomllib; print(next(r for r in tomllib.load(open( \
'pyproject.toml', 'rb'))['project']['optional-dependencies']['test'] \
if re.fullmatch(r'pytest\s*([<>=!~].*)?', r)))")"
"$tmp/venv/bin/python" -m pip install -q -e ".[kwave]" "$pytest_req"
# (versions from the metadata: importing kwave outside import_kwave would try the download)
"$tmp/venv/bin/python" -c "from importlib.metadata import version as v; print('k-Wave \
environment:', *(f'{p} {v(p)}' for p in ('k-wave-python', 'numpy', 'scipy')))"
echo "k-Wave environment installed in $((SECONDS - t0)) s"

t1=$SECONDS
SPACED_ORIGAMI_REQUIRE_KWAVE=1 MPLBACKEND=Agg \
    "$tmp/venv/bin/python" -m pytest tests/acoustics/test_kwave.py -m "" -p no:cacheprovider -rs
echo "k-Wave tests passed in $((SECONDS - t1)) s"
