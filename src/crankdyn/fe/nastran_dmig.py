"""Nastran DMIG matrices (direct matrix input at grid points): read through pyNastran, write.

A DMIG matrix (MSC/NX Nastran Quick Reference Guide, bulk entry ``DMIG``) is a header entry
``DMIG NAME 0 IFO TIN TOUT POLAR - NCOL`` and one column entry per column with non-zero terms,
``DMIG NAME GJ CJ - G1 C1 A1 - G2 C2 A2 ...``: each term is addressed by the (grid,
component) pair of its row and of its column. ``IFO = 6`` is a symmetric matrix given by one
triangle (terms of both triangles are accepted if they agree), ``IFO = 1`` a square matrix
given in full. ``TIN = 1 | 2`` is real single / double precision; complex matrices, polar
input and rectangular forms are not mass or stiffness matrices and are refused.

Rows and columns are the union of the (grid, component) pairs met in all matrices read
together, sorted by grid then component (component 0: scalar point); index ``k`` of that
order is the matrix row ``k``.

:func:`write_dmig` writes fixed large-field (16-character) cards, real double precision
(``D`` exponent), upper triangle, ``IFO = 6``: 10 significant digits for negative and 11 for
positive terms, so a term carries a relative round-off of at most 5e-10.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError

__all__ = ["DmigMatrix", "assemble_dmig", "format_large_double", "read_dmig", "write_dmig"]

#: Relative agreement asked of the two triangles of a symmetric matrix that gives both.
SYMMETRY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class DmigMatrix:
    """The terms of one DMIG matrix: (grid, component) of row and column, value."""

    name: str
    form: int
    rows: np.ndarray  # (n, 2) int: grid, component
    cols: np.ndarray  # (n, 2) int
    values: np.ndarray  # (n,) float


def _pynastran_bdf(key: str):
    try:
        from pyNastran.bdf.bdf import BDF
    except ImportError:
        raise ConfigError(key, "DMIG files need the optional package pyNastran: "
                          "pip install \"crankdyn[nastran]\"") from None
    return BDF


def read_dmig(path: str | Path, names: Sequence[str], *,
              key: str = "crankshaft.imported") -> dict[str, DmigMatrix]:
    """The DMIG matrices ``names`` of a bulk-data or punch file (parsed by pyNastran).

    A file with ``BEGIN BULK`` is read as a full input deck, any other as bulk data only
    (a punch file). Names are compared case-insensitively.

    Raises
    ------
    ConfigError
        pyNastran missing, unreadable file, a matrix absent, or of a form or type that is not
        a real square / symmetric matrix.
    """
    BDF = _pynastran_bdf(key)
    path = Path(path)
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise ConfigError(key, f"cannot read DMIG file {path}: {exc}") from None
    model = BDF(debug=None)
    try:
        model.read_bdf(str(path), xref=False, validate=False,
                       punch="BEGIN BULK" not in text.upper())
    except Exception as exc:  # pyNastran raises many types on a bad deck
        raise ConfigError(key, f"cannot read DMIG file {path}: {type(exc).__name__}: "
                          f"{exc}") from None
    found = {str(name).strip().upper(): card for name, card in model.dmig.items()}
    out = {}
    for name in names:
        card = found.get(name.upper())
        if card is None:
            raise ConfigError(key, f"{path} has no DMIG matrix {name!r}; it has "
                              f"{sorted(found) or 'none'}")
        out[name] = _terms(card, path, key)
    return out


def _terms(card, path: Path, key: str) -> DmigMatrix:
    where = f"DMIG {card.name} in {path}"
    if card.matrix_form not in (1, 6):
        raise ConfigError(key, f"{where}: IFO = {card.matrix_form}; a mass or stiffness "
                          "matrix must be square (1) or symmetric (6)")
    if card.tin not in (1, 2) or card.is_complex:
        raise ConfigError(key, f"{where}: TIN = {card.tin}; only real matrices (1, 2)")
    rows = np.asarray(card.GCi, dtype=np.int64).reshape(-1, 2)
    cols = np.asarray(card.GCj, dtype=np.int64).reshape(-1, 2)
    values = np.asarray(card.Real, dtype=float).ravel()
    if not (rows.shape[0] == cols.shape[0] == values.size):
        raise ConfigError(key, f"{where}: inconsistent terms")
    if not np.all(np.isfinite(values)):
        raise ConfigError(key, f"{where}: a term is not a finite number")
    return DmigMatrix(str(card.name), int(card.matrix_form), rows, cols, values)


def assemble_dmig(matrices: Sequence[DmigMatrix], *,
                  key: str = "crankshaft.imported") -> tuple[list[sp.csr_matrix], np.ndarray]:
    """Sparse matrices on the common sorted (grid, component) order, and that order.

    Returns ``([A_1, ...], labels)`` with ``labels[k] = (grid, component)`` of row ``k``.

    Raises
    ------
    ConfigError
        A term given twice, or the two triangles of a symmetric matrix disagree.
    """
    every = np.vstack([np.vstack([m.rows, m.cols]) for m in matrices])
    if np.any((every[:, 1] < 0) | (every[:, 1] > 6)) or np.any(every[:, 0] < 1):
        raise ConfigError(key, "DMIG: grids must be > 0 and components 0..6")
    codes = np.unique(every[:, 0] * 8 + every[:, 1])  # sorted by grid, then component
    labels = np.c_[codes // 8, codes % 8]

    def index(gc: np.ndarray) -> np.ndarray:
        return np.searchsorted(codes, gc[:, 0] * 8 + gc[:, 1])

    n = labels.shape[0]
    out = []
    for m in matrices:
        i, j = index(m.rows), index(m.cols)
        pair = i * n + j
        if np.unique(pair).size != pair.size:
            raise ConfigError(key, f"DMIG {m.name}: a term (row, column) is given twice")
        out.append(_symmetric(m, i, j, n, key) if m.form == 6 else
                   sp.csr_matrix((m.values, (i, j)), shape=(n, n)))
    return out, labels


def _symmetric(m: DmigMatrix, i: np.ndarray, j: np.ndarray, n: int, key: str) -> sp.csr_matrix:
    """IFO = 6: mirror the given triangle; a term given in both triangles must agree."""
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    pair = lo * n + hi
    unique, first, counts = np.unique(pair, return_index=True, return_counts=True)
    if np.any(counts > 1):
        both = np.flatnonzero(np.isin(pair, unique[counts > 1]))
        a = m.values[both]
        order = np.argsort(pair[both], kind="stable")
        a = a[order].reshape(-1, 2)
        scale = max(float(np.abs(m.values).max()), 1e-300)
        worst = float(np.abs(a[:, 0] - a[:, 1]).max())
        if worst > SYMMETRY_TOLERANCE * scale:
            raise ConfigError(key, f"DMIG {m.name} (IFO = 6) gives A(i, j) and A(j, i) with "
                              f"different values (max difference {worst:.3e})")
    r, c, v = lo[first], hi[first], m.values[first]
    off = r != c
    return sp.csr_matrix((np.r_[v, v[off]], (np.r_[r, c[off]], np.r_[c, r[off]])),
                         shape=(n, n))


def format_large_double(value: float) -> str:
    """A real in at most 16 characters, double precision (``D`` exponent), most digits."""
    for digits in range(10 if value >= 0 else 9, 0, -1):
        text = f"{value:.{digits}E}".replace("E", "D")
        if len(text) <= 16:
            return text
    raise ValueError(f"cannot write {value!r} in 16 characters")


def write_dmig(path: str | Path, matrices: Mapping[str, sp.spmatrix],
               labels: np.ndarray) -> Path:
    """Write symmetric ``matrices`` (name -> n x n) as DMIG, IFO = 6, upper triangle.

    ``labels[k] = (grid, component)`` of row and column ``k``. Large-field fixed format,
    one term per continuation line (module docstring for the precision).
    """
    path = Path(path)
    labels = np.asarray(labels, dtype=np.int64)
    lines = ["$ DMIG matrices written by crankdyn (large field, real double precision)"]
    for name, A in matrices.items():
        if len(name) > 8 or not name.isalnum():
            raise ValueError(f"DMIG name must be 1-8 letters or digits, got {name!r}")
        upper = sp.triu(sp.csc_matrix(A)).tocsc()
        upper.eliminate_zeros()
        upper.sort_indices()
        lines += [f"DMIG*   {name:>16}{0:>16}{6:>16}{2:>16}", f"*       {2:>16}"]
        for col in range(upper.shape[1]):
            start, stop = upper.indptr[col], upper.indptr[col + 1]
            if start == stop:
                continue
            g, c = labels[col]
            lines.append(f"DMIG*   {name:>16}{g:>16}{c:>16}")
            for row, value in zip(upper.indices[start:stop], upper.data[start:stop],
                                  strict=True):
                gi, ci = labels[row]
                lines.append(f"*       {gi:>16}{ci:>16}{format_large_double(value):>16}")
    path.write_text("\n".join(lines) + "\n")
    return path
