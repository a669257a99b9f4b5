"""The field names of a slotted class, the same whether the native build compiled it or not.

Classes whose field names are iterated (snapshots, copies, counters, zeroing in ``__init__``) declare them
once, as a literal ``__slots__`` in the class body, and read them back through :func:`slot_names`. An
interpreted class keeps ``__slots__``; a class compiled by mypyc has none (its attributes are C struct
fields) but carries ``__mypyc_attrs__``, the attribute names in declaration order. This is the one place that
knows the difference (docs/architecture.md, "What the sources do for the build"); tests/test_slot_names.py
checks that both give the class body's ``__slots__``, name for name.

Like the rest of this package it imports nothing of ours, so every layer may use it.
"""

from __future__ import annotations

__all__ = ["slot_names"]


def slot_names(cls: type) -> tuple[str, ...]:
    """The names of ``cls``'s own slots, in the order its ``__slots__`` declares them.

    For a class compiled by the native build: its ``__mypyc_attrs__`` (mypyc lists every attribute of the
    class and its compiled bases, so use it on classes with no slotted base). Interpreted: its ``__slots__``.
    TypeError when ``cls`` has neither.
    """
    attrs = vars(cls)
    names = attrs.get("__mypyc_attrs__")
    if names is None:
        names = attrs.get("__slots__")
    if names is None:
        raise TypeError(f"{cls.__qualname__} declares no __slots__ (slot_names needs a slotted class)")
    if isinstance(names, str):  # __slots__ = "x" declares one slot
        return (names,)
    return tuple(str(name) for name in names)
