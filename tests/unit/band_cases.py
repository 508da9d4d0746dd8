"""Dense <-> row-major band conversions shared by the band-LU tests
(``crankdyn.bearings.reynolds.band_lu`` storage: ``A[r, c]`` at ``band[r, c - r + k]``,
shape ``(n, 2k + 1 + PAD)``)."""

from __future__ import annotations

import numpy as np

from crankdyn.bearings.reynolds import band_lu


def dense_to_band(dense: np.ndarray, k: int) -> np.ndarray:
    """Row-major band (n, 2k+1+PAD) of a dense matrix of half-bandwidth ``k``."""
    n = dense.shape[0]
    band = np.zeros((n, 2 * k + 1 + band_lu.PAD))
    for r in range(n):
        lo, hi = max(r - k, 0), min(r + k, n - 1)
        band[r, lo - r + k : hi - r + k + 1] = dense[r, lo : hi + 1]
    return band


def band_to_dense(band: np.ndarray, k: int) -> np.ndarray:
    """Dense matrix (n, n) of a row-major band (the PAD columns dropped)."""
    n = band.shape[0]
    dense = np.zeros((n, n))
    for r in range(n):
        lo, hi = max(r - k, 0), min(r + k, n - 1)
        dense[r, lo : hi + 1] = band[r, lo - r + k : hi - r + k + 1]
    return dense
