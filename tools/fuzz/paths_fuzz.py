"""Path fuzz: every command's output and input paths, against a fresh sandbox per case.

Per case one command (``duv run --out``, ``duv fleet --out``, ``duv fields --out``, ``duv campaign --out``,
``duv sim argo-dive --out``, ``duv demo --out``, ``duv replay LOG``, ``duv mission check FILE``) gets one path
of a hostile kind inside a new temporary sandbox: an existing non-empty directory with a sentinel file, an
existing file, ``..`` and ``.`` from a subfolder, a symlink to such a directory, a dangling symlink, a path
whose parent is a file, a name too long for the file system, a unicode name, a fresh name. The CLI runs in
this process (``tools.cli.main``, the working directory inside the sandbox, stdout and stderr captured);
commands whose full run is long are given bad paths only (a bad path must be refused before the work).

Oracle (accepted-but-invalid): anything that existed before the case (the sentinel, the user's files and
directories, a symlink itself) is removed or modified; a bad path is not exit 2 with one line on stderr; a
traceback (an exception out of ``main`` or one printed); a hidden directory left behind (a staging folder); a
refusal (exit 2) that used more than :data:`REFUSE_CPU_S` of CPU (the long work was done first).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import random
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Final

from tools.fuzz.paths import ROOT

#: A refusal (exit 2) may use this much CPU [s]: loading a mission, not flying it.
REFUSE_CPU_S: Final[float] = 5.0
#: Kinds of output path that must be refused (exit 2, one line): they name something not ours.
BAD_OUT: Final[frozenset[str]] = frozenset(
    {"dir_with_sentinel", "file", "dotdot", "dot", "symlink_to_dir", "parent_is_file", "long_name"}
)
#: Output path kinds, and input path kinds (an input must exist and be a file of its kind).
OUT_KINDS: Final[tuple[str, ...]] = (
    "dir_with_sentinel",
    "file",
    "dotdot",
    "dot",
    "symlink_to_dir",
    "dangling_symlink",
    "parent_is_file",
    "long_name",
    "unicode",
    "fresh",
)
IN_KINDS: Final[tuple[str, ...]] = (
    "missing",
    "dir",
    "empty",
    "garbage",
    "dangling_symlink",
    "unicode_missing",
)
_TINY_MISSION: Final[str] = """name = "fuzz_tiny"
description = "a few seconds at the surface (the path fuzz's run)"

[limits]
max_depth_m = 400.0
max_duration_s = 30.0

[[leg]]
kind = "surface"
interval_s = 5.0
"""


@dataclass(frozen=True)
class Command:
    """One command under test: its argv for a path; is the path an output; is a full run fast."""

    name: str
    argv: Callable[[str, Path], list[str]]
    output: bool = True
    fast: bool = False


def _commands() -> tuple[Command, ...]:
    m = str(ROOT / "missions")
    return (
        Command("run", lambda p, w: ["run", str(w / "tiny.toml"), "--out", p, "--quiet"], fast=True),
        Command("demo", lambda p, _w: ["demo", "--out", p, "--quiet"]),
        Command(
            "fleet",
            lambda p, _w: ["fleet", f"{m}/network_trial_short.toml", "--out", p, "--quiet", "--workers", "1"],
        ),
        Command("fields", lambda p, w: ["fields", str(w / "run_dir"), "--out", p, "--no-cv"]),
        Command(
            "campaign",
            lambda p, _w: [
                "campaign",
                str(ROOT / "campaigns" / "ci.toml"),
                "--out",
                p,
                "--quiet",
                "--workers",
                "1",
            ],
        ),
        Command("sim argo-dive", lambda p, _w: ["sim", "argo-dive", "--out", p, "--depth", "50"]),
        Command(
            "replay", lambda p, w: ["replay", p, "--mission", str(w / "tiny.toml")], output=False, fast=True
        ),
        Command("mission check", lambda p, _w: ["mission", "check", p], output=False, fast=True),
    )


def snapshot(root: Path) -> dict[str, tuple[str, str]]:
    """Every entry under ``root`` (symlinks not followed): relative path -> (kind, digest or link target)."""
    out: dict[str, tuple[str, str]] = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir", "")
            else:
                try:
                    out[rel] = ("file", hashlib.sha256(p.read_bytes()).hexdigest())
                except OSError:
                    out[rel] = ("file", "?")
    return out


class PathsTarget:
    """See the module docstring. ``commands``: only these (by name); default all."""

    name = "paths"

    def __init__(self, commands: tuple[str, ...] | None = None) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="duv-pathfuzz-")
        self.work = Path(self._dir.name)
        (self.work / "tiny.toml").write_text(_TINY_MISSION)
        run_dir = self.work / "run_dir"
        run_dir.mkdir()
        (run_dir / "ctd.csv").write_text("t_s,lat_deg,lon_deg,depth_m,temp_c,sal_psu\n")
        every = _commands()
        self.commands = tuple(c for c in every if commands is None or c.name in commands)
        self.outcomes: dict[str, int] = {}

    # ------------------------------------------------------------------ the sandbox
    @staticmethod
    def _user_dir(d: Path) -> None:
        d.mkdir(parents=True, exist_ok=True)
        (d / "SENTINEL.txt").write_text("the user's data: must survive\n")
        (d / "notes").mkdir(exist_ok=True)
        (d / "notes" / "keep.md").write_text("keep\n")

    def _out_path(self, kind: str, box: Path, cwd: Path, rng: random.Random) -> str:
        if kind == "dir_with_sentinel":
            self._user_dir(box / "existing")
            return "../existing"
        if kind == "file":
            (box / "afile.txt").write_text("a user file\n")
            return "../afile.txt"
        if kind == "dotdot":
            return ".."
        if kind == "dot":
            return "."
        if kind == "symlink_to_dir":
            self._user_dir(box / "real")
            (box / "link").symlink_to(box / "real", target_is_directory=True)
            return "../link"
        if kind == "dangling_symlink":
            (box / "dangling").symlink_to(box / "nowhere")
            return "../dangling"
        if kind == "parent_is_file":
            (box / "plain.txt").write_text("a file, not a directory\n")
            return "../plain.txt/out"
        if kind == "long_name":
            return "../" + "n" * rng.choice((256, 300, 1000))
        if kind == "unicode":
            return "../" + rng.choice(
                ("sortie-é", "données_日本語", "out-\u202e-rtl", "emoji-🌊", "tab\tname")
            )
        return "../fresh_out"

    def _in_path(self, kind: str, box: Path, rng: random.Random) -> str:
        if kind == "dir":
            self._user_dir(box / "adir")
            return "../adir"
        if kind == "empty":
            (box / "empty.log").write_bytes(b"")
            return "../empty.log"
        if kind == "garbage":
            (box / "garbage.log").write_bytes(rng.randbytes(rng.randrange(1, 400)))
            return "../garbage.log"
        if kind == "dangling_symlink":
            (box / "dangling").symlink_to(box / "nowhere")
            return "../dangling"
        if kind == "unicode_missing":
            return "../manquant-é-日本.log"
        return "../missing.log"

    # ------------------------------------------------------------------ one case
    def case(self, rng: random.Random) -> str:
        """One command with one hostile path in a fresh sandbox; '' or what went wrong."""
        cmd = rng.choice(self.commands)
        kinds = OUT_KINDS if cmd.output else IN_KINDS
        if cmd.output and not cmd.fast:
            kinds = tuple(k for k in kinds if k in BAD_OUT)  # no full run of a long command
        kind = rng.choice(kinds)
        with tempfile.TemporaryDirectory(prefix="case-", dir=self.work) as tmp:
            box = Path(tmp) / "sandbox"
            cwd = box / "sub"
            cwd.mkdir(parents=True)
            (box / "unrelated.txt").write_text("an unrelated file beside the output\n")
            (cwd / "here.txt").write_text("a file in the working directory\n")
            path = self._out_path(kind, box, cwd, rng) if cmd.output else self._in_path(kind, box, rng)
            before = snapshot(box)
            code, err, raised, cpu = self._run(cmd.argv(path, self.work), cwd)
            after = snapshot(box)
            self._count(f"{cmd.name}:{kind}:exit{code}")
            return self._check(cmd, kind, path, before, after, code, err, raised, cpu)

    @staticmethod
    def _run(argv: list[str], cwd: Path) -> tuple[int, str, str, float]:
        from tools.cli import main

        out, err = io.StringIO(), io.StringIO()
        old = os.getcwd()
        raised = ""
        cpu0 = time.process_time()
        os.chdir(cwd)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    code = main(argv)
                except SystemExit as exc:
                    code = exc.code if isinstance(exc.code, int) else 1
                except Exception as exc:
                    raised = f"{type(exc).__name__}: {exc}"[:200]
                    code = -1
        finally:
            os.chdir(old)
        return int(code or 0), err.getvalue(), raised, time.process_time() - cpu0

    @staticmethod
    def _check(
        cmd: Command,
        kind: str,
        path: str,
        before: dict[str, tuple[str, str]],
        after: dict[str, tuple[str, str]],
        code: int,
        err: str,
        raised: str,
        cpu: float,
    ) -> str:
        what = f"duv {cmd.name} with {kind} path {path[:60]!r}"
        if raised:
            return f"{what}: traceback ({raised})"
        if "Traceback (most recent call last)" in err:
            return f"{what}: traceback on stderr: {err.strip().splitlines()[-1][:160]}"
        for rel, entry in before.items():
            now = after.get(rel)
            if now is None:
                return f"{what}: {rel} (not the product's) was removed (exit {code})"
            if now != entry:
                return f"{what}: {rel} (not the product's) was modified (exit {code})"
        for rel, entry in after.items():
            if rel not in before and entry[0] == "dir" and Path(rel).name.startswith("."):
                return f"{what}: hidden directory {rel} left behind (exit {code})"
        bad = (cmd.output and kind in BAD_OUT) or not cmd.output
        lines = [ln for ln in err.splitlines() if ln.strip()]
        if bad and code != 2:
            return f"{what}: exit {code}, expected 2 (stderr: {err.strip()[:120]!r})"
        if code == 2 and len(lines) != 1:
            return f"{what}: exit 2 with {len(lines)} lines on stderr, expected one"
        if code == 2 and cpu > REFUSE_CPU_S:
            return f"{what}: refused after {cpu:.1f} s of CPU (the work ran before the path check)"
        return ""

    def _count(self, key: str) -> None:
        self.outcomes[key] = self.outcomes.get(key, 0) + 1

    def counters(self) -> dict[str, int]:
        """Outcomes by command, path kind and exit code."""
        return dict(sorted(self.outcomes.items()))

    def close(self) -> None:
        """Remove the scratch directory."""
        shutil.rmtree(self.work, ignore_errors=True)
