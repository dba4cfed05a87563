"""Seeded mutations of real files: what a broken upload, a bad export or an attacker sends.

Every case is reproducible from ``(file, kind, seed)``, so a failure names the exact bytes
(``mutate(path.read_bytes(), kind, seed)``) without storing them.
"""

from __future__ import annotations

import random
import re
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

from tests.datafiles import DATA_2D, DATA_3D, DATA_BAD

__all__ = ["KINDS", "Case", "real_files", "mutate", "cases"]

_NUMBER = re.compile(rb"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
_BAD_NUMBERS = (b"nan", b"NaN", b"inf", b"-inf", b"1e308", b"-1e308", b"1e400", b"99999999999999999999", b"-7", b"0",
                b"-0.0", b"1e-320", b"", b"x")


def _flip_bytes(data: bytes, rng: random.Random) -> bytes:
    out = bytearray(data)
    for _ in range(rng.randint(1, 12)):
        i = rng.randrange(len(out))
        out[i] ^= 1 << rng.randrange(8) if rng.random() < 0.7 else rng.randrange(1, 256)
    return bytes(out)


def _truncate(data: bytes, rng: random.Random) -> bytes:
    return data[: rng.randrange(0, len(data))]


def _lines(data: bytes) -> list[bytes]:
    return data.splitlines(keepends=True) or [data]


def _repeat_lines(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    span = lines[i : i + rng.randint(1, 8)]
    return b"".join(lines[:i] + span * rng.randint(2, 50) + lines[i:])


def _delete_lines(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    for _ in range(rng.randint(1, max(1, len(lines) // 20))):
        if len(lines) > 1:
            del lines[rng.randrange(len(lines))]
    return b"".join(lines)


def _bad_numbers(data: bytes, rng: random.Random) -> bytes:
    spans = [m.span() for m in _NUMBER.finditer(data[:2_000_000])]
    if not spans:
        return _flip_bytes(data, rng)
    chosen = sorted(rng.sample(spans, min(len(spans), rng.randint(1, 6))))
    out, last = [], 0
    for a, b in chosen:
        out += [data[last:a], rng.choice(_BAD_NUMBERS)]
        last = b
    out.append(data[last:])
    return b"".join(out)


def _shuffle_lines(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    window = lines[i : i + rng.randint(2, 40)]
    rng.shuffle(window)
    return b"".join(lines[:i] + window + lines[i + len(window) :])


def _binary_floats(data: bytes, rng: random.Random) -> bytes:
    """IEEE specials and huge values written over 4-byte words (binary STL and PLY bodies)."""
    if len(data) < 100:
        return _flip_bytes(data, rng)
    out = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(84, len(out) - 4) & ~3
        out[i : i + 4] = struct.pack("<f", rng.choice([float("nan"), float("inf"), -float("inf"), 3e38, -3e38, 1e-45]))
    if rng.random() < 0.3:  # a triangle count that disagrees with the file length
        out[80:84] = struct.pack("<I", rng.choice([0, 1, 2**31 - 1, 2**32 - 1]))
    return bytes(out)


KINDS: dict[str, Callable[[bytes, random.Random], bytes]] = {
    "flip_bytes": _flip_bytes,
    "truncate": _truncate,
    "repeat_lines": _repeat_lines,
    "delete_lines": _delete_lines,
    "bad_numbers": _bad_numbers,
    "shuffle_lines": _shuffle_lines,
    "binary_floats": _binary_floats,
}
"""Mutation kinds: byte flips, truncation, repeated, deleted and shuffled lines, numbers replaced
by nan/inf/huge/negative/empty values, IEEE specials written into binary bodies."""


@dataclass(frozen=True)
class Case:
    """One mutated file: ``data`` is ``mutate(path.read_bytes(), kind, seed)``."""

    path: Path
    kind: str
    seed: int

    @property
    def id(self) -> str:
        return f"{self.path.name}-{self.kind}-{self.seed}"

    @property
    def data(self) -> bytes:
        return mutate(self.path.read_bytes(), self.kind, self.seed)

    @property
    def planar(self) -> bool:
        return self.path.parent.name == "2d"


def real_files() -> list[Path]:
    """Every real geometry file of the repository (outlines, meshes, refusals)."""
    return sorted(p for folder in (DATA_2D, DATA_3D, DATA_BAD) for p in folder.iterdir() if p.is_file())


def mutate(data: bytes, kind: str, seed: int) -> bytes:
    """The bytes of one mutation, the same for the same arguments on every machine."""
    if not data:
        return data
    return KINDS[kind](data, random.Random(f"{kind}:{seed}:{len(data)}"))


def cases(per_file: int, seed: int = 0) -> Iterator[Case]:
    """``per_file`` cases for every real file, the kinds taken in turn."""
    kinds = list(KINDS)
    for path in real_files():
        for k in range(per_file):
            yield Case(path, kinds[k % len(kinds)], seed * 1_000_003 + k)
