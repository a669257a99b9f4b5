"""File fuzz target: mutated missions, scenarios, parameter files, plant sets, key files, signing stores and
onboard logs through the real readers.

Per case one stock file is mutated (bytes flipped, inserted, deleted, truncated; a line duplicated; invalid
UTF-8; a number replaced by ``nan``, ``inf``, ``1e999`` or a huge one; a value nested hundreds of levels deep;
a very long string), written to a scratch directory and read with the loader of its kind. Onboard logs are
also built record by record with valid CRCs and random contents (NaN times, impossible modes).

Oracle: the reader returns or raises :class:`~userinput.errors.ConfigError` whose message is one line of
bounded length (anything else is a crash); a file it accepts holds no NaN or infinity (TOML can spell them:
``nan``, ``inf``; accepting one is an accepted-but-invalid file); an onboard log's resume point has finite,
non-negative times and a real mode.
"""

from __future__ import annotations

import dataclasses
import io
import math
import random
import tempfile
from collections.abc import Callable
from pathlib import Path

from firmware_py.core.events import EventRing
from firmware_py.core.onboard_log import OnboardLog, last_progress, read_records
from firmware_py.core.params import ParamStore, all_defs
from firmware_py.mavlink.signing_storage import SigningStore
from hil.scenario import load_scenario
from protocol.enums import DuvMode
from protocol.mavlink.signing import format_key, load_key
from sim.parameters import load_params
from tools.fuzz.paths import ROOT
from tools.run_mission import load_mission_file
from userinput.errors import MAX_PART_CHARS, ConfigError
from userinput.toml_file import read_toml

_TOKENS = (
    b"nan",
    b"inf",
    b"-inf",
    b"1e999",
    b"-0",
    b"1" * 400,
    b"0x7fffffffffffffff",
    b"true",
    b'"x"',
    b"[]",
)


def _params_text() -> bytes:
    lines = ["[params]"] + [f"{d.name} = {d.default!r}" for d in all_defs()]
    return ("\n".join(lines) + "\n").encode()


def _store_text() -> bytes:
    return b"own 123456789\nstream 0 255 190 123456700\nstream 1 255 190 5\nend 2\n"


class FilesTarget:
    """See the module docstring."""

    name = "files"

    def __init__(self) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="duv-fuzz-")
        self.dir = Path(self._dir.name)
        self.outcomes: dict[str, int] = {}
        sources: list[tuple[str, bytes, Callable[[Path], object]]] = []
        for p in sorted((ROOT / "missions").glob("*.toml")):
            # as duv run and duv mission check read it: checks' signals and [plant]/[ocean] tables too
            sources.append(("mission", p.read_bytes(), lambda path: load_mission_file(str(path))))
        for p in sorted((ROOT / "scenarios").glob("*.toml")):
            sources.append(("scenario", p.read_bytes(), load_scenario))
        for p in sorted((ROOT / "sim" / "data").glob("*.toml")):
            sources.append(("plant", p.read_bytes(), lambda path: load_params(str(path))))
        sources.append(("params", _params_text(), lambda path: ParamStore().load_toml(path)))
        sources.append(("key", format_key(bytes(range(32))).encode(), load_key))
        sources.append(("signing_store", _store_text(), lambda path: SigningStore(path).load()))
        self.sources = sources
        self._log = self._stock_log()

    @staticmethod
    def _stock_log() -> bytes:
        buf = io.BytesIO()
        log = OnboardLog(buf, EventRing())
        log.boot(0.0, 1)
        for k in range(20):
            log.ctd(k * 2.0, 4.5, 12.0, 10.0 + k, 9.9 + k)
            log.event(k * 2.0, 1, 1.0, 2.0)
            log.progress(k * 2.0, k * 2.0, k % 3, k, int(DuvMode.ARGO_DESCENT), 1.0, 1)
        return buf.getvalue()

    # ------------------------------------------------------------------ mutations
    @staticmethod
    def _mutate(rng: random.Random, data: bytes) -> bytes:
        b = bytearray(data)
        for _ in range(rng.randrange(1, 4)):
            op = rng.randrange(9)
            n = len(b)
            i = rng.randrange(n + 1)
            if op == 0 and n:
                b[rng.randrange(n)] = rng.randrange(256)
            elif op == 1:
                b[i:i] = rng.randbytes(rng.randrange(1, 8))
            elif op == 2 and n:
                del b[i : i + rng.randrange(1, 40)]
            elif op == 3:
                del b[i:]
            elif op == 4:
                lines = bytes(b).split(b"\n")
                j = rng.randrange(len(lines))
                lines.insert(j, lines[j])
                b = bytearray(b"\n".join(lines))
            elif op == 5:
                b[i:i] = rng.choice((b"\xff", b"\xc3", b"\xed\xa0\x80", b"\x00"))
            elif op == 6:  # a number token replaced
                digits = [k for k in range(n) if 48 <= b[k] <= 57]
                if digits:
                    k = rng.choice(digits)
                    b[k : k + 1] = rng.choice(_TOKENS)
            elif op == 7:  # a value nested deep
                depth = rng.choice((30, 40, 400, 5000))
                line = b"\nzz = " + b"[" * depth + b"1" + b"]" * depth + b"\n"
                b[i:i] = line
            else:
                b[i:i] = b'"' + b"A" * rng.choice((1000, 100_000)) + b'"'
        return bytes(b)

    def _random_log(self, rng: random.Random) -> bytes:
        if rng.random() < 0.5:
            return self._mutate(rng, self._log)
        buf = io.BytesIO()
        log = OnboardLog(buf, EventRing())
        vals = (math.nan, math.inf, -1.0, 0.0, 1e300, 5.0)
        for _ in range(rng.randrange(1, 6)):
            log.progress(
                rng.choice(vals),
                rng.choice(vals),
                rng.randrange(65536),
                rng.randrange(65536),
                rng.randrange(256),
                rng.choice(vals),
                rng.randrange(256),
            )
        return self._log + buf.getvalue()

    # ------------------------------------------------------------------ one case
    def case(self, rng: random.Random) -> str:
        """One mutated file through its reader; '' or what was wrongly accepted."""
        if rng.random() < 0.15:
            return self._log_case(rng)
        kind, data, loader = rng.choice(self.sources)
        path = self.dir / f"{kind}.toml"
        path.write_bytes(self._mutate(rng, data))
        try:
            loader(path)
        except ConfigError as exc:
            self._count(f"{kind}_refused")
            text = str(exc)
            limit = len(str(path)) + 2 * MAX_PART_CHARS + 40
            if "\n" in text or len(text) > limit:
                return f"{kind}: error message of {len(text)} chars / {text.count(chr(10)) + 1} lines"
            return ""
        self._count(f"{kind}_loaded")
        if kind in ("key", "signing_store"):
            return ""
        # NaN is how the loaders say "not set" (a leg without a time limit): only a NaN or infinity that
        # came from the file itself, and was accepted, is a finding
        bad = _non_finite(read_toml(path))
        return f"{kind}: loaded with {bad} from the file" if bad else ""

    def _log_case(self, rng: random.Random) -> str:
        records, _skipped = read_records(self._random_log(rng))
        progress = last_progress(records)
        self._count("log_read")
        if progress is None:
            return ""
        times = (progress.t_s, progress.mission_elapsed_s, progress.leg_elapsed_s)
        if not all(math.isfinite(t) and t >= 0.0 for t in times) or not 0 <= progress.mode < len(DuvMode):
            return f"log: resume point {progress}"
        return ""

    def _count(self, key: str) -> None:
        self.outcomes[key] = self.outcomes.get(key, 0) + 1

    def counters(self) -> dict[str, int]:
        """Files loaded and refused, per kind."""
        return dict(sorted(self.outcomes.items()))


def _non_finite(value: object, path: str = "", depth: int = 0) -> str:
    """The path of the first NaN or infinity in a loaded object ('' when there is none)."""
    if depth > 12:
        return ""
    if isinstance(value, float):
        return "" if math.isfinite(value) else f"{path or 'value'} = {value}"
    if isinstance(value, dict):
        items: list[tuple[str, object]] = [(str(k), v) for k, v in value.items()]
    elif isinstance(value, list | tuple):
        items = [(str(i), v) for i, v in enumerate(value)]
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        items = [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)]
    else:
        return ""
    for key, child in items:
        found = _non_finite(child, f"{path}.{key}" if path else key, depth + 1)
        if found:
            return found
    return ""
