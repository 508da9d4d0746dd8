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

from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg as sla

from crankdyn.errors import ConfigError, SolverError
from crankdyn.system.newmark_newton import (
    INCREMENT_GUARD,
    LOCAL_MIN_RESIDUAL,
    StepFailed,
    converged,
    damped_trial,
    evaluate,
    local_corrections,
    massless_groups,
    newton_matrix,
    residual_function,
)
from crankdyn.system.newmark_predictor import (
    PREDICTORS,
    Linearisation,
    linear_start,
    linearise,
    step_kinematics,
)


@runtime_checkable
class DynamicSystem(Protocol):
    """What the integrator needs from a system ``M a + g(t, u, v) = 0``.

    Optional methods, used when present: ``begin_step(t, u, v, h) -> DynamicSystem`` (the
    system for a step of size ``h`` from the converged state ``(t, u, v)``, with parameters
    lagged from that state, e.g. CRANKSYM's block stiffness at the previous reaction or a
    film's previous fill), ``angle(t) -> float`` (crank angle [deg] for messages),
    ``locate(r) -> int | None`` (the bearing owning the largest residual entry) and
    ``explicit_forces(t, u, v) -> g_cheap`` (the part of ``g`` that needs no expensive
    solve, e.g. all but the oil forces; the linear predictor differences it exactly).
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
    predictor
        Start iterate of each step's Newton loop: ``"newmark"`` (``u + h v + h^2 a / 2``)
        or ``"linear"`` (one linearly implicit step with the last converged tangent and the
        explicit force rate, :mod:`crankdyn.system.newmark_predictor`).
    increment_test
        Measure the ``utol`` test on the *next* Newton increment (solved with the current
        iterate's tangent, which the next iteration needs anyway: the current iterate's
        error estimate) instead of the last one, for a residual within ``10 rtol``
        (``newmark_newton.INCREMENT_GUARD``). Saves the last iteration where that one only
        polishes round-off; accepted residuals reach ``10 rtol``.
    local_film_steps
        Before each Newton step, up to 3 Newton steps on the one group of massless
        unknowns (e.g. one bearing's eccentricities) that holds > 80 % of ``||r||^2`` while
        the residual exceeds 1e-3 (:func:`~crankdyn.system.newmark_newton.local_corrections`):
        cheap where the system memoises its bearings' solves.
    """

    alpha: float = 0.0
    rtol: float = 1e-9
    utol: float = 1e-8
    max_iter: int = 25
    max_cuts: int = 8
    gamma: float | None = None
    beta: float | None = None
    reuse_jacobian: bool = False
    predictor: str = "newmark"
    increment_test: bool = False
    local_film_steps: bool = False

    def __post_init__(self) -> None:
        if self.predictor not in PREDICTORS:
            raise ConfigError("solver.predictor", f"must be one of {PREDICTORS}, "
                              f"got {self.predictor!r}")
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
    linearisation: Linearisation | None = None   # tangent, force rate; None on yielded steps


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


def _frozen(x: np.ndarray) -> np.ndarray:
    y = np.array(x, dtype=float)
    y.setflags(write=False)
    return y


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
        g, Ku, Cv = evaluate(system, t0, u0, v0)
    except StepFailed as exc:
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
    return State(t=float(t0), u=_frozen(u0), v=_frozen(v0), a=_frozen(a0), g=_frozen(g),
                 linearisation=Linearisation(K=_frozen(Ku), C=_frozen(Cv)))  # rate unknown


def _angle(system: DynamicSystem, t: float) -> float | None:
    fn: Callable[[float], float] | None = getattr(system, "angle", None)
    return float(fn(t)) if fn is not None else None


def _start(residual, system, s: State, h: float, opt: NewmarkOptions, M, c_a, c_v,
           a_hist, v_hist, u_newmark):
    """The start iterate, its residual evaluation and the fallback start: the linearly
    implicit one where asked and available, with the Newmark predictor as fallback (taken
    at once where the linear one fails to evaluate); else the Newmark one and None."""
    if opt.predictor == "linear":
        u = linear_start(system, s, h, opt.alpha, M, c_a, c_v, a_hist, v_hist)
        if u is not None:
            try:
                return u, residual(u), u_newmark
            except StepFailed:
                pass
    return u_newmark, residual(u_newmark), None


def _accepted(system: DynamicSystem, s: State, t1: float, u, v, a, g, Ku, Cv,
              opt: NewmarkOptions) -> State:
    """The converged state (with its linearisation for the linear predictor)."""
    lin = linearise(system, s, t1, u, v, g, Ku, Cv) if opt.predictor == "linear" else None
    return State(t=t1, u=_frozen(u), v=_frozen(v), a=_frozen(a), g=_frozen(g), u_prev=s.u,
                 h_prev=t1 - s.t, linearisation=lin)


def _one_step(system: DynamicSystem, s: State, h: float, opt: NewmarkOptions,
              cache: dict | None = None) -> tuple[State, int, float]:
    """One HHT/Newmark step of size ``h`` from ``s``; Newton on ``u_{n+1}``.

    Full Newton; with ``cache`` (``reuse_jacobian``) an earlier step's factorised matrix is
    tried first and refreshed when the residual contracts by less than 0.3 (modified
    Newton). Trial iterates whose forces fail are pulled back (:func:`damped_trial`). A
    system with ``settled`` must report its state settled. ``predictor``,
    ``increment_test``, ``local_film_steps``: :class:`NewmarkOptions`.
    """
    M = np.asarray(system.mass_matrix, float)
    al, t1, massless = opt.alpha, s.t + h, ~np.any(M != 0.0, axis=1)
    kinematics, c_a, c_v, u, a_hist, v_hist = step_kinematics(s, h, opt, massless)
    u_step = np.linalg.norm(h * s.v) + np.linalg.norm(0.5 * h * h * s.a)
    residual = residual_function(system, s, t1, M, al, kinematics)
    u, (a, v, g, Ku, Cv, r, rel), fallback = _start(residual, system, s, h, opt, M, c_a,
                                                    c_v, a_hist, v_hist, u)
    lu = cache["lu"] if cache and abs(cache["h"] - h) <= 1e-9 * h else None
    fresh, last_du = lu is None, np.inf
    settled = getattr(system, "settled", None)
    groups = massless_groups(Ku, Cv, massless) if opt.local_film_steps else []
    for it in range(opt.max_iter + 1):
        if groups and rel > LOCAL_MIN_RESIDUAL:
            u1, res1 = local_corrections(residual, u, (a, v, g, Ku, Cv, r, rel), groups,
                                         c_v, al)
            if u1 is not u:
                u, (a, v, g, Ku, Cv, r, rel) = u1, res1
                lu, fresh = (lu if cache is not None else None), False
        newton_du = None
        if opt.increment_test and opt.rtol < rel <= INCREMENT_GUARD * opt.rtol:
            if lu is None:
                lu, fresh = newton_matrix(c_a, M, al, Ku, Cv, c_v, rel, r, h, cache), True
            if fresh:                  # the next increment: this iterate's error estimate
                newton_du = sla.lu_solve(lu, -r)
                last_du = float(np.linalg.norm(newton_du))
        if converged(rel, last_du, u, max(np.linalg.norm(u - s.u), u_step, 1e-300), opt) and (
                settled is None or settled(t1, u, v)):
            return _accepted(system, s, t1, u, v, a, g, Ku, Cv, opt), it, rel
        if it == opt.max_iter:
            break
        if lu is None:
            lu, fresh = newton_matrix(c_a, M, al, Ku, Cv, c_v, rel, r, h, cache), True
        try:
            du, trial = damped_trial(residual, u, sla.lu_solve(lu, -r) if newton_du is None
                                     else newton_du, rel, fresh)
        except StepFailed as exc:
            raise StepFailed(exc.reason, rel, r) from exc
        if fallback is not None and trial[-1] > rel:   # Newton moves away from the linear
            u, (a, v, g, Ku, Cv, r, rel), fallback = fallback, residual(fallback), None
            lu, fresh, last_du = (lu if cache is not None else None), False, np.inf
            continue                                   # start: from the Newmark one instead
        fallback = None
        if not fresh and trial[-1] > 0.3 * rel:
            lu = None                                      # stale matrix: refactor here
            continue
        last_du = float(np.linalg.norm(du))
        u, (a, v, g, Ku, Cv, r, rel) = u + du, trial
        lu = lu if cache is not None else None   # full Newton: the new iterate's tangent
        fresh = False
    raise StepFailed(f"Newton did not converge in {opt.max_iter} iterations", rel, r)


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
    except StepFailed as exc:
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
        yield Step(index=k, state=replace(s, linearisation=None), iterations=its, cuts=cuts,
                   residual=rel, system=system)    # (the tangents stay internal: memory)
