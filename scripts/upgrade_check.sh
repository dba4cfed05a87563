#!/usr/bin/env bash
# Early warning for upgrades: the test suite against the newest versions pyproject.toml allows.
#
#   bash scripts/upgrade_check.sh [pytest arguments...]
#
# A throwaway virtual environment (removed afterwards) gets `pip install -e '.[test]'` without
# the lock, so pip resolves today's newest releases; then the suite runs. Not part of .ci/run:
# a failure here means "a release out there breaks us" (fix the code, or add an upper bound
# to pyproject.toml naming the incompatibility), not "this commit is broken".
set -euo pipefail
cd "$(dirname "$0")/.."
venv="$(mktemp -d)/venv"
trap 'rm -rf "$(dirname "$venv")"' EXIT
python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip
"$venv/bin/python" -m pip install -q --upgrade -e '.[test]'
echo "newest versions resolved (differences from requirements/test.txt):"
# Names compared in their normalised form (PEP 503): "Jinja2" and "jinja2" are one package.
normalise() { python3 -c 'import re, sys
for line in sys.stdin:
    name, _, version = line.strip().partition("==")
    if version: print(re.sub(r"[-_.]+", "-", name).lower() + "==" + version.split()[0])' | sort; }
"$venv/bin/python" -m pip freeze --exclude-editable | normalise > "$venv/../resolved.txt"
grep -E '^[A-Za-z0-9_.-]+==' requirements/test.txt | normalise > "$venv/../locked.txt"
comm -13 "$venv/../locked.txt" "$venv/../resolved.txt" || true
"$venv/bin/python" -m pytest "$@"
