"""duv_native.slots.slot_names: a class's slot names, the same compiled and interpreted.

The classes whose field names are iterated declare them once, as a literal ``__slots__`` in the class body
(docs/architecture.md, "What the sources do for the build"). Interpreted, ``slot_names`` reads that
``__slots__``; compiled by the native build, the class has no ``__slots__`` and ``slot_names`` reads mypyc's
``__mypyc_attrs__``. Both must give the class body's tuple, name for name and in order: checked here in this
process (whichever build it runs) and, where a native build is present, in a process that runs it.
"""

from __future__ import annotations

import ast
import importlib
import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

import duv_native
from duv_native import build as native_build
from duv_native.slots import slot_names

ROOT = Path(__file__).resolve().parents[1]

#: Every class whose slot names are read through slot_names (module, class).
SLOTTED: tuple[tuple[str, str], ...] = (
    ("firmware_py.core.inputs", "SensorInputs"),
    ("firmware_py.core.flight", "HousekeepingSnapshot"),
    ("firmware_py.control.types", "NavState"),
    ("firmware_py.control.types", "Setpoint"),
    ("firmware_py.mavlink.counters", "EndpointCounters"),
    ("sim.ocean_sample", "OceanSample"),
    ("sim.sensors", "SensorReadings"),
    ("sim.truth", "Truth"),
)


def _source_slots(module: str, cls: str) -> tuple[str, ...]:
    """The ``__slots__`` tuple written in the class body of ``module.cls`` (read from the source)."""
    path = ROOT.joinpath(*module.split(".")).with_suffix(".py")
    tree = ast.parse(path.read_text())
    (node,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls]
    for stmt in node.body:
        if isinstance(stmt, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__slots__" for t in stmt.targets
        ):
            value = ast.literal_eval(stmt.value)  # ValueError unless a literal
            return tuple(value)
    raise AssertionError(f"{module}.{cls} has no __slots__ in its body")


def _slot_names_of_every_class() -> dict[str, list[str]]:
    out = {}
    for module, cls in SLOTTED:
        out[f"{module}.{cls}"] = list(slot_names(getattr(importlib.import_module(module), cls)))
    return out


@pytest.mark.parametrize(("module", "cls"), SLOTTED, ids=[c for _, c in SLOTTED])
def test_slot_names_is_the_class_bodys_slots(module: str, cls: str) -> None:
    """In this process (interpreted or compiled), slot_names gives the literal __slots__ in order; every
    name is an attribute a fresh instance has (so __init__'s loop over them filled each one)."""
    expected = _source_slots(module, cls)
    klass = getattr(importlib.import_module(module), cls)
    assert slot_names(klass) == expected
    assert len(expected) == len(set(expected)) > 1
    obj = klass()
    assert all(hasattr(obj, name) for name in expected)


def test_interpreted_classes_read_slots_and_compiled_ones_mypyc_attrs() -> None:
    """The two branches, on classes made here: ``__slots__`` when it is there, ``__mypyc_attrs__`` first
    when that is (what a compiled class carries instead), one string as one slot, TypeError otherwise."""

    class Plain:
        __slots__ = ("b", "a")

    class One:
        __slots__ = "only"

    compiled_like = type("CompiledLike", (), {"__mypyc_attrs__": ("x", "y")})
    assert slot_names(Plain) == ("b", "a")
    assert slot_names(One) == ("only",)
    assert slot_names(compiled_like) == ("x", "y")
    with pytest.raises(TypeError, match="Unslotted declares no __slots__"):
        slot_names(type("Unslotted", (), {}))


def test_the_slotted_classes_are_the_compiled_ones_using_slot_names() -> None:
    """SLOTTED is complete: every compiled module calling slot_names is listed here, and no compiled class
    takes its __slots__ from a module-level name any more (the old workaround) except SensorFaults, whose
    slots are the sensor names of sim.sensors.SENSOR_NAMES (a domain tuple it iterates as such)."""
    users = set()
    named_slots = []
    for src in native_build.MODULES:
        tree = ast.parse((ROOT / src).read_text())
        module = native_build.module_name(src)
        if any(isinstance(n, ast.Name) and n.id == "slot_names" for n in ast.walk(tree)):
            users.add(module)
        for cdef in [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)]:
            for stmt in cdef.body:
                if (
                    isinstance(stmt, ast.Assign)
                    and any(isinstance(t, ast.Name) and t.id == "__slots__" for t in stmt.targets)
                    and isinstance(stmt.value, ast.Name)
                ):
                    named_slots.append(f"{module}.{cdef.name} = {stmt.value.id}")
    assert users == {m for m, _ in SLOTTED}
    assert named_slots == ["sim.sensors.SensorFaults = SENSOR_NAMES"]


def test_the_public_field_tuples_are_slot_names() -> None:
    from firmware_py.core.inputs import SENSOR_INPUT_FIELDS, SensorInputs
    from sim.sensors import READING_FIELDS, SensorReadings

    assert _source_slots("firmware_py.core.inputs", "SensorInputs") == SENSOR_INPUT_FIELDS
    assert slot_names(SensorInputs) == SENSOR_INPUT_FIELDS
    assert READING_FIELDS == _source_slots("sim.sensors", "SensorReadings") == slot_names(SensorReadings)


def test_lockstep_error_is_an_exception_that_pickles() -> None:
    """LockstepError lives in hil/harness.py (compiled): an Exception that keeps its message and pickles
    (a campaign's worker may send it back)."""
    from hil.harness import LockstepError

    err = LockstepError("lockstep: no STEP_DONE from the safety node, step 3 (t = 0.3 s)")
    assert isinstance(err, Exception)
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is LockstepError and str(back) == str(err)
    # as Dask's workers send it back: tblib's reducer (it read the missing __dict__ of the compiled class)
    pickling_support = pytest.importorskip("tblib.pickling_support")
    fn, args, *_ = pickling_support.pickle_exception(err)
    assert str(fn(*args)) == str(err)
    with pytest.raises(LockstepError, match="step 3"):
        raise err


_NATIVE_PROBE = """
import importlib, json, pickle, duv_native
from duv_native.slots import slot_names
from hil.harness import LockstepError
out = {"active": duv_native.STATUS.active, "classes": {}}
for module, cls in %r:
    k = getattr(importlib.import_module(module), cls)
    out["classes"][module + "." + cls] = {
        "file": importlib.import_module(module).__file__,
        "has_slots": "__slots__" in vars(k),
        "mypyc_attrs": list(vars(k).get("__mypyc_attrs__", ())),
        "slot_names": list(slot_names(k)),
    }
err = pickle.loads(pickle.dumps(LockstepError("x")))
out["lockstep_error"] = [type(err).__name__, str(err), importlib.import_module("hil.harness").__file__]
print(json.dumps(out))
"""


def test_under_the_native_build_slot_names_reads_mypyc_attrs() -> None:
    """Where a native build of this tree is loaded: each class is compiled (no __slots__), and its
    __mypyc_attrs__, which slot_names returns, is the class body's __slots__, in order."""
    done = subprocess.run(
        [sys.executable, "-c", _NATIVE_PROBE % (SLOTTED,)],
        cwd=ROOT,
        env={**os.environ, "DUV_NATIVE": "auto"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    probe = json.loads(done.stdout)
    if not probe["active"]:
        pytest.skip(f"no fresh native build here ({duv_native.build_dir()}); the Python path is tested above")
    for module, cls in SLOTTED:
        got = probe["classes"][f"{module}.{cls}"]
        expected = list(_source_slots(module, cls))
        assert got["file"].endswith(".so"), got
        assert got["has_slots"] is False
        assert got["mypyc_attrs"] == expected
        assert got["slot_names"] == expected
    name, text, harness_file = probe["lockstep_error"]
    assert (name, text) == ("LockstepError", "x") and harness_file.endswith(".so")
