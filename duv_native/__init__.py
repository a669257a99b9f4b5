"""The native build of the hot modules: loaded when it is present and fresh, else the Python sources run.

``make native`` (part of ``make venv``) compiles the modules of the lockstep's per-step path with mypyc
(:mod:`duv_native.build`) into ``<venv>/duv-native/``, outside the source tree, with a manifest of each
source's SHA-256. Importing this package (every package of ours does, first) puts a finder at the front of
``sys.meta_path`` that loads those extension modules instead of the ``.py`` files, but only when every
compiled source is unchanged since the build: one module compiled and another interpreted would not be the
same program (compiled modules call each other directly), and stale machine code must never run silently.

``DUV_NATIVE``: ``auto`` (default: native when built and fresh, else the sources, with one line on stderr
when the build is stale), ``0`` (always the sources), ``1`` (native or exit 2: for benchmarks and CI).
``DUV_NATIVE_DIR`` overrides the build directory. Both builds give the same bits (tests/test_native.py).

This package imports nothing of ours: it sits below every layer.
"""

from __future__ import annotations

import copyreg
import dataclasses
import hashlib
import json
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from importlib.abc import MetaPathFinder
from importlib.machinery import EXTENSION_SUFFIXES, ExtensionFileLoader, ModuleSpec
from pathlib import Path
from types import ModuleType
from typing import Any

MODE_ENV = "DUV_NATIVE"
DIR_ENV = "DUV_NATIVE_DIR"
MODES = ("auto", "0", "1")
MANIFEST_NAME = "manifest.json"
#: Bumped when the manifest's layout changes; a build of another format is ignored like a missing one.
MANIFEST_FORMAT = 1


@dataclass(frozen=True)
class NativeStatus:
    """What this process runs: the native build or the Python sources, and why."""

    active: bool
    reason: str
    build_dir: str
    modules: tuple[str, ...] = ()


def build_dir() -> Path:
    """Where ``make native`` writes the build: ``$DUV_NATIVE_DIR`` or ``<sys.prefix>/duv-native``."""
    override = os.environ.get(DIR_ENV)
    return Path(override) if override else Path(sys.prefix) / "duv-native"


def source_digest(path: Path) -> str:
    """SHA-256 of a source file, as the manifest records it."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


class _NativeLoader(ExtensionFileLoader):
    """Loads a compiled module, then makes the frozen dataclasses of every compiled module loaded so far
    picklable again (see below). Every one: a compiled module initialises the compiled modules it imports
    itself, without the import system, so only the first of a chain passes through here."""

    def __init__(self, fullname: str, path: str, compiled: frozenset[str]) -> None:
        super().__init__(fullname, path)
        self._compiled = compiled

    def exec_module(self, module: ModuleType) -> None:
        super().exec_module(module)
        for name in self._compiled - _PICKLING_FIXED:
            loaded = sys.modules.get(name)
            if loaded is not None:
                _fix_frozen_pickling(loaded)
                _PICKLING_FIXED.add(name)


_PICKLING_FIXED: set[str] = set()


def _fix_frozen_pickling(module: ModuleType) -> None:
    for obj in list(vars(module).values()):
        if (
            isinstance(obj, type)
            and obj.__module__ == module.__name__
            and dataclasses.is_dataclass(obj)
            and obj.__dataclass_params__.frozen  # type: ignore[attr-defined]
        ):
            copyreg.pickle(obj, _reduce_frozen)


# A compiled frozen dataclass pickles, but mypyc's unpickling sets each field through the class's
# __setattr__, which a frozen dataclass forbids (Dask ships fleets' and campaigns' configurations so).
# These pickle it as its class and fields and restore it with object.__setattr__, as dataclasses' own
# __init__ does for a frozen class.
def _reduce_frozen(obj: Any) -> tuple[Any, ...]:
    fields = tuple((f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj))
    return _rebuild_frozen, (type(obj), fields)


def _rebuild_frozen(cls: type[Any], fields: tuple[tuple[str, Any], ...]) -> Any:
    obj = cls.__new__(cls)  # type: ignore[call-overload]  # a native class has its own __new__
    for name, value in fields:
        object.__setattr__(obj, name, value)
    return obj


class _NativeFinder(MetaPathFinder):
    """Finds the compiled modules (and mypyc's shared library) of a fresh build; nothing else."""

    def __init__(self, files: dict[str, str]) -> None:
        self._files = files
        self._compiled = frozenset(files)

    def find_spec(
        self, fullname: str, path: Sequence[str] | None = None, target: ModuleType | None = None
    ) -> ModuleSpec | None:
        so = self._files.get(fullname)
        if so is None:
            return None
        return ModuleSpec(fullname, _NativeLoader(fullname, so, self._compiled), origin=so)


def _check(root: Path) -> tuple[str, dict[str, str]]:
    """("", name -> extension file) for a usable build at ``root``, else (why not, {})."""
    manifest_path = root / MANIFEST_NAME
    try:
        manifest = json.loads(manifest_path.read_text())
    except FileNotFoundError:
        return "not built (make native)", {}
    except (OSError, ValueError) as exc:
        return f"{manifest_path}: unreadable ({exc})", {}
    if manifest.get("format") != MANIFEST_FORMAT:
        return f"{manifest_path}: format {manifest.get('format')!r}, expected {MANIFEST_FORMAT}", {}
    if (
        manifest.get("cache_tag") != sys.implementation.cache_tag
        or manifest.get("suffix") not in EXTENSION_SUFFIXES
    ):
        return f"built for {manifest.get('cache_tag')}, this is {sys.implementation.cache_tag}", {}
    files: dict[str, str] = {}
    for name, entry in manifest["modules"].items():
        source = Path(entry["source"])
        try:
            fresh = source_digest(source) == entry["sha256"]
        except OSError:
            fresh = False
        if not fresh:
            return f"stale: {source} changed since the build (make native)", {}
        files[name] = str(root / entry["file"])
    for name, file in manifest["shared"].items():
        files[name] = str(root / file)
    missing = [f for f in files.values() if not Path(f).is_file()]
    if missing:
        return f"incomplete: {missing[0]} is missing (make native)", {}
    return "", files


def _install() -> NativeStatus:
    mode = os.environ.get(MODE_ENV, "auto")
    root = build_dir()
    if mode not in MODES:
        sys.stderr.write(f"{MODE_ENV}: must be one of {', '.join(MODES)}, not {mode!r}\n")
        raise SystemExit(2)
    if mode == "0":
        return NativeStatus(False, f"{MODE_ENV}=0", str(root))
    why, files = _check(root)
    if why:
        if mode == "1":
            sys.stderr.write(f"{MODE_ENV}=1: no native build to run: {why}\n")
            raise SystemExit(2)
        if why.startswith("stale"):
            sys.stderr.write(f"duv: running the Python sources; the native build is {why}\n")
        return NativeStatus(False, why, str(root))
    sys.meta_path.insert(0, _NativeFinder(files))
    modules = tuple(sorted(n for n in files if "." in n))
    return NativeStatus(True, "built and fresh", str(root), modules)


#: Decided once per process, at the first import of any package of ours.
STATUS: NativeStatus = _install()
