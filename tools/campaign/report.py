"""A campaign's summary (pass rate per factor level, worst cases, throughput) and its report figure."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from tools.campaign.spec import Campaign


def _rate(rows: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(rows)
    passed = sum(r["result"] == "pass" for r in rows)
    errors = sum(r["result"] == "error" for r in rows)
    return {"cases": n, "pass": passed, "error": errors, "pass_rate": round(passed / n, 4) if n else None}


def summarize(
    camp: Campaign, rows: list[dict[str, Any]], *, ran: int, wall_s: float, workers: int
) -> dict[str, Any]:
    """summary.json: totals, pass rate per factor level, the worst cases with their commands, throughput."""
    per_factor: dict[str, dict[str, Any]] = {}
    for key, levels in camp.factors.items():
        per_factor[key] = {str(level): _rate([r for r in rows if r.get(key) == level]) for level in levels}

    def n_failed(r: dict[str, Any]) -> int:
        return sum(1 for k, v in r.items() if k.endswith(".ok") and v is False)

    worst = sorted((r for r in rows if r["result"] != "pass"), key=lambda r: (-n_failed(r), r["case"]))[:20]
    rss = [r["peak_rss_mb"] for r in rows if isinstance(r.get("peak_rss_mb"), int | float)]
    return {
        "campaign": camp.name,
        "source": camp.source,
        "base": camp.base,
        "seed": camp.seed,
        **_rate(rows),
        "fail": sum(r["result"] == "fail" for r in rows),
        "by_factor": per_factor,
        "worst_cases": [
            {
                "case": r["case"],
                "result": r["result"],
                "factors": {k: r.get(k) for k in camp.factors},
                "failed_checks": sorted(k[6:-3] for k, v in r.items() if k.endswith(".ok") and v is False),
                "command": r["command"],
            }
            for r in worst
        ],
        "this_invocation": {
            "cases_run": ran,
            "wall_s": round(wall_s, 1),
            "workers": workers,
            "cases_per_hour": round(ran / wall_s * 3600.0, 1) if ran and wall_s > 0 else None,
        },
        "peak_rss_mb_per_worker": max(rss) if rss else None,
    }


def _numeric_checks(rows: list[dict[str, Any]]) -> list[str]:
    names = sorted({k[6:-6] for r in rows for k in r if k.startswith("check.") and k.endswith(".value")})
    out = []
    for n in names:
        vals = [r.get(f"check.{n}.value") for r in rows]
        numeric = all(v is None or (isinstance(v, int | float) and not isinstance(v, bool)) for v in vals)
        if numeric and any(isinstance(v, int | float) for v in vals):
            out.append(n)
    return out


def write_report(camp: Campaign, rows: list[dict[str, Any]], path: Path) -> None:
    """report.png: pass-rate heatmaps over factor pairs, per-controller distributions of the check values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    varied = [k for k, v in camp.factors.items() if len(v) > 1 and k != "seed"]
    pairs = [(a, b) for i, a in enumerate(varied) for b in varied[i + 1 :]][:6]
    checks = _numeric_checks(rows)[:12]
    n_heat = max(1, len(pairs))
    n_dist = len(checks)
    cols = 3
    n_rows = math.ceil(n_heat / cols) + math.ceil(n_dist / cols)
    fig = plt.figure(figsize=(5.2 * cols, 3.8 * max(1, n_rows)))
    total = _rate(rows)
    fig.suptitle(
        f"campaign {camp.name}: {total['pass']}/{total['cases']} pass, {total['error']} error ({camp.base})",
        fontsize=11,
    )
    idx = 1
    if not pairs:
        ax = fig.add_subplot(max(1, n_rows), cols, idx)
        levels = camp.factors.get(varied[0], []) if varied else []
        rates = [_rate([r for r in rows if r.get(varied[0]) == lv])["pass_rate"] or 0.0 for lv in levels]
        ax.bar([str(lv) for lv in levels], rates, color="tab:blue")
        ax.set_ylim(0, 1)
        ax.set_title(f"pass rate by {varied[0]}" if varied else "one level per factor", fontsize=9)
        idx += 1
    for a, b in pairs:
        ax = fig.add_subplot(max(1, n_rows), cols, idx)
        la, lb = camp.factors[a], camp.factors[b]
        grid = np.full((len(la), len(lb)), np.nan)
        for i, va in enumerate(la):
            for j, vb in enumerate(lb):
                cell = [r for r in rows if r.get(a) == va and r.get(b) == vb]
                if cell:
                    grid[i, j] = _rate(cell)["pass_rate"]
        im = ax.imshow(grid, vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
        ax.set_xticks(range(len(lb)), [str(v) for v in lb], fontsize=8)
        ax.set_yticks(range(len(la)), [str(v) for v in la], fontsize=8)
        ax.set_xlabel(b, fontsize=8)
        ax.set_ylabel(a, fontsize=8)
        for i in range(len(la)):
            for j in range(len(lb)):
                if not np.isnan(grid[i, j]):
                    ax.text(j, i, f"{grid[i, j]:.0%}", ha="center", va="center", fontsize=8)
        fig.colorbar(im, ax=ax, fraction=0.046)
        ax.set_title("pass rate", fontsize=9)
        idx += 1
    idx = math.ceil((idx - 1) / cols) * cols + 1
    groups = [str(c) for c in camp.factors.get("controller", [None])]
    for name in checks:
        ax = fig.add_subplot(max(1, n_rows), cols, idx)
        data = []
        for g in groups:
            vals = [
                r.get(f"check.{name}.value") for r in rows if g == "None" or str(r.get("controller")) == g
            ]
            data.append([float(v) for v in vals if isinstance(v, int | float) and math.isfinite(v)])
        if any(data):
            ax.boxplot([d if d else [np.nan] for d in data], tick_labels=groups)
        ax.set_title(name, fontsize=8)
        ax.tick_params(labelsize=7)
        idx += 1
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.975))  # room for the title
    fig.savefig(path, dpi=90)
    plt.close(fig)
