"""Coverage-aware family selection (issue 16, round 5): the variance factor as evidence against a family."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from research.fields import family_study
from research.fields.reconstruct import (
    CANDIDATES,
    ESTIMATOR,
    GRID_BLEND,
    GRID_BLOCK_Z_M,
    FamilyEvidence,
    choose_family,
    fit_variable,
    probe_points,
)
from tools.fields.profiles import BinnedProfiles
from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
from tools.fields.synthetic import synthetic_samples

_EVIDENCE = st.dictionaries(
    st.sampled_from(("Exponential", "Gaussian", "Matern")),
    st.builds(FamilyEvidence, st.floats(1e-4, 10.0), st.floats(1e-3, 1e3), st.floats(-20.0, 5.0)),
    min_size=1,
)


#: The default of rounds 3 and 4: the lowest score chooses the family.
ROUND_4 = CANDIDATES["sk-signed-select-nested-b3h"]


def _ev(score: float, factor: float, log_var: float = math.nan) -> FamilyEvidence:
    return FamilyEvidence(score, factor, log_var)


@given(_EVIDENCE, st.floats(1.0, 100.0))
def test_the_chosen_family_is_calibrated_within_the_ratio_and_best_scored_among_those(
    evidence: dict[str, FamilyEvidence], ratio_max: float
) -> None:
    chosen = choose_family(evidence, ratio_max)
    miss = {fam: abs(math.log(ev.variance_factor)) for fam, ev in evidence.items()}
    limit = min(miss.values()) + math.log(ratio_max)
    assert miss[chosen] <= limit
    assert all(evidence[chosen].score <= evidence[f].score for f in evidence if miss[f] <= limit)


@given(_EVIDENCE, st.floats(0.01, 1.0))
def test_a_family_far_more_certain_away_from_the_casts_than_another_is_never_chosen(
    evidence: dict[str, FamilyEvidence], ratio_min: float
) -> None:
    chosen = choose_family(evidence, probe_ratio_min=ratio_min)
    widest = max(ev.probe_log_variance for ev in evidence.values())
    eligible = [f for f, ev in evidence.items() if ev.probe_log_variance >= widest + math.log(ratio_min)]
    assert chosen in eligible  # the widest family always is
    assert all(evidence[chosen].score <= evidence[f].score for f in eligible)


@given(_EVIDENCE)
def test_without_a_limit_the_lowest_score_wins_as_in_the_default(evidence: dict[str, FamilyEvidence]) -> None:
    lowest = min(evidence, key=lambda fam: evidence[fam].score)
    assert choose_family(evidence) == lowest


def test_a_family_that_needs_a_far_larger_correction_is_passed_over_despite_its_score() -> None:
    # round 4's week, salinity: the Gaussian scores lower but needs its variances x 3.5 (the Exponential,
    # here x 1.2, covered the grid; the Gaussian 56 %); a small difference in calibration changes nothing
    assert choose_family({"Exponential": _ev(0.020, 1.2), "Gaussian": _ev(0.018, 3.5)}, 2.0) == "Exponential"
    assert choose_family({"Exponential": _ev(0.020, 1.18), "Gaussian": _ev(0.018, 1.16)}, 2.0) == "Gaussian"
    # a factor below one (intervals too wide) counts as far from one as its inverse above one
    assert (
        choose_family({"Exponential": _ev(0.018, 1.0 / 3.5), "Gaussian": _ev(0.020, 1.2)}, 2.0) == "Gaussian"
    )
    assert (
        choose_family({"Exponential": _ev(0.018, 1.0 / 3.5), "Gaussian": _ev(0.020, 1.2)}, 4.0)
        == "Exponential"
    )


def test_a_family_whose_variance_away_from_the_casts_is_a_third_of_the_others_is_passed_over() -> None:
    # the week's salinity (round 5): the Gaussian scores lower, is as well calibrated on the held-out casts,
    # and its variance away from them is ~0.1 of the Exponential's; at 0.6 it would stay chosen
    week = {"Exponential": _ev(0.0227, 4.3, -1.0), "Gaussian": _ev(0.0216, 3.5, -1.0 + math.log(0.1))}
    assert choose_family(week, probe_ratio_min=0.5) == "Exponential"
    close = {"Exponential": _ev(0.0227, 4.3, -1.0), "Gaussian": _ev(0.0216, 3.5, -1.0 + math.log(0.6))}
    assert choose_family(close, probe_ratio_min=0.5) == "Gaussian"
    assert choose_family(week) == "Gaussian"


def _wandering(seed: int = 3) -> BinnedProfiles:
    """Two vehicles 8 km apart casting every 40 min for a day; the column heaves by a random walk shared by
    both (slow) plus each cast's own internal wave of a few metres."""
    rng = np.random.default_rng(seed)
    z, n = np.arange(5.0, 400.0, 10.0), 36
    cast_t = np.concatenate([np.arange(n) * 2400.0, np.arange(n) * 2400.0 + 1200.0])
    sid = np.repeat([1.0, 2.0], n)
    cx = np.where(sid == 1.0, 0.0, 8_000.0) + rng.uniform(0.0, 800.0, sid.size)
    walk = np.cumsum(rng.normal(0.0, 3.0, 2 * n))[np.argsort(np.argsort(cast_t))]
    eta = walk + rng.normal(0.0, 4.0, sid.size)
    cast = np.repeat(np.arange(sid.size), z.size)
    zz = np.tile(z, sid.size)
    t_c = 28.0 - 0.04 * (zz - eta[cast]) + rng.normal(0.0, 0.01, cast.size)
    s_p = 34.6 + 0.3 * np.exp(-((((zz - eta[cast]) - 150.0) / 60.0) ** 2)) + rng.normal(0.0, 0.002, cast.size)
    values = {"temperature_c": t_c, "salinity_psu": s_p, "conductivity_s_per_m": 0.1 * t_c}
    return BinnedProfiles(
        10.0, cast, cx[cast], np.zeros(cast.size), cast_t[cast], zz, values,
        sid, np.ones(sid.size), cast_t, cx, np.zeros(sid.size),
    )  # fmt: skip


def test_the_coverage_aware_fit_is_the_default_fit_of_the_family_its_evidence_chooses() -> None:
    b = _wandering()
    est = CANDIDATES["sk-signed-select-nested-b3h-cf"]
    assert replace(est, name=ROUND_4.name, calibration_ratio_max=math.inf) == ROUND_4
    for name in ("temperature_c", "salinity_psu"):
        fit = fit_variable(b, name, estimator=est)
        evidence = fit.family_evidence
        assert set(evidence) == {"Exponential", "Gaussian"}
        assert fit.model.family == choose_family(evidence, est.calibration_ratio_max)
        assert fit.variance_factor == evidence[fit.model.family].variance_factor
        default = fit_variable(b, name, estimator=ROUND_4)
        assert default.family_evidence == {}
        # round 4's default takes the lowest score; where that family is the chosen one, the fits are the same
        if default.model.family == fit.model.family:
            assert default.model == fit.model and default.variance_factor == fit.variance_factor
        else:
            assert evidence[default.model.family].score < evidence[fit.model.family].score


def test_the_probes_cover_the_casts_box_and_depths_at_five_instants() -> None:
    b = _wandering()
    x, _y, z, t = probe_points(b)
    assert x.size == 5 * 6 * 6 * 20
    assert np.unique(t).size == 5 and b.t_s.min() < t.min() and t.max() < b.t_s.max()
    assert x.min() < b.x_m.min() and x.max() > b.x_m.max()
    assert z.min() >= b.depth_m.min() - 5.0 and z.max() <= b.depth_m.max() + 5.0


def test_the_spread_aware_fit_records_the_probe_variance_of_every_family_and_follows_choose_family() -> None:
    b = _wandering()
    est = CANDIDATES["sk-signed-select-nested-b3h-cs"]
    fit = fit_variable(b, "salinity_psu", estimator=est)
    ev = fit.family_evidence
    assert set(ev) == {"Exponential", "Gaussian"}
    assert all(math.isfinite(e.probe_log_variance) for e in ev.values())
    assert fit.model.family == choose_family(ev, probe_ratio_min=est.probe_variance_ratio_min)
    # deterministic: the same data give the same evidence, bit for bit
    assert fit_variable(b, "salinity_psu", estimator=est).family_evidence == ev


def test_the_default_is_round_4s_estimator_with_the_spread_aware_family_choice_and_the_tide() -> None:
    # round 6: round 5's default plus the tidal component; round 7: that component propagates; round 8: a
    # second wave under its envelope; nothing else
    round_5 = CANDIDATES["sk-signed-select-nested-b3h-cs"]
    round_6 = CANDIDATES["sk-signed-select-nested-b3h-cs-tide"]
    round_7 = CANDIDATES["sk-signed-select-nested-b3h-cs-wave"]
    assert ESTIMATOR.name == "sk-signed-select-nested-b3h-cs-wave2"
    assert ESTIMATOR.second_wave and not round_7.second_wave
    assert replace(ESTIMATOR, name=round_7.name, second_wave=False, grid_blend=0.0) == round_7
    assert ESTIMATOR.grid_blend == GRID_BLEND > 0.0
    assert replace(round_7, name=round_6.name, tidal_wave=False) == round_6
    g450 = CANDIDATES["sk-signed-select-nested-b3h-cs-wave-g450"]  # round 7's negative result: the grid only
    assert replace(g450, name=round_7.name, grid_neighbours=0, grid_block_z_m=GRID_BLOCK_Z_M) == round_7
    assert replace(round_6, name=round_5.name, tidal=False) == round_5
    assert ESTIMATOR.tidal and ESTIMATOR.tidal_wave and ESTIMATOR.harmonic_trend == "no"
    assert replace(round_5, name=ROUND_4.name, probe_variance_ratio_min=0.0) == ROUND_4
    assert ESTIMATOR.chooses_family_by_evidence and not ROUND_4.chooses_family_by_evidence


@pytest.mark.parametrize(
    ("grid", "field"), [("20,20", "NX,NY,NZ"), ("20,x,50", "NX,NY,NZ"), ("1,20,50", "NX")]
)
def test_the_family_study_rejects_a_bad_grid_in_one_line_with_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], grid: str, field: str
) -> None:
    run = tmp_path / "run"
    s = synthetic_samples(0, profiles=(3, 3))
    run.mkdir()
    write_ctd_csv(run / "ctd.csv", {c: getattr(s, c) for c in CTD_COLUMNS})
    (run / "fleet.json").write_text(json.dumps({"seed": 0}))
    assert family_study.main([str(run), "--grid", grid]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--grid" in err and f"'{field}'" in err


def test_the_family_study_rejects_an_unknown_estimator_in_one_line_with_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert family_study.main([str(tmp_path), "--estimator", "kriging-deluxe"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--estimator" in err and "kriging-deluxe" in err
