"""The code blocks of README.md and docs/*.md are tests, so that none goes stale.

Every ``bash`` or ``python`` block is preceded by a marker saying how it is checked:

``<!-- block: run -->``
    A command-line session: each command runs (in a scratch folder that sees ``tests/`` and
    ``examples/``) and must succeed.
``<!-- block: session -->``
    A session against a running service (curl or Python): it runs against a real
    ``caging serve`` on a free port, ``http://127.0.0.1:8000`` rewritten to it and
    ``caging serve &`` left out.
``<!-- block: synopsis (why) -->``
    Not run (placeholder file names, a container engine, minutes of benchmark); every
    ``caging ...`` line in it must still parse with the real command line.

Expected output is written as comment lines right after a command (bash) or as a comment after
a ``print(...)`` (python); each must match a line of that command's output, ``...`` standing for
anything. Comments at the end of a command line are prose.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from caging_cli.main import build_parser, join_negative_values

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
DOC_URL = "http://127.0.0.1:8000"
FENCE = re.compile(r"(?:<!-- block: (?P<how>\w+)(?: \((?P<why>[^)]*)\))? -->\n)?```(?P<lang>bash|python)\n(?P<code>.*?)\n```", re.S)


@dataclass(frozen=True)
class Block:
    page: str
    line: int
    how: str | None
    lang: str
    code: str

    def __str__(self) -> str:
        return f"{self.page}:{self.line}"


def _blocks() -> list[Block]:
    out = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start("lang")) + 1
            out.append(Block(page.relative_to(ROOT).as_posix(), line, m["how"], m["lang"], m["code"]))
    return out


BLOCKS = _blocks()


def _pattern(expected: str) -> re.Pattern[str]:
    return re.compile(".*".join(re.escape(part) for part in expected.strip().split("...")))


def _bash_steps(code: str) -> list[tuple[str, list[str]]]:
    """(command, expected output lines) for each command of a bash block, continuations joined."""
    steps: list[tuple[str, list[str]]] = []
    pending = ""
    for raw in code.splitlines():
        if not pending and raw.startswith("#"):
            if steps:
                steps[-1][1].append(raw[1:].strip())
            continue
        pending += raw[:-1] + " " if raw.endswith("\\") else raw
        if not raw.endswith("\\"):
            steps.append((pending, []))
            pending = ""
    return steps


def _caging_argv(command: str) -> list[str] | None:
    """The arguments of the ``caging`` invocation in a shell line (env assignments, pipes skipped)."""
    tail = command.split("|")[-1]
    words = shlex.split(tail, comments=True)
    while words and re.match(r"^[A-Z_]+=", words[0]):
        words.pop(0)
    if not words or words[0] != "caging":
        return None
    return [w for w in words[1:] if w != "&"]


def _check_outputs(block: Block, steps: list[tuple[str, list[str]]], outputs: list[str]) -> None:
    for (command, expected), out in zip(steps, outputs, strict=True):
        lines = out.splitlines()
        for want in expected:
            pat = _pattern(want)
            assert any(pat.fullmatch(line.strip()) for line in lines), (
                f"{block}: `{command[:80]}` printed no line like {want!r}; it printed:\n{out[-2000:]}"
            )


def _run_bash(block: Block, cwd: Path, url: str | None) -> None:
    steps = _bash_steps(block.code)
    if url is not None:
        steps = [(c.replace(DOC_URL, url), e) for c, e in steps if not re.match(r"^caging serve\b.*&", c)]
    script = "set -euo pipefail\n" + "".join(f"echo '@@step {i}'\n{c}\n" for i, (c, _) in enumerate(steps))
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    proc = subprocess.run(["bash", "-c", script], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{block}: exit {proc.returncode}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    outputs = re.split(r"^@@step \d+\n", proc.stdout, flags=re.M)[1:]
    _check_outputs(block, steps, outputs)


def _run_python(block: Block, cwd: Path, url: str) -> None:
    code = block.code.replace(DOC_URL, url)
    expected = [m.group(1) for m in re.finditer(r"^\s*print\(.*\)\s+# (.*)$", code, flags=re.M)]
    buf = io.StringIO()
    old = Path.cwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(buf):
            exec(compile(code, str(block), "exec"), {"__name__": "__doc_block__"})
    finally:
        os.chdir(old)
    printed = buf.getvalue().splitlines()
    assert len(printed) == len(expected), f"{block}: printed {printed}, the block promises {expected}"
    for got, want in zip(printed, expected):
        assert _pattern(want).fullmatch(got.strip()), f"{block}: printed {got!r}, the block promises {want!r}"


@pytest.fixture()
def scratch(tmp_path: Path) -> Path:
    for name in ("tests", "examples"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


@pytest.fixture()
def service(tmp_path_factory: pytest.TempPathFactory):
    """A new embedded service per session, as a reader starting from the page would have."""
    from tests.e2e.procs import Api

    root = tmp_path_factory.mktemp("docs-service")
    env = {"CAGING_DATABASE_URL": f"sqlite:///{root / 'jobs.sqlite'}", "CAGING_CACHE_URL": str(root / "cache"),
           "CAGING_WORKERS": "1"}
    api = Api(env, root / "api.log").start()
    try:
        yield api.url
    finally:
        api.stop()


def test_every_block_says_how_it_is_checked() -> None:
    unmarked = [str(b) for b in BLOCKS if b.how not in ("run", "session", "synopsis")]
    assert unmarked == [], f"code blocks with no <!-- block: run|session|synopsis (why) --> marker: {unmarked}"
    assert {b.how for b in BLOCKS} == {"run", "session", "synopsis"}


def test_the_expected_output_reader() -> None:
    steps = _bash_steps("a \\\n  b\n# out ... 1\n# two\nc   # prose\n")
    assert steps == [("a    b", ["out ... 1", "two"]), ("c   # prose", [])]
    assert _pattern("x (1) ... z").fullmatch("x (1) any y z") and not _pattern("x ... z").fullmatch("x y")
    assert _caging_argv("CAGING_API_KEYS='a:b' caging serve &") == ["serve"]
    assert _caging_argv('echo -n "$K" | caging hash-key acme --stdin   # note') == ["hash-key", "acme", "--stdin"]


@pytest.mark.parametrize("block", [b for b in BLOCKS if b.lang == "bash"], ids=str)
def test_every_caging_line_parses(block: Block) -> None:
    parser = build_parser()
    for command, _ in _bash_steps(block.code):
        argv = _caging_argv(command)
        if argv is None:
            continue
        with contextlib.redirect_stderr(io.StringIO()) as err:
            try:
                parser.parse_args(join_negative_values(argv))
            except SystemExit as exc:
                pytest.fail(f"{block}: `caging {' '.join(argv)}` does not parse ({exc.code}): {err.getvalue()}")


@pytest.mark.parametrize("block", [b for b in BLOCKS if b.how == "run"], ids=str)
def test_run_blocks_run(block: Block, scratch: Path) -> None:
    assert block.lang == "bash"
    _run_bash(block, scratch, None)


@pytest.mark.parametrize("block", [b for b in BLOCKS if b.how == "session"], ids=str)
def test_session_blocks_run_against_a_live_service(block: Block, scratch: Path, service: str) -> None:
    if block.lang == "bash":
        _run_bash(block, scratch, service)
    else:
        _run_python(block, scratch, service)
