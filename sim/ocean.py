"""The simulated ocean: TEOS-10 seawater, a 3-D time-varying T/S field and currents.

Frames: x north, y east, z down (depth, m); t is simulated time [s]. The field is

- a background profile T(z), S(z) shaped like the South China Sea (default) or another stratification
  (``OceanConfig.profile``; :mod:`sim.ocean_profiles`);
- displaced vertically by eta(x, y, z, t) [m, down positive]: a drifting Gaussian mesoscale eddy (warm eddies
  push the isotherms down) plus two internal-wave components, so that T(x, y, z, t) = T_bg(z - eta) and
  S likewise (water keeps its T-S signature and is carried to the pressure at z);
- plus a small eddy surface anomaly (dT, dS) confined to the mixed layer, where displacement changes nothing.

Density is TEOS-10 in-situ density gsw.rho(SA, CT, p) with SA = gsw.SA_from_SP, CT = gsw.CT_from_t, and
p = gsw.p_from_z(-z, latitude). The hot path (:meth:`Ocean.sample`, :meth:`Ocean.density`) never calls gsw:
it interpolates depth tables built with gsw at construction, then corrects the displaced parcel's density
for the pressure difference and the surface anomaly with the tabulated partial derivatives. The error is
second order in the corrections and measured in tests/test_ocean.py and docs/ocean.md.

Currents: a depth-decaying background current (default on, modest), optional geostrophic eddy currents,
and the internal waves' vertical velocity d(eta)/dt. ``currents=False`` is the paper's no-current case;
``perturbations=False`` removes the eddy and the waves (a horizontally uniform, steady ocean).

The sample buffer :class:`OceanSample` and its field names ``SAMPLE_FIELDS`` are defined in
:mod:`sim.ocean_sample` (the one sample class, shared with the plant) and re-exported here.
"""

from __future__ import annotations

import math

import numpy as np

from sim.ocean_config import OceanConfig
from sim.ocean_profiles import DepthTables, teos10_state
from sim.ocean_sample import SAMPLE_FIELDS, OceanSample

__all__ = ["SAMPLE_FIELDS", "Ocean", "OceanConfig", "OceanSample"]


def _interp(table: list[float], inv_dz: float, z_max: float, z_m: float) -> float:
    """Plain-float linear interpolation in a padded depth table (used off the hot path)."""
    zi = z_m * inv_dz
    zi = 0.0 if zi < 0.0 else (z_max if zi > z_max else zi)
    i = int(zi)
    a = table[i]
    return a + (zi - i) * (table[i + 1] - a)


class Ocean:
    """The ocean the plant moves through. Build once; call :meth:`sample` / :meth:`density` every step.

    ``seed`` places the eddy (initial centre, drift direction, and polarity when ``eddy_polarity`` is
    ``random``) and the internal waves (directions, phases) with ``numpy.random.default_rng(seed)``.
    """

    def __init__(self, config: OceanConfig | None = None, seed: int = 0) -> None:
        cfg = config if config is not None else OceanConfig()
        self.config = cfg
        self.seed = seed
        tab = DepthTables(cfg.max_depth_m, cfg.table_step_m, cfg.longitude_deg, cfg.latitude_deg, cfg.profile)
        self.tables = tab
        z = tab.z_np

        rng = np.random.default_rng(seed)
        place_r = cfg.eddy_placement_radius_m * math.sqrt(float(rng.random()))
        place_a = 2.0 * math.pi * float(rng.random())
        drift_a = 2.0 * math.pi * float(rng.random())
        random_warm = float(rng.random()) < 0.5
        wave_a = 2.0 * math.pi * rng.random(2)
        wave_ph = 2.0 * math.pi * rng.random(2)
        warm = cfg.eddy_polarity == "warm" or (cfg.eddy_polarity == "random" and random_warm)
        self.eddy_is_warm = warm
        sign = 1.0 if warm else -1.0

        # Eddy: centre (x0 + vx t, y0 + vy t); Gaussian exp(-r^2 / (2 R^2)).
        # (the draws above happen either way: a given centre leaves the waves' seeded directions as they are)
        self._ex0 = place_r * math.cos(place_a)
        self._ey0 = place_r * math.sin(place_a)
        if cfg.eddy_north_m is not None and cfg.eddy_east_m is not None:
            self._ex0 = float(cfg.eddy_north_m)
            self._ey0 = float(cfg.eddy_east_m)
        self._evx = cfg.eddy_drift_speed_mps * math.cos(drift_a)
        self._evy = cfg.eddy_drift_speed_mps * math.sin(drift_a)
        self._inv_2r2 = 1.0 / (2.0 * cfg.eddy_radius_m**2)
        self._eddy_eta_m = sign * cfg.eddy_displacement_m
        self._eddy_dt_c = sign * cfg.eddy_surface_temperature_anomaly_c
        self._eddy_ds_psu = sign * cfg.eddy_surface_salinity_anomaly_psu
        # Swirl vmax r/R exp(1/2 - r^2/(2R^2)) peaks at r = R; warm = anticyclonic = clockwise (north).
        north = 1.0 if cfg.latitude_deg >= 0.0 else -1.0
        self._swirl = sign * north * cfg.eddy_current_max_mps * math.exp(0.5) / cfg.eddy_radius_m

        # Internal waves: eta_i = a_i phi(z) cos(kx_i x + ky_i y - w_i t + ph_i).
        amps = (cfg.internal_wave_amplitude_m, cfg.internal_wave2_amplitude_m)
        periods = (cfg.internal_wave_period_s, cfg.internal_wave2_period_s)
        lengths = (cfg.internal_wave_wavelength_m, cfg.internal_wave2_wavelength_m)
        k = [2.0 * math.pi / lam for lam in lengths]
        self._a1, self._a2 = amps
        self._w1, self._w2 = (2.0 * math.pi / per for per in periods)
        self._k1x, self._k1y = k[0] * math.cos(float(wave_a[0])), k[0] * math.sin(float(wave_a[0]))
        self._k2x, self._k2y = k[1] * math.cos(float(wave_a[1])), k[1] * math.sin(float(wave_a[1]))
        self._ph1, self._ph2 = float(wave_ph[0]), float(wave_ph[1])

        # Vertical structures, tabulated on the same grid (they depend on depth only).
        zp = cfg.internal_wave_peak_depth_m
        eddy_vs = (1.0 - np.exp(-z / 60.0)) * np.exp(-z / cfg.eddy_decay_depth_m)
        eddy_vs = eddy_vs / eddy_vs.max()
        iw_vs = (z / zp) * np.exp(1.0 - z / zp)
        sfc_vs = 1.0 / (1.0 + np.exp((z - 40.0) / 15.0))
        sfc_vs = sfc_vs / sfc_vs[0]
        cur_vs = cfg.current_deep_mps + (cfg.current_surface_mps - cfg.current_deep_mps) * np.exp(
            -z / cfg.current_decay_depth_m
        )
        self._eddy_vs_np, self._iw_vs_np, self._sfc_vs_np, self._cur_vs_np = eddy_vs, iw_vs, sfc_vs, cur_vs
        pad: list[list[float]] = [np.append(a, a[-1]).tolist() for a in (eddy_vs, iw_vs, sfc_vs, cur_vs)]
        self._eddy_vs, self._iw_vs, self._sfc_vs, self._cur_vs = pad
        toward = math.radians(cfg.current_toward_deg)
        self._cur_cos = math.cos(toward)
        self._cur_sin = math.sin(toward)

        self._perturb = cfg.perturbations
        self._currents = cfg.currents
        self._eddy_currents = cfg.currents and cfg.eddy_currents and cfg.perturbations
        self._inv_dz = 1.0 / tab.dz_m
        self._zi_max = float(tab.n - 1)
        # Local aliases of the tables (attribute lookups on the instance are the cheapest access).
        self._t = tab.temperature_c
        self._s = tab.salinity_psu
        self._p = tab.pressure_dbar
        self._rho = tab.density_kg_m3
        self._c = tab.conductivity_s_per_m
        self._drho_dt = tab.drho_dt
        self._drho_ds = tab.drho_ds
        self._drho_dp = tab.drho_dp
        self._dc_dt = tab.dc_dt
        self._dc_ds = tab.dc_ds
        self._dc_dp = tab.dc_dp

    # ----------------------------------------------------------------------------------------------------
    # hot path
    def sample(self, x_m: float, y_m: float, z_m: float, t_s: float, out: OceanSample) -> None:
        """Fill ``out`` with the water at (x north, y east, z depth) [m] and time ``t_s`` [s]. No allocation.

        Depths outside [0, max_depth_m] are clamped (a vehicle awash at z < 0 sees surface water).
        """
        zi = z_m * self._inv_dz
        if zi < 0.0:
            zi = 0.0
        elif zi > self._zi_max:
            zi = self._zi_max
        i = int(zi)
        f = zi - i
        p_tab = self._p
        p = p_tab[i] + f * (p_tab[i + 1] - p_tab[i])

        eta = 0.0
        d_t = 0.0
        d_s = 0.0
        w = 0.0
        g = 0.0
        dx = 0.0
        dy = 0.0
        ev = 0.0
        if self._perturb:
            dx = x_m - (self._ex0 + self._evx * t_s)
            dy = y_m - (self._ey0 + self._evy * t_s)
            g = math.exp(-(dx * dx + dy * dy) * self._inv_2r2)
            tab = self._eddy_vs
            ev = tab[i] + f * (tab[i + 1] - tab[i])
            tab = self._iw_vs
            iv = tab[i] + f * (tab[i + 1] - tab[i])
            ph1 = self._k1x * x_m + self._k1y * y_m - self._w1 * t_s + self._ph1
            ph2 = self._k2x * x_m + self._k2y * y_m - self._w2 * t_s + self._ph2
            eta = self._eddy_eta_m * g * ev + iv * (self._a1 * math.cos(ph1) + self._a2 * math.cos(ph2))
            w = iv * (self._a1 * self._w1 * math.sin(ph1) + self._a2 * self._w2 * math.sin(ph2))
            tab = self._sfc_vs
            sv = g * (tab[i] + f * (tab[i + 1] - tab[i]))
            d_t = self._eddy_dt_c * sv
            d_s = self._eddy_ds_psu * sv

        # The displaced parcel comes from z - eta: its T, S, density and conductivity at its own pressure.
        zj = zi - eta * self._inv_dz
        if zj < 0.0:
            zj = 0.0
        elif zj > self._zi_max:
            zj = self._zi_max
        j = int(zj)
        h = zj - j
        tab = self._t
        temp = tab[j] + h * (tab[j + 1] - tab[j]) + d_t
        tab = self._s
        sal = tab[j] + h * (tab[j + 1] - tab[j]) + d_s
        dp = p - (p_tab[j] + h * (p_tab[j + 1] - p_tab[j]))
        tab = self._rho
        rho = tab[j] + h * (tab[j + 1] - tab[j])
        tab = self._c
        cond = tab[j] + h * (tab[j + 1] - tab[j])
        # Carry it to the pressure at z and add the surface anomaly (linear; derivatives at row j suffice).
        out.density_kg_m3 = rho + self._drho_dp[j] * dp + self._drho_dt[j] * d_t + self._drho_ds[j] * d_s
        out.conductivity_s_per_m = cond + self._dc_dp[j] * dp + self._dc_dt[j] * d_t + self._dc_ds[j] * d_s
        out.temperature_c = temp
        out.salinity_psu = sal
        out.pressure_dbar = p

        if self._currents:
            tab = self._cur_vs
            speed = tab[i] + f * (tab[i + 1] - tab[i])
            cn = speed * self._cur_cos
            ce = speed * self._cur_sin
            if self._eddy_currents:
                s = self._swirl * g * ev
                cn -= dy * s
                ce += dx * s
            out.current_n_mps = cn
            out.current_e_mps = ce
            out.current_d_mps = w
        else:
            out.current_n_mps = 0.0
            out.current_e_mps = 0.0
            out.current_d_mps = 0.0

    def density(self, x_m: float, y_m: float, z_m: float, t_s: float) -> float:
        """In-situ density [kg/m3] at the point; the same value as :meth:`sample` gives. No allocation."""
        # The perturbation lines repeat sample()'s on purpose: this runs every plant step, and a shared helper
        # would cost a call and a returned tuple per step; tests/test_ocean.py holds the two equal.
        zi = z_m * self._inv_dz
        if zi < 0.0:
            zi = 0.0
        elif zi > self._zi_max:
            zi = self._zi_max
        i = int(zi)
        f = zi - i
        p_tab = self._p
        p = p_tab[i] + f * (p_tab[i + 1] - p_tab[i])
        eta = 0.0
        sv = 0.0
        if self._perturb:
            dx = x_m - (self._ex0 + self._evx * t_s)
            dy = y_m - (self._ey0 + self._evy * t_s)
            g = math.exp(-(dx * dx + dy * dy) * self._inv_2r2)
            tab = self._eddy_vs
            ev = tab[i] + f * (tab[i + 1] - tab[i])
            tab = self._iw_vs
            iv = tab[i] + f * (tab[i + 1] - tab[i])
            ph1 = self._k1x * x_m + self._k1y * y_m - self._w1 * t_s + self._ph1
            ph2 = self._k2x * x_m + self._k2y * y_m - self._w2 * t_s + self._ph2
            eta = self._eddy_eta_m * g * ev + iv * (self._a1 * math.cos(ph1) + self._a2 * math.cos(ph2))
            tab = self._sfc_vs
            sv = g * (tab[i] + f * (tab[i + 1] - tab[i]))
        zj = zi - eta * self._inv_dz
        if zj < 0.0:
            zj = 0.0
        elif zj > self._zi_max:
            zj = self._zi_max
        j = int(zj)
        h = zj - j
        dp = p - (p_tab[j] + h * (p_tab[j + 1] - p_tab[j]))
        tab = self._rho
        rho = tab[j] + h * (tab[j + 1] - tab[j])
        return (
            rho
            + self._drho_dp[j] * dp
            + self._drho_dt[j] * (self._eddy_dt_c * sv)
            + self._drho_ds[j] * (self._eddy_ds_psu * sv)
        )

    # ----------------------------------------------------------------------------------------------------
    # ground truth (vectorised, may allocate)
    def eddy_center_m(self, t_s: float) -> tuple[float, float]:
        """The eddy centre (x north, y east) [m] at time ``t_s``."""
        return (self._ex0 + self._evx * t_s, self._ey0 + self._evy * t_s)

    def displacement_m(
        self, x_m: np.ndarray, y_m: np.ndarray, z_m: np.ndarray, t_s: float | np.ndarray
    ) -> dict[str, np.ndarray]:
        """Vectorised perturbation terms: ``eta_m`` (isotherm displacement, down +), ``dt_c``, ``ds_psu``
        (surface anomaly), ``w_mps`` (internal-wave vertical velocity), ``g`` (eddy Gaussian), ``ev``."""
        x, y, z, t = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x_m, y_m, z_m, t_s)))
        zt = self.tables.z_np
        if not self._perturb:
            zero = np.zeros(x.shape)
            return {"eta_m": zero, "dt_c": zero, "ds_psu": zero, "w_mps": zero, "g": zero, "ev": zero}
        dx = x - (self._ex0 + self._evx * t)
        dy = y - (self._ey0 + self._evy * t)
        g = np.exp(-(dx * dx + dy * dy) * self._inv_2r2)
        ev = np.interp(z, zt, self._eddy_vs_np)
        iv = np.interp(z, zt, self._iw_vs_np)
        ph1 = self._k1x * x + self._k1y * y - self._w1 * t + self._ph1
        ph2 = self._k2x * x + self._k2y * y - self._w2 * t + self._ph2
        eta = self._eddy_eta_m * g * ev + iv * (self._a1 * np.cos(ph1) + self._a2 * np.cos(ph2))
        w = iv * (self._a1 * self._w1 * np.sin(ph1) + self._a2 * self._w2 * np.sin(ph2))
        sv = g * np.interp(z, zt, self._sfc_vs_np)
        return {
            "eta_m": eta,
            "dt_c": self._eddy_dt_c * sv,
            "ds_psu": self._eddy_ds_psu * sv,
            "w_mps": w,
            "g": g,
            "ev": ev,
        }

    def truth_fields(
        self, x_m: np.ndarray, y_m: np.ndarray, z_m: np.ndarray, t_s: float | np.ndarray
    ) -> dict[str, np.ndarray]:
        """Ground-truth fields on broadcast arrays of points, straight from gsw (for reconstruction, plots).

        T and S are the same interpolated profiles the fast path uses; density, conductivity, SA and CT come
        from TEOS-10 directly, so comparing them with :meth:`sample` measures the fast path's error.
        Keys: temperature_c, salinity_psu, conductivity_s_per_m, density_kg_m3, absolute_salinity_g_kg,
        conservative_temperature_c, pressure_dbar.
        """
        x, y, z, t = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x_m, y_m, z_m, t_s)))
        tab = self.tables
        zmax = tab.z_np[-1]
        zc = np.clip(z, 0.0, zmax)
        pert = self.displacement_m(x, y, zc, t)
        zs = np.clip(zc - pert["eta_m"], 0.0, zmax)
        temp = np.interp(zs, tab.z_np, tab.temperature_np) + pert["dt_c"]
        sal = np.interp(zs, tab.z_np, tab.salinity_np) + pert["ds_psu"]
        p = np.interp(zc, tab.z_np, tab.pressure_np)
        state = teos10_state(temp, sal, p, self.config.longitude_deg, self.config.latitude_deg)
        return {"temperature_c": temp, "salinity_psu": sal, "pressure_dbar": p, **state}

    def current_fields(
        self, x_m: np.ndarray, y_m: np.ndarray, z_m: np.ndarray, t_s: float | np.ndarray
    ) -> dict[str, np.ndarray]:
        """Vectorised currents, as :meth:`sample`: ``current_n_mps``, ``current_e_mps``, ``current_d_mps``."""
        x, y, z, t = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x_m, y_m, z_m, t_s)))
        zc = np.clip(z, 0.0, self.tables.z_np[-1])
        if not self._currents:
            zero = np.zeros(x.shape)
            return {"current_n_mps": zero, "current_e_mps": zero, "current_d_mps": zero}
        speed = np.interp(zc, self.tables.z_np, self._cur_vs_np)
        cn = speed * self._cur_cos
        ce = speed * self._cur_sin
        pert = self.displacement_m(x, y, zc, t)
        if self._eddy_currents:
            s = self._swirl * pert["g"] * pert["ev"]
            cn = cn - (y - (self._ey0 + self._evy * t)) * s
            ce = ce + (x - (self._ex0 + self._evx * t)) * s
        return {"current_n_mps": cn, "current_e_mps": ce, "current_d_mps": pert["w_mps"]}

    def background(self, z_m: float) -> tuple[float, float, float]:
        """Unperturbed (temperature_c, salinity_psu, density_kg_m3) at depth ``z_m`` (table interpolation)."""
        tab = self.tables
        args = (self._inv_dz, self._zi_max, z_m)
        return (
            _interp(tab.temperature_c, *args),
            _interp(tab.salinity_psu, *args),
            _interp(self._rho, *args),
        )
