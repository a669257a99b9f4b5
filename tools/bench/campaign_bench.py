"""``campaign_speedup_2w``: the campaign engine's throughput at 1 and 2 Dask workers, same cases.

A campaign of the short ``argo_shallow`` mission (16 replicates; 4 with ``--quick``) through
``duv campaign``'s own runner, once on a one-worker and once on a two-worker LocalCluster, each from a cold
start (cluster start-up included, as a user sees it). Figures: cases per hour at each size, the speed-up,
and the peak resident memory of a worker process. 16 cases, not 8 as before the native build: a case now
takes ~1-2 s, and with 8 the ~3 s of start-up every size pays (the cluster, each worker's first import)
weighed as much as half the cases; a real campaign has hundreds (docs/campaigns.md).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from tools.campaign.runner import run_campaign
from tools.campaign.spec import load_campaign
from tools.engine import EngineSpec

ROOT = Path(__file__).resolve().parents[2]


def run(quick: bool) -> dict[str, float]:
    """Run the same small campaign on 1 and 2 workers."""
    n = 4 if quick else 16
    out: dict[str, float] = {}
    walls: dict[int, float] = {}
    with tempfile.TemporaryDirectory(prefix="duv-bench-campaign-") as tmp:
        spec = Path(tmp) / "bench.toml"
        base = ROOT / "missions" / "argo_shallow.toml"
        spec.write_text(
            f'name = "bench"\nbase = "{base}"\nseed = 1\nbus = "lockstep"\n'
            f"[factors]\nseed = {list(range(n))}\n"
        )
        camp = load_campaign(spec)
        for workers in (1, 2):
            summary = run_campaign(camp, Path(tmp) / f"w{workers}", EngineSpec(workers=workers), quiet=True)
            inv = summary["this_invocation"]
            walls[workers] = float(inv["wall_s"])
            out[f"campaign_cases_per_hour_{workers}w"] = float(inv["cases_per_hour"] or 0.0)
            out[f"campaign_peak_rss_mb_{workers}w"] = float(summary["peak_rss_mb_per_worker"] or 0.0)
    out["campaign_speedup_2w"] = walls[1] / walls[2] if walls[2] > 0 else 0.0
    out["campaign_cases"] = float(n)
    return out
