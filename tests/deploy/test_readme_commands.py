"""The README's two commands are what CI runs, and they install from the locks.

The promise is "on a fresh machine two commands do all the set-up"; ``.ci/run`` keeps it by
running the test command word for word in a new virtual environment. These tests keep the
README, ``.ci/run``, the Dockerfile and the locks from drifting apart.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _two_commands() -> tuple[str, str]:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Two commands", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```bash\n(.*?)\n```", section, flags=re.S)
    assert len(blocks) == 2, f"expected two command blocks in 'Two commands', found {len(blocks)}"
    serve, test = (b.strip() for b in blocks)
    assert "\n" not in serve and "\n" not in test, "each of the two commands is one line"
    return serve, test


def _locked_names(lock: Path) -> set[str]:
    names = set()
    for line in lock.read_text(encoding="utf-8").splitlines():
        m = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==", line)
        if m:
            names.add(re.sub(r"[-_.]+", "-", m.group(1)).lower())
    return names


def _pins(lock: Path) -> dict[str, str]:
    return dict(re.findall(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+)", lock.read_text(encoding="utf-8"), flags=re.M))


def _requirement_name(spec: str) -> str:
    name = re.match(r"^[A-Za-z0-9][A-Za-z0-9._-]*", spec).group(0)
    return re.sub(r"[-_.]+", "-", name).lower()


def test_ci_runs_the_readme_test_command_word_for_word() -> None:
    _, test = _two_commands()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    last = [line for line in ci.splitlines() if line.strip() and not line.startswith("#")][-1]
    assert last.strip() == test
    assert "rm -rf .venv" in ci, ".ci/run must start from a new virtual environment every run"


def test_both_commands_make_a_virtual_environment_and_install_from_a_lock() -> None:
    serve, test = _two_commands()
    for command, lock in ((serve, "requirements/service.txt"), (test, "requirements/test.txt")):
        assert command.startswith("python3 -m venv .venv && . .venv/bin/activate && ")
        assert f"python -m pip install -r {lock} && python -m pip install --no-deps -e ." in command
    assert serve.endswith("caging serve") and test.endswith("python -m pytest")


def test_locks_cover_every_declared_dependency_with_hashes() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    runtime = {_requirement_name(s) for s in project["dependencies"]}
    extras = project["optional-dependencies"]
    tests = {_requirement_name(s) for s in extras["test"]}
    tools = {_requirement_name(s) for s in extras["docs"] + extras["lint"]}
    service_lock = ROOT / "requirements" / "service.txt"
    test_lock = ROOT / "requirements" / "test.txt"
    dev_lock = ROOT / "requirements" / "dev.txt"
    assert runtime <= _locked_names(service_lock), runtime - _locked_names(service_lock)
    assert runtime | tests <= _locked_names(test_lock), (runtime | tests) - _locked_names(test_lock)
    assert runtime | tests | tools <= _locked_names(dev_lock), (runtime | tests | tools) - _locked_names(dev_lock)
    for lock in (service_lock, test_lock, dev_lock):
        text = lock.read_text(encoding="utf-8")
        pins = len(re.findall(r"^[A-Za-z0-9][A-Za-z0-9._-]*==", text, flags=re.M))
        entries = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 2)[2])
        unhashed = [e.split()[0] for e in entries if "==" in e and "--hash=sha256:" not in e]
        assert pins > 0 and not unhashed, f"{lock.name}: pins without hashes: {unhashed}"


def test_ci_lints_type_checks_and_builds_the_docs_from_the_dev_lock() -> None:
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()]
    assert any("pip install -r requirements/dev.txt" in line for line in ci)
    for step in ("ruff check .", "ruff format --check .", "mypy"):
        assert step in ci, step
    assert any(line.startswith("mkdocs build --strict") for line in ci)


def test_the_dev_lock_pins_the_test_locks_versions() -> None:
    # Lint and types look at the same library versions the tests run against.
    test, dev = _pins(ROOT / "requirements" / "test.txt"), _pins(ROOT / "requirements" / "dev.txt")
    assert {k: (v, dev.get(k)) for k, v in test.items() if dev.get(k) != v} == {}


def test_dockerfile_installs_from_the_service_lock() -> None:
    dockerfile = (ROOT / "Dockerfile").read_text(encoding="utf-8")
    assert "--require-hashes -r requirements/service.txt" in dockerfile
    assert "!requirements/service.txt" in (ROOT / ".dockerignore").read_text(encoding="utf-8")
