"""Greenwood--Tripp asperity contact between rough shell and journal.

Contact pressure (Greenwood & Tripp 1970, with the usual statistical constants)::

    p_c(h) = K' E' F_{5/2}(h / sigma),   K' = (16 sqrt(2) pi / 15) (eta beta sigma)^2
                                                 sqrt(sigma / beta)

with the composite RMS roughness ``sigma``, the asperity density x radius product
``eta beta sigma`` (the roughness parameter, typically 0.03--0.07), the asperity slope
parameter ``sigma / beta`` (typically 1e-4--1e-2) and the composite modulus ``E'``. The
integral F_{5/2} is the curve fit of Patir & Cheng / Hu et al. (1994)::

    F_{5/2}(H) = 4.4086e-5 (4 - H)^6.804   for H < 4, else 0,

which is C^6 at H = 4 and stays finite and smooth for H <= 0, so a journal that touches its
shell gives a finite, smooth force. The hydrodynamic solver meanwhile sees the regularised
film ``h_r = (h + sqrt(h^2 + 4 h_0^2)) / 2`` with ``h_0 = film_floor * sigma``, which is
positive for every h and equals h to within ``h_0^2 / h`` where the film is thick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crankdyn.errors import BearingError

F52_COEFF = 4.4086e-5  # Hu et al. (1994) fit of the Greenwood-Tripp integral F_{5/2}
F52_EXPONENT = 6.804
F52_CUTOFF = 4.0


@dataclass(frozen=True)
class GreenwoodTripp:
    """Greenwood--Tripp rough-contact parameters.

    Parameters
    ----------
    sigma
        Composite RMS roughness [m].
    modulus
        Composite elastic modulus E' [Pa], ``1/E' = (1-nu1^2)/E1 + (1-nu2^2)/E2``.
    roughness_parameter
        eta beta sigma [-].
    slope_parameter
        sigma / beta [-].
    friction_coefficient
        Boundary friction coefficient of asperity contact [-].
    film_floor
        Regularisation h_0 / sigma of the film the Reynolds solver sees [-].
    """

    sigma: float
    modulus: float
    roughness_parameter: float = 0.04
    slope_parameter: float = 0.001
    friction_coefficient: float = 0.1
    film_floor: float = 0.05

    def __post_init__(self) -> None:
        for name in ("sigma", "modulus", "roughness_parameter", "slope_parameter", "film_floor"):
            v = float(getattr(self, name))
            if not math.isfinite(v) or v <= 0.0:
                raise BearingError(f"contact.{name}", f"must be > 0, got {v!r}")
        mu = float(self.friction_coefficient)
        if not math.isfinite(mu) or mu < 0.0:
            raise BearingError("contact.friction_coefficient", f"must be >= 0, got {mu!r}")

    @property
    def k_prime(self) -> float:
        """K' = (16 sqrt 2 pi / 15) (eta beta sigma)^2 sqrt(sigma / beta)."""
        return (
            (16.0 * math.sqrt(2.0) * math.pi / 15.0)
            * self.roughness_parameter**2
            * math.sqrt(self.slope_parameter)
        )


def contact_parameters(model: GreenwoodTripp) -> tuple[float, float, float, float, float]:
    """Constants of :func:`regularised_film` and :func:`contact_pressure`.

    Returns
    -------
    tuple of float
        (h_0, sigma, K' E' 4.4086e-5, 6.804, 4): film floor [m], roughness [m], scale of
        the asperity pressure [Pa], exponent and cut-off H of the F_{5/2} fit.
    """
    return (float(model.film_floor * model.sigma), float(model.sigma),
            float(model.k_prime * model.modulus * F52_COEFF), F52_EXPONENT, F52_CUTOFF)


def contact_pressure(model: GreenwoodTripp, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Asperity pressure p_c(h) [Pa] and its derivative dp_c/dh [Pa/m]."""
    big_h = np.asarray(h, dtype=float) / model.sigma
    gap = np.maximum(F52_CUTOFF - big_h, 0.0)
    scale = contact_parameters(model)[2]
    gap_m1 = gap ** (F52_EXPONENT - 1.0)  # one power for both: gap^E = gap^(E-1) gap
    p = scale * gap_m1 * gap
    dp = -scale * F52_EXPONENT * gap_m1 / model.sigma
    return p, dp


def regularised_film(model: GreenwoodTripp | None, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Film the Reynolds solver sees and its derivative with respect to h.

    Without a contact model the film is returned unchanged (the caller checks h > 0).
    """
    h = np.asarray(h, dtype=float)
    if model is None:
        return h, np.ones_like(h)
    h0 = model.film_floor * model.sigma
    root = np.sqrt(h * h + 4.0 * h0 * h0)
    return 0.5 * (h + root), 0.5 * (1.0 + h / root)
