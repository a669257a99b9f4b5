"""Read a ground-station recording back (tests, reports): entities, scalar series, text logs, blueprint.

Rerun 0.41 dropped ``rr.dataframe`` and its DataFusion reader needs the ``datafusion`` package (not
installed here), so this reads the chunks directly with ``rerun.chunk.RrdReader`` and pyarrow.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import rerun.chunk as rrc

from tools.gcs.entities import TIMELINE


def _chunks(path: Path) -> list[rrc.Chunk]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "legacy RRD without footer" for files cut short: still readable
        return list(rrc.RrdReader(str(path)).stream())


def entity_paths(path: Path) -> set[str]:
    """Every entity with data in the recording."""
    return {str(c.entity_path) for c in _chunks(path)}


def has_blueprint(path: Path) -> bool:
    """True when the file carries a blueprint store."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return bool(rrc.RrdReader(str(path)).blueprints())


def _column(path: Path, entity: str, component: str) -> tuple[np.ndarray, list[object]]:
    times: list[np.ndarray] = []
    values: list[object] = []
    for c in _chunks(path):
        if str(c.entity_path) != entity or c.is_static:
            continue
        rb = c.to_record_batch()
        names = rb.schema.names
        if component not in names or TIMELINE not in names:
            continue
        t = rb.column(names.index(TIMELINE)).cast("int64").to_numpy(zero_copy_only=False) / 1e9
        times.append(t)
        values.extend(rb.column(names.index(component)).to_pylist())
    t_all = np.concatenate(times) if times else np.zeros(0)
    order = np.argsort(t_all, kind="stable")
    return t_all[order], [values[i] for i in order]


def read_scalars(path: Path, entity: str) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, value) of one time series, sorted by time."""
    t, v = _column(path, entity, "Scalars:scalars")
    return t, np.asarray([x[0] if isinstance(x, list) else x for x in v], dtype=float)


def read_texts(path: Path, entity: str) -> list[tuple[float, str]]:
    """(t_s, text) of a TextLog entity, sorted by time."""
    t, v = _column(path, entity, "TextLog:text")
    return [(float(ti), str(x[0] if isinstance(x, list) else x)) for ti, x in zip(t, v, strict=True)]


def count_rows(path: Path, entity: str, component: str) -> int:
    """Rows of ``component`` logged on the timeline for ``entity``."""
    return len(_column(path, entity, component)[0])


def recording_content(path: Path) -> dict[tuple[str, str], list[tuple[int, str]]]:
    """Everything logged on the timeline: (entity, component) -> sorted (time [ns], value as text) rows.

    Two recordings with equal content hold the same data whatever their chunking and the SDK's own stamps
    (which differ between two runs of one seed and are left out).
    """
    out: dict[tuple[str, str], list[tuple[int, str]]] = {}
    for c in _chunks(path):
        if c.is_static:
            continue
        rb = c.to_record_batch()
        names = rb.schema.names
        if TIMELINE not in names:
            continue
        t = rb.column(names.index(TIMELINE)).cast("int64").to_pylist()
        for i, name in enumerate(names):
            if ":" not in name or name.startswith("Indicator"):
                continue  # component columns are "Archetype:field"; row ids and timelines are not
            rows = out.setdefault((str(c.entity_path), name), [])
            rows.extend(zip(t, map(repr, rb.column(i).to_pylist()), strict=True))
    for rows in out.values():
        rows.sort()
    return out


def read_geo_points(path: Path, entity: str) -> tuple[np.ndarray, list[np.ndarray]]:
    """(t_s, [(n, 2) array of (lat, lon) deg per row]) of a GeoPoints entity, sorted by time."""
    t, v = _column(path, entity, "GeoPoints:positions")
    return t, [np.asarray(x, dtype=float).reshape(-1, 2) for x in v]
