"""The water at one point and time: the one preallocated buffer that an ocean fills and the plant reads.

:class:`OceanSample` is the one sample class of the simulation: :meth:`sim.ocean.Ocean.sample` and
:meth:`sim.plant.UniformWater.sample` fill it, and :class:`sim.plant.Plant` keeps one as its ``env``. It
lives in this module of its own, which imports nothing heavy, because the plant imports :mod:`sim.ocean`
(numpy, and the gsw tables it builds) only when it makes the default ocean: the plant, with still uniform
water, needs the sample class without that import. :mod:`sim.ocean` re-exports both names below. Compiled by
the native build (``duv_native/build.py``, ``MODULES``), so the compiled ocean and plant share one native
class.
"""

from __future__ import annotations

from duv_native.slots import slot_names

__all__ = ["SAMPLE_FIELDS", "OceanSample"]


class OceanSample:
    """Water properties at one point and time; preallocated by the caller and filled by an ocean's ``sample``.

    Units: deg C (in-situ temperature), psu (practical salinity), S/m, dbar, kg/m3 (in-situ density) and
    m/s (current, inertial north/east/down).
    """

    __slots__ = (
        "temperature_c",
        "salinity_psu",
        "conductivity_s_per_m",
        "pressure_dbar",
        "density_kg_m3",
        "current_n_mps",
        "current_e_mps",
        "current_d_mps",
    )

    def __init__(self) -> None:
        self.temperature_c = 0.0
        self.salinity_psu = 0.0
        self.conductivity_s_per_m = 0.0
        self.pressure_dbar = 0.0
        self.density_kg_m3 = 0.0
        self.current_n_mps = 0.0
        self.current_e_mps = 0.0
        self.current_d_mps = 0.0


#: The fields of an :class:`OceanSample`, in slot order.
SAMPLE_FIELDS: tuple[str, ...] = slot_names(OceanSample)
