"""Lubricant: viscosity law (constant, Barus or Roelands, with a limiting pressure) and
cavitation pressure.

Viscosity laws (``Oil.viscosity_law``), gauge pressure p:

* ``"barus"`` (seed 001 eq. 3): ``mu(p) = mu_0 exp(alpha p)``;
* ``"roelands"`` (Roelands 1966; Hamrock, Schmid & Jacobson, *Fundamentals of Fluid Film
  Lubrication*, 2nd ed. 2004, eq. (4.11)-(4.12)):
  ``ln(mu/mu_0) = (ln mu_0 + 9.67) ((1 + p/p_0)^Z - 1)``, ``p_0 = 1.96e8 Pa``, with the
  pressure-viscosity index ``Z = alpha p_0 / (ln mu_0 + 9.67)`` chosen so that the initial
  slope d ln(mu)/dp at p = 0 is Barus' alpha (Z ~ 0.6 for mineral oils);

and for both, above ``limiting_pressure`` p_L the viscosity stays at mu(p_L) (default
p_L = p_0 = 1.96e8 Pa, where the exponential law begins to overstate the measured rise;
``None`` removes the limit).

Because the Couette term of the Reynolds equation does not contain the viscosity, the
reduced pressure ``q(p) = int_0^p mu_0 / mu(s) ds`` turns the piezo-viscous Reynolds
equation into the iso-viscous one in q exactly (``h^3 grad p / mu = h^3 grad q / mu_0``).
For Barus ``q = (1 - exp(-alpha p)) / alpha``; for Roelands, with ``a = 1/Z``,
``U = (1 + p/p_0)^Z`` and ``Zr = ln mu_0 + 9.67``,
``q = p_0 a e^Zr Zr^-a Gamma(a) [Q(a, Zr) - Q(a, Zr U)]`` (Q the regularised upper
incomplete gamma function). Without a limit both are bounded (Barus by 1/alpha), so a load
that needs a larger q has no finite pressure; with the limit, q grows linearly beyond
``q(p_L)`` with slope ``mu_0 / mu(p_L)`` and every q has a finite pressure. ``p(q)`` is C^1 with
``dp/dq = mu(p) / mu_0``, which the Reynolds Jacobian uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import special

from crankdyn.errors import BearingError, SolverError

ROELANDS_P0 = 1.96e8  # [Pa] Roelands' reference pressure (Hamrock et al. 2004, eq. 4.11)
ROELANDS_C = 9.67  # ln(mu_inf) = -9.67 with mu in Pa s (ibid.)
VISCOSITY_LAWS = ("barus", "roelands")


@dataclass(frozen=True)
class Oil:
    """Lubricant properties.

    Parameters
    ----------
    viscosity
        Dynamic viscosity mu_0 at ambient pressure [Pa s].
    pressure_viscosity
        Pressure-viscosity coefficient alpha [1/Pa] (0: iso-viscous): Barus' alpha, or the
        initial slope of the Roelands law.
    cavitation_pressure
        Gauge pressure at which the film cavitates [Pa] (<= 0 and > -1 bar typically; ambient
        is 0 gauge).
    density
        Density [kg/m^3] (only reported; the film is incompressible).
    viscosity_law
        "barus" or "roelands" (module docstring).
    limiting_pressure
        Gauge pressure p_L [Pa] above which the viscosity stays at mu(p_L); None: no limit
        (then pressures beyond the law's finite reduced-pressure range raise SolverError).
    """

    viscosity: float
    pressure_viscosity: float = 0.0
    cavitation_pressure: float = 0.0
    density: float = 850.0
    viscosity_law: str = "barus"
    limiting_pressure: float | None = ROELANDS_P0

    def __post_init__(self) -> None:
        mu = float(self.viscosity)
        if not math.isfinite(mu) or mu <= 0.0:
            raise BearingError("oil.viscosity", f"must be > 0, got {self.viscosity!r}")
        a = float(self.pressure_viscosity)
        if not math.isfinite(a) or a < 0.0:
            raise BearingError("oil.pressure_viscosity", f"must be >= 0, got {a!r}")
        pc = float(self.cavitation_pressure)
        if not math.isfinite(pc) or pc > 0.0:
            raise BearingError(
                "oil.cavitation_pressure", f"must be <= 0 (gauge; ambient is 0), got {pc!r}"
            )
        if a > 0.0 and pc != 0.0:
            raise BearingError(
                "oil.cavitation_pressure", "must be 0 when a Barus coefficient is given"
            )
        if float(self.density) <= 0.0:
            raise BearingError("oil.density", f"must be > 0, got {self.density!r}")
        if self.viscosity_law not in VISCOSITY_LAWS:
            raise BearingError(
                "oil.viscosity_law", f"must be one of {VISCOSITY_LAWS}, got {self.viscosity_law!r}"
            )
        if self.viscosity_law == "roelands" and a > 0.0 and math.log(mu) + ROELANDS_C <= 0.0:
            raise BearingError("oil.viscosity", f"Roelands needs mu_0 > e^-9.67 Pa s, got {mu!r}")
        pl = self.limiting_pressure
        if pl is not None and (not math.isfinite(float(pl)) or float(pl) <= 0.0):
            raise BearingError("oil.limiting_pressure", f"must be > 0 or None, got {pl!r}")

    # ------------------------------------------------------------- law pieces
    @property
    def _roelands(self) -> tuple[float, float, float]:
        """(Zr, a = 1/Z, K) of the Roelands reduced pressure q = K [Q(a,Zr) - Q(a,Zr U)]."""
        zr = math.log(self.viscosity) + ROELANDS_C
        index = self.pressure_viscosity * ROELANDS_P0 / zr  # Hamrock et al. (2004) eq. 4.12
        a = 1.0 / index
        k = ROELANDS_P0 * a * math.exp(zr + special.gammaln(a) - a * math.log(zr))
        return zr, a, k

    def _log_mu_ratio(self, p: np.ndarray) -> np.ndarray:
        """ln(mu(p)/mu_0) of the unlimited law."""
        if self.viscosity_law == "barus":
            return self.pressure_viscosity * p
        zr, a, _ = self._roelands
        return zr * ((1.0 + np.maximum(p, -0.5 * ROELANDS_P0) / ROELANDS_P0) ** (1.0 / a) - 1.0)

    def _q_law(self, p: np.ndarray) -> np.ndarray:
        if self.viscosity_law == "barus":
            return -np.expm1(-self.pressure_viscosity * p) / self.pressure_viscosity
        zr, a, k = self._roelands
        u = (1.0 + np.maximum(p, -0.5 * ROELANDS_P0) / ROELANDS_P0) ** (1.0 / a)
        return k * (special.gammaincc(a, zr) - special.gammaincc(a, zr * u))

    def _p_law(self, q: np.ndarray) -> np.ndarray:
        """Inverse of the unlimited law; raises where q is beyond its finite range."""
        if self.viscosity_law == "barus":
            arg = self.pressure_viscosity * q
            q_max = 1.0 / self.pressure_viscosity
        else:
            zr, a, k = self._roelands
            q_max = k * special.gammaincc(a, zr)
            arg = q / q_max
        if arg.size and float(arg.max()) >= 1.0 - 1e-12:  # NaN: not (as np.any(arg >= ..))
            raise SolverError(
                f"{self.viscosity_law} viscosity: pressure unbounded (reduced pressure >= its "
                "limit); give the oil a limiting_pressure",
                residual=float(np.max(arg)),
            )
        if self.viscosity_law == "barus":
            return -np.log1p(-arg) / self.pressure_viscosity
        zqa = special.gammainccinv(a, special.gammaincc(a, zr) - q / k) / zr
        return ROELANDS_P0 * (zqa**a - 1.0)

    @cached_property
    def _limit(self) -> tuple[float, float, float] | None:
        """(p_L, q(p_L), mu(p_L)/mu_0) or None without a limit (computed once per oil)."""
        if self.limiting_pressure is None:
            return None
        pl = float(self.limiting_pressure)
        return pl, float(self._q_law(np.array(pl))), math.exp(float(self._log_mu_ratio(pl)))

    # ----------------------------------------------------------------- public
    def mu(self, p: np.ndarray) -> np.ndarray:
        """Viscosity at gauge pressure p [Pa s] (module docstring)."""
        p = np.asarray(p, dtype=float)
        if self.pressure_viscosity == 0.0:
            return np.full_like(p, self.viscosity)
        if self.limiting_pressure is not None:
            p = np.minimum(p, float(self.limiting_pressure))
        return self.viscosity * np.exp(self._log_mu_ratio(p))

    def reduced(self, p: np.ndarray | float) -> np.ndarray:
        """Reduced pressure q(p) = int_0^p mu_0/mu ds (q = p when alpha = 0)."""
        p = np.asarray(p, dtype=float)
        if self.pressure_viscosity == 0.0:
            return p.copy()
        lim = self._limit
        if lim is None:
            return self._q_law(p)
        pl, ql, ml = lim
        return np.where(p <= pl, self._q_law(np.minimum(p, pl)), ql + (p - pl) / ml)

    def pressure(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pressure p(q) and dp/dq = mu(p)/mu_0 from the reduced pressure.

        Raises SolverError where q has no finite pressure (only without a limiting pressure).
        """
        q = np.asarray(q, dtype=float)
        if self.pressure_viscosity == 0.0:
            return q.copy(), np.ones_like(q)
        lim = self._limit
        if lim is None:
            p = self._p_law(q)
            return p, np.exp(self._log_mu_ratio(p))
        pl, ql, ml = lim
        p = self._p_law(np.minimum(q, ql) * (1.0 - 1e-15))
        dpdq = np.exp(self._log_mu_ratio(np.minimum(p, pl)))
        above = q > ql  # linear beyond the limit (rare: only the where-calls it needs)
        if above.any():
            p = np.where(above, pl + (q - ql) * ml, p)
            dpdq = np.where(above, ml, dpdq)
        return p, dpdq
