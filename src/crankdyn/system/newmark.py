"""Implicit Newmark / HHT-alpha time integration with Newton–Raphson at every step.

CRANKSYM §6 integrates eq. (34a/b) with "a modified Newmark method with a Newton–Raphson
based iteration at each time step". Here the equations of motion are

    M a + g(t, u, v) = 0

with ``g`` every non-inertial force (internal minus external, nonlinear bearings included)
and its Jacobians ``dg/du``, ``dg/dv`` supplied analytically by the system. Massless rows of
``M`` (block and film unknowns) are allowed. The step is the HHT-alpha form of Newmark
(Hilber, Hughes & Taylor 1977)::

    M a_{n+1} + (1 + alpha) g_{n+1} - alpha g_n = 0,
    gamma = 1/2 - alpha,  beta = (1 - alpha)^2 / 4,  alpha in [-1/3, 0].

``alpha = 0`` (the default) is the average-acceleration (trapezoidal) Newmark rule: second
order, unconditionally stable, no numerical damping, energy-conserving for linear
undamped systems. A small negative ``alpha`` damps spurious high-frequency content (e.g.
of stiff films or massless block unknowns) while staying second order. The unknown of the
Newton loop is ``u_{n+1}``; a step that does not converge, or whose force evaluation fails
(e.g. an eccentricity beyond the clearance), is cut in halves, recursively, up to
``max_cuts`` levels; then :class:`~crankdyn.errors.SolverError` is raised. Results never
contain NaN.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg as sla

from crankdyn.errors import ConfigError, CrankdynError, SolverError


@runtime_checkable
class DynamicSystem(Protocol):
    """What the integrator needs from a system ``M a + g(t, u, v) = 0``.

    Optional methods, used when present: ``begin_step(t, u, v, h) -> DynamicSystem`` (the
    system for a step of size ``h`` from the converged state ``(t, u, v)``, with parameters
    lagged from that state, e.g. CRANKSYM's block stiffness at the previous reaction or a
    film's previous fill), ``angle(t) -> float`` (crank angle [deg] for messages) and
    ``locate(r) -> int | None`` (the bearing owning the largest residual entry).
    """

    mass_matrix: np.ndarray

    def forces(self, t: float, u: np.ndarray,
               v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``g``, ``dg/du``, ``dg/dv`` at ``(t, u, v)``."""
        ...


@dataclass(frozen=True)
class NewmarkOptions:
    """Settings of :func:`integrate`.

    Parameters
    ----------
    alpha
        HHT parameter in [-1/3, 0]; 0 is average acceleration.
    rtol
        Newton tolerance on the residual relative to the force level of the step.
    utol
        Newton tolerance on the last displacement increment relative to the step's motion.
    max_iter
        Newton iterations before a step is cut.
    max_cuts
        Levels of step halving before :class:`SolverError`.
    reuse_jacobian
        Keep the factorised Newton matrix between steps while it still contracts the
        residual (modified Newton): for (nearly) linear systems.
    gamma, beta
        Newmark parameters; default the HHT values ``1/2 - alpha`` and
        ``(1 - alpha)^2 / 4`` (``gamma > 1/2`` with ``alpha = 0`` damps but is first order).
    """

    alpha: float = 0.0
    rtol: float = 1e-9
    utol: float = 1e-8
    max_iter: int = 25
    max_cuts: int = 8
    gamma: float | None = None
    beta: float | None = None
    reuse_jacobian: bool = False

    def __post_init__(self) -> None:
        if not -1.0 / 3.0 <= self.alpha <= 0.0:
            raise ConfigError("solver.alpha", f"must be in [-1/3, 0], got {self.alpha}")
        if self.rtol <= 0 or self.utol <= 0:
            raise ConfigError("solver.tolerance", "must be > 0")
        if self.max_iter < 1 or self.max_cuts < 0:
            raise ConfigError("solver.max_iter", "max_iter must be >= 1 and max_cuts >= 0")
        gamma = 0.5 - self.alpha if self.gamma is None else float(self.gamma)
        beta = 0.25 * (1.0 - self.alpha) ** 2 if self.beta is None else float(self.beta)
        if gamma < 0.5 or beta < 0.5 * gamma:
            raise ConfigError("solver.newmark_beta", "need gamma >= 1/2 and beta >= gamma/2 "
                              f"(unconditional stability), got gamma {gamma}, beta {beta}")
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "beta", beta)


@dataclass(frozen=True)
class State:
    """A converged state of the integration (arrays are read-only copies)."""

    t: float
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    g: np.ndarray
    u_prev: np.ndarray | None = None  # displacements one step back (BDF2 of massless rows)
    h_prev: float | None = None       # size of the step that led here


@dataclass(frozen=True)
class Step:
    """One converged output step.

    ``iterations`` counts Newton iterations (linear solves) over all sub-steps; ``cuts`` the
    sub-steps beyond one; ``residual`` is the largest relative residual accepted;
    ``system`` the system of the last sub-step (with its lagged parameters, e.g. bearing
    film histories), to evaluate outputs at ``state`` consistently.
    """

    index: int
    state: State
    iterations: int
    cuts: int
    residual: float
    system: DynamicSystem | None = None

    @property
    def t(self) -> float:
        """Time [s]."""
        return self.state.t


class _StepFailed(Exception):
    def __init__(self, reason: str, residual: float | None, r: np.ndarray | None) -> None:
        super().__init__(reason)
        self.reason, self.residual, self.r = reason, residual, r


def _frozen(x: np.ndarray) -> np.ndarray:
    y = np.array(x, dtype=float)
    y.setflags(write=False)
    return y


def _evaluate(system: DynamicSystem, t: float, u: np.ndarray, v: np.ndarray):
    try:
        with np.errstate(over="ignore", invalid="ignore"):   # non-finite is checked below
            g, Ku, Cv = system.forces(t, u, v)
    except CrankdynError as exc:
        raise _StepFailed(f"force evaluation failed: {exc}", None, None) from exc
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(Ku)) and np.all(np.isfinite(Cv))):
        raise _StepFailed("non-finite forces", None, None)
    return np.asarray(g, float), np.asarray(Ku, float), np.asarray(Cv, float)


def initial_state(system: DynamicSystem, t0: float, u0: np.ndarray, v0: np.ndarray) -> State:
    """State at ``t0`` with the acceleration from the equations (zero on massless rows).

    Raises
    ------
    SolverError
        If the mass matrix restricted to its non-zero rows is singular, or forces fail.
    """
    M = np.asarray(system.mass_matrix, dtype=float)
    u0, v0 = np.asarray(u0, float), np.asarray(v0, float)
    try:
        g = _evaluate(system, t0, u0, v0)[0]
    except _StepFailed as exc:
        raise SolverError(f"initial state: {exc.reason}", angle=_angle(system, t0)) from exc
    massive = np.flatnonzero(np.any(M != 0.0, axis=1))
    a0 = np.zeros_like(u0)
    if massive.size:
        try:
            lu = sla.lu_factor(M[np.ix_(massive, massive)], check_finite=True)
            a0[massive] = sla.lu_solve(lu, -g[massive])
        except (sla.LinAlgError, ValueError) as exc:
            raise SolverError("singular mass matrix", angle=_angle(system, t0)) from exc
        if not np.all(np.isfinite(a0)):
            raise SolverError("singular mass matrix", angle=_angle(system, t0))
    return State(t=float(t0), u=_frozen(u0), v=_frozen(v0), a=_frozen(a0), g=_frozen(g))


def _angle(system: DynamicSystem, t: float) -> float | None:
    fn: Callable[[float], float] | None = getattr(system, "angle", None)
    return float(fn(t)) if fn is not None else None


def _factor(J: np.ndarray, rel: float, r: np.ndarray):
    d = np.sqrt(np.abs(np.diag(J)))
    J = np.where(np.abs(J) < 1e-15 * np.outer(d, d), 0.0, J)  # round-off breeds subnormals
    try:
        with warnings.catch_warnings():   # an exactly singular pivot is checked just below
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            lu = sla.lu_factor(J, check_finite=True)
    except (sla.LinAlgError, ValueError) as exc:
        raise _StepFailed("singular Newton matrix", rel, r) from exc
    if not np.all(np.isfinite(lu[0])) or np.any(np.diag(lu[0]) == 0.0):
        raise _StepFailed("singular Newton matrix", rel, r)
    return lu


def _velocity_rule(s: State, h: float, gamma: float, beta: float,
                   massless: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-row ``c_v``, ``v_hist`` with ``v_{n+1} = c_v (u_{n+1} - u_n) + v_hist``.

    Rows with mass: Newmark, ``c_v = gamma / (beta h)``. Massless rows (block and film
    unknowns: a first-order, damper-like subsystem) would ring under Newmark's velocity
    update (amplification -(1 - gamma/beta) ~ -1 per step: the velocity alternates in sign and
    the film's squeeze term with it), so they take the L-stable, second-order variable-step
    BDF2 derivative ``v = [(1+2w)/(1+w) u_{n+1} - (1+w) u_n + w^2/(1+w) u_{n-1}] / h``,
    ``w = h / h_{n-1}`` (backward Euler on a first step without history).
    """
    c_v = np.full(s.u.shape, gamma / (beta * h))
    v_hist = s.v * (1.0 - gamma / beta) + h * s.a * (1.0 - 0.5 * gamma / beta)
    if not massless.any():
        return c_v, v_hist
    if s.u_prev is None or not s.h_prev:
        c_v[massless], v_hist[massless] = 1.0 / h, 0.0
        return c_v, v_hist
    w = h / s.h_prev
    c_v[massless] = (1.0 + 2.0 * w) / ((1.0 + w) * h)
    v_hist[massless] = (w * w / ((1.0 + w) * h)) * (s.u_prev - s.u)[massless]
    return c_v, v_hist


def _step_kinematics(s: State, h: float, opt: NewmarkOptions, massless: np.ndarray):
    """``u_{n+1} -> (a, v)`` of one step: Newmark on rows with mass, BDF2 on massless rows
    (:func:`_velocity_rule`; their acceleration is 0), and the predictor."""
    c_a = 1.0 / (opt.beta * h * h)
    c_v, v_hist = _velocity_rule(s, h, opt.gamma, opt.beta, massless)
    a_hist = -s.v / (opt.beta * h) - (0.5 / opt.beta - 1.0) * s.a
    a_hist[massless] = 0.0

    def kinematics(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        du = u - s.u
        return np.where(massless, 0.0, c_a * du) + a_hist, c_v * du + v_hist

    predictor = s.u + h * s.v + np.where(massless, 0.0, 0.5 * h * h * s.a)
    return kinematics, c_a, c_v, predictor


def _converged(rel: float, it: int, last_du: float, u: np.ndarray, u_scale: float,
               opt: NewmarkOptions) -> bool:
    """Residual below ``rtol``, or (after an update) the increment at round-off or below
    ``utol`` of the step's motion with the residual within ``1e3 rtol``."""
    if rel <= opt.rtol:
        return True
    if it == 0:
        return False
    at_round_off = last_du <= 64 * np.finfo(float).eps * (np.linalg.norm(u) + 1e-300)
    return at_round_off or (last_du <= opt.utol * u_scale and rel <= 1e3 * opt.rtol)


def _damped_trial(residual, u: np.ndarray, du: np.ndarray, rel: float, fresh: bool):
    """The increment and its trial evaluation, halved (up to 6 times) while the forces
    cannot be evaluated or, with a fresh tangent, the residual grows more than 4x."""
    for k in range(6):
        step = du * 0.5**k
        try:
            trial = residual(u + step)
        except _StepFailed:
            trial = None
        if trial is not None and (trial[-1] <= 4.0 * rel or not fresh):
            break
    if trial is None:
        raise _StepFailed("forces fail along the Newton increment", rel, None)
    return step, trial          # the increment the trial was evaluated at


def _one_step(system: DynamicSystem, s: State, h: float, opt: NewmarkOptions,
              cache: dict | None = None) -> tuple[State, int, float]:
    """One HHT/Newmark step of size ``h`` from ``s``; Newton on ``u_{n+1}``.

    Full Newton (the tangent refactorised at every iterate); with ``cache``
    (``options.reuse_jacobian``) the factorised Newton matrix of an earlier step of the same
    size is tried first and refreshed when the residual contracts by less than 0.3 per
    iteration (modified Newton). A trial iterate whose forces cannot be evaluated is pulled
    back by halving the increment (:func:`_damped_trial`). A system with ``settled`` (film
    bearings holding a cavitation set) must also report its state settled.
    """
    M = np.asarray(system.mass_matrix, float)
    al = opt.alpha
    massless = ~np.any(M != 0.0, axis=1)
    kinematics, c_a, c_v, u = _step_kinematics(s, h, opt, massless)
    t1 = s.t + h
    u_step = np.linalg.norm(h * s.v) + np.linalg.norm(0.5 * h * h * s.a)

    def residual(u):
        a, v = kinematics(u)
        g, Ku, Cv = _evaluate(system, t1, u, v)
        with np.errstate(over="ignore", invalid="ignore"):
            r = M @ a + (1.0 + al) * g - al * s.g   # HHT-alpha
            scale = np.linalg.norm(M @ a) + np.linalg.norm(g) + np.linalg.norm(s.g) + 1e-30
            rel = float(np.linalg.norm(r) / scale)
        if not np.isfinite(rel):
            raise _StepFailed("non-finite residual", None, None)
        return a, v, g, Ku, Cv, r, rel

    a, v, g, Ku, Cv, r, rel = residual(u)
    lu = cache["lu"] if cache and abs(cache["h"] - h) <= 1e-9 * h else None
    fresh, last_du = lu is None, np.inf
    settled = getattr(system, "settled", None)
    for it in range(opt.max_iter + 1):
        u_scale = max(np.linalg.norm(u - s.u), u_step, 1e-300)
        if _converged(rel, it, last_du, u, u_scale, opt) and (
                settled is None or settled(t1, u, v)):
            return State(t=t1, u=_frozen(u), v=_frozen(v), a=_frozen(a), g=_frozen(g),
                         u_prev=s.u, h_prev=h), it, rel
        if it == opt.max_iter:
            break
        if lu is None:
            lu = _factor(c_a * M + (1.0 + al) * (Ku + Cv * c_v[None, :]), rel, r)
            fresh = True
            if cache is not None:
                cache.update(h=h, lu=lu)
        try:
            du, trial = _damped_trial(residual, u, sla.lu_solve(lu, -r), rel, fresh)
        except _StepFailed as exc:
            raise _StepFailed(exc.reason, rel, r) from exc
        if not fresh and trial[-1] > 0.3 * rel:
            lu = None                                      # stale matrix: refactor here
            continue
        last_du = float(np.linalg.norm(du))
        u = u + du
        a, v, g, Ku, Cv, r, rel = trial
        lu = lu if cache is not None else None   # full Newton: the new iterate's tangent
        fresh = False
    raise _StepFailed(f"Newton did not converge in {opt.max_iter} iterations", rel, r)


def _advance(system: DynamicSystem, s: State, h: float, opt: NewmarkOptions,
             depth: int, cache: dict | None = None
             ) -> tuple[State, int, int, float, DynamicSystem]:
    """Advance by ``h``; halve recursively on failure.

    Returns the state, iterations, cuts, largest residual and the system of the last
    sub-step (whose lagged parameters and bearing histories the next step continues).
    """
    begin = getattr(system, "begin_step", None)
    step_sys = system if begin is None else begin(s.t, s.u, s.v, h)
    try:
        s1, its, rel = _one_step(step_sys, s, h, opt, cache)
        return s1, its, 0, rel, step_sys
    except _StepFailed as exc:
        if depth >= opt.max_cuts:
            bearing = None
            locate = getattr(system, "locate", None)
            if locate is not None and exc.r is not None:
                bearing = locate(exc.r)
            raise SolverError(f"time step failed after {depth} cuts ({exc.reason})",
                              angle=_angle(system, s.t + h), bearing=bearing,
                              residual=exc.residual) from exc
    s_half, i1, c1, r1, sys1 = _advance(system, s, 0.5 * h, opt, depth + 1, cache)
    s_end, i2, c2, r2, sys2 = _advance(sys1, s_half, 0.5 * h, opt, depth + 1, cache)
    return s_end, i1 + i2, c1 + c2 + 1, max(r1, r2), sys2


def integrate(system: DynamicSystem, t0: float, u0: np.ndarray, v0: np.ndarray, dt: float,
              n_steps: int | None = None, options: NewmarkOptions | None = None,
              start: State | None = None) -> Iterator[Step]:
    """Integrate ``M a + g(t, u, v) = 0``, yielding every converged step.

    Parameters
    ----------
    system
        A :class:`DynamicSystem`.
    t0, u0, v0
        Initial time [s], displacements and velocities (ignored if ``start`` is given).
    dt
        Output step [s], > 0; internal sub-steps are used where a step must be cut.
    n_steps
        Number of steps to yield; ``None`` runs until the caller stops iterating.
    options
        :class:`NewmarkOptions`.
    start
        A converged :class:`State` to continue from (its acceleration is reused).

    Yields
    ------
    Step
        ``index`` 1, 2, ...; the state at ``t0 + index * dt``.

    Raises
    ------
    SolverError
        When a step fails after ``options.max_cuts`` halvings (names angle, bearing,
        residual).
    """
    opt = options or NewmarkOptions()
    if not dt > 0 or not np.isfinite(dt):
        raise ConfigError("solver.step", f"must be > 0, got {dt}")
    if n_steps is not None and n_steps < 0:
        raise ConfigError("solver.n_steps", f"must be >= 0, got {n_steps}")
    s = start if start is not None else initial_state(system, t0, u0, v0)
    base_t = s.t
    cache: dict | None = {} if opt.reuse_jacobian else None
    k = 0
    while n_steps is None or k < n_steps:
        k += 1
        h = base_t + k * dt - s.t
        s, its, cuts, rel, system = _advance(system, s, h, opt, 0, cache)
        yield Step(index=k, state=s, iterations=its, cuts=cuts, residual=rel, system=system)
