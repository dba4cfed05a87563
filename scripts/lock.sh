#!/usr/bin/env bash
# Refresh the dependency locks from pyproject.toml (exact versions and hashes, every platform).
#
#   bash scripts/lock.sh            # keep locked versions where pyproject still allows them
#   bash scripts/lock.sh --upgrade  # move every package to the newest version allowed
#
# uv's resolver writes pip-compatible files, so installing from a lock needs only pip:
#   requirements/service.txt  the service (pyproject's dependencies): README, Dockerfile
#   requirements/test.txt     the service and the test extra: README's test command, .ci/run
#   requirements/dev.txt      the above plus the docs and lint extras: .ci/run's docs build and lint
# The uv version is pinned here so that two people refreshing the lock get the same file format.
set -euo pipefail
cd "$(dirname "$0")/.."
UV_VERSION=0.13.15
uv_bin="$(command -v uv || true)"
if [[ -z "$uv_bin" || "$("$uv_bin" --version | cut -d' ' -f2)" != "$UV_VERSION" ]]; then
    tool_dir="${TMPDIR:-/tmp}/caging-uv-$UV_VERSION"
    [[ -x "$tool_dir/bin/uv" ]] || { python3 -m venv "$tool_dir" && "$tool_dir/bin/python" -m pip install -q "uv==$UV_VERSION"; }
    uv_bin="$tool_dir/bin/uv"
fi
# uv reads the system trust store only when asked; pip here already uses it.
export SSL_CERT_FILE="${SSL_CERT_FILE:-${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}}"
common=(--universal --python-version 3.11 --generate-hashes --quiet "$@")
"$uv_bin" pip compile pyproject.toml "${common[@]}" -o requirements/service.txt
"$uv_bin" pip compile pyproject.toml --extra test "${common[@]}" -o requirements/test.txt
# A first dev lock starts from the test lock's versions (uv keeps an output file's pins where it can).
[[ -f requirements/dev.txt ]] || cp requirements/test.txt requirements/dev.txt
"$uv_bin" pip compile pyproject.toml --extra test --extra docs --extra lint "${common[@]}" -o requirements/dev.txt
echo "locks written: requirements/service.txt requirements/test.txt requirements/dev.txt"
