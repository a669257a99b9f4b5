"""Ocean-field reconstruction from DUV CTD casts (paper Sec. 5.2): variogram, kriging, baselines, exports.

Entry point: :func:`tools.fields.pipeline.run_fields` (``duv fields RUN_DIR``). The pieces:
:mod:`~tools.fields.samples` (ctd.csv, TEOS-10), :mod:`~tools.fields.profiles` (casts, bin averages),
:mod:`~tools.fields.variogram` (Eq. 65, WLS fit), :mod:`~tools.fields.kriging` (local ordinary kriging,
Eq. 66), :mod:`~tools.fields.baselines` (IDW, nearest profile), :mod:`~tools.fields.reconstruct` (grid,
cross-validation, truth scores), :mod:`~tools.fields.exports`, :mod:`~tools.fields.isosurfaces`,
:mod:`~tools.fields.synthetic` (casts sampled from the truth, for the bench and tests),
:mod:`~tools.fields.trend` (the mean profile or a time-local one), :mod:`~tools.fields.trend_study` (the
trend alone per window, docs/fields.md round 4), :mod:`~tools.fields.family_study` (each covariance family's
calibrated fit with the evidence the default chooses it by, round 5).
"""
