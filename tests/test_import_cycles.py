"""No import circles among the repository's modules (issue 31, item 6).

The graph is grimp's (the library import-linter builds its contracts on): every ``import`` statement counts,
also one inside a function or under ``if TYPE_CHECKING`` — a local import only hides a circle, it does not
remove it (firmware_py/core/events.py's text formatter once imported the modes module that imports the event
ring;
the formatter now lives in firmware_py/events_text.py, which the core never imports). A circle is a strongly
connected set of two or more modules; each is named with one concrete loop through it.
"""

from __future__ import annotations

import sys

import grimp
import pytest

ROOT_PACKAGES = ("firmware_py", "sim", "protocol", "hil", "tools", "userinput", "duv_native")

#: Circles still allowed, each a sorted tuple of its modules, with the reason. Empty it as they go.
ALLOWED: dict[tuple[str, ...], str] = {
    # tools/fields belongs to another wave-4 change (the field exports); it is to be split there.
    ("tools.fields.isosurfaces", "tools.fields.plots"): "owned by the tools/fields rework (issue 31 item 6)",
}


def cycles(graph: grimp.ImportGraph) -> list[tuple[str, ...]]:
    """The strongly connected sets of two or more modules (Tarjan), each sorted; sorted themselves."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[tuple[str, ...]] = []
    counter = 0

    def visit(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.find_modules_directly_imported_by(v)):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp: list[str] = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(tuple(sorted(comp)))

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20000))
    try:
        for m in sorted(graph.modules):
            if m not in index:
                visit(m)
    finally:
        sys.setrecursionlimit(limit)
    return sorted(found)


def _loop(graph: grimp.ImportGraph, comp: tuple[str, ...]) -> str:
    """One import chain round the circle, for the message (a -> b -> a)."""
    a, b = comp[0], comp[1]
    there = graph.find_shortest_chain(importer=a, imported=b) or (a, b)
    back = graph.find_shortest_chain(importer=b, imported=a) or (b, a)
    return " -> ".join((*there, *back[1:]))


@pytest.fixture(scope="module")
def graph() -> grimp.ImportGraph:
    return grimp.build_graph(*ROOT_PACKAGES, cache_dir=None)


def test_no_import_cycles(graph: grimp.ImportGraph) -> None:
    found = cycles(graph)
    bad = [c for c in found if c not in ALLOWED]
    assert not bad, "import circles:\n" + "\n".join(_loop(graph, c) for c in bad)


def test_allowed_exceptions_are_still_cycles(graph: grimp.ImportGraph) -> None:
    """An exception that is no longer a circle must leave the list (it would hide a new one there)."""
    found = cycles(graph)
    stale = [c for c in ALLOWED if c not in found]
    assert not stale, f"no longer circles, drop them from ALLOWED: {stale}"


def test_the_finder_finds_a_constructed_cycle() -> None:
    """The detector itself: a three-module circle and a tail, as a hand-built grimp graph."""
    g = grimp.ImportGraph()
    for m in ("p", "p.a", "p.b", "p.c", "p.d"):
        g.add_module(m)
    g.add_import(importer="p.a", imported="p.b")
    g.add_import(importer="p.b", imported="p.c")
    g.add_import(importer="p.c", imported="p.a")
    g.add_import(importer="p.d", imported="p.a")
    assert cycles(g) == [("p.a", "p.b", "p.c")]
    assert _loop(g, ("p.a", "p.b", "p.c")) == "p.a -> p.b -> p.c -> p.a"
    g.remove_import(importer="p.c", imported="p.a")
    assert cycles(g) == []
