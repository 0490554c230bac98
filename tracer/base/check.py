"""Self-check of a mechanism: names, ``home()``, and every analytic Jacobian against finite differences.

:func:`check_mechanism` is what to run after writing a mechanism (see
``docs/mechanisms.md``): it finds the wrong sign or the forgotten term before a
map silently goes astray, and names the function and the entry that disagree.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from tracer.base.errors import TracerError
from tracer.base.mechanism import Mechanism, ParallelMechanism, SerialMechanism

__all__ = ["MechanismCheck", "MechanismCheckError", "check_mechanism"]


class MechanismCheckError(TracerError, ValueError):
    """A mechanism whose names, home or Jacobians are inconsistent (``check_mechanism(m, strict=True)``)."""


@dataclass
class MechanismCheck:
    """What :func:`check_mechanism` found: ``ok`` and one line per problem."""

    name: str
    problems: list[str] = field(default_factory=list)
    #: Configurations the Jacobians were compared at.
    points: int = 0
    #: Largest relative disagreement of any Jacobian entry.
    worst: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.problems

    def __str__(self) -> str:
        if self.ok:
            return f"{self.name}: ok ({self.points} configurations, largest Jacobian disagreement {self.worst:.2g})"
        return f"{self.name}: {len(self.problems)} problem(s):\n  " + "\n  ".join(self.problems)


def _fd(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, rows: int, step: float) -> np.ndarray:
    out = np.zeros((rows, x.size))
    for j in range(x.size):
        h = step * (1.0 + abs(float(x[j])))
        e = np.zeros_like(x)
        e[j] = h
        out[:, j] = (np.asarray(f(x + e), float) - np.asarray(f(x - e), float)) / (2.0 * h)
    return out


class _Checker:
    def __init__(self, m: Mechanism, rtol: float, step: float) -> None:
        self.m, self.rtol, self.step = m, rtol, step
        self.report = MechanismCheck(getattr(m, "name", type(m).__name__))

    def problem(self, text: str) -> None:
        self.report.problems.append(text)

    def compare(self, func: str, what: str, analytic: object, numeric: np.ndarray, rows: tuple[str, ...],
                cols: tuple[str, ...], at: str) -> None:
        """One Jacobian block: shape, finiteness, then the worst entry."""
        a = np.asarray(analytic, float)
        if a.shape != numeric.shape:
            self.problem(f"{func}: {what} has shape {a.shape}; expected {numeric.shape} ({len(rows)} x {len(cols)})")
            return
        if a.size == 0:
            return
        if not np.all(np.isfinite(a)):
            i, j = map(int, np.argwhere(~np.isfinite(a))[0])
            self.problem(f"{func}: {what}[{i}, {j}] (d {rows[i]} / d {cols[j]}) is {a[i, j]} at {at}")
            return
        scale = max(1.0, float(np.max(np.abs(numeric))))
        err = np.abs(a - numeric) / (self.rtol * (scale + np.abs(numeric)))
        i, j = map(int, np.unravel_index(int(np.argmax(err)), err.shape))
        self.report.worst = max(self.report.worst, float(np.abs(a - numeric)[i, j] / scale))
        if err[i, j] > 1.0:
            self.problem(
                f"{func}: {what}[{i}, {j}] (d {rows[i]} / d {cols[j]}) = {a[i, j]:.9g} analytic, "
                f"{numeric[i, j]:.9g} by finite differences at {at}"
            )

    def same(self, func: str, what: str, a: object, b: np.ndarray, at: str) -> None:
        arr = np.asarray(a, float)
        if arr.shape != b.shape or not np.allclose(arr, b, rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(b), initial=0.0)))):
            self.problem(f"{func}: {what} differs from the separate call at {at}")


def _check_names(c: _Checker) -> None:
    m = c.m
    groups = {"output_names": m.output_names, "input_names": m.input_names, "intermediate_names": m.intermediate_names}
    seen: dict[str, str] = {}
    for attr, names in groups.items():
        if not isinstance(names, tuple) or not all(isinstance(n, str) and n for n in names):
            c.problem(f"names: {attr} = {names!r} must be a tuple of non-empty strings")
            continue
        for n in names:
            if n in seen:
                c.problem(f"names: {n!r} appears in both {seen[n]} and {attr}" if seen[n] != attr
                          else f"names: {n!r} appears twice in {attr}")
            seen[n] = attr
    if not m.output_names:
        c.problem("names: output_names is empty; give the working point's coordinates, e.g. ('x', 'y')")
    if not m.input_names:
        c.problem("names: input_names is empty; give one name per actuator")
    for attr, sub, of in (("angle_names", m.angle_names, m.intermediate_names),
                          ("input_angle_names", m.input_angle_names, m.input_names)):
        extra = [n for n in sub if n not in of]
        if extra:
            c.problem(f"names: {attr} {extra} are not among {list(of)}")
    if m.input_limits.size != m.n_inputs:
        c.problem(f"limits: input_limits has {m.input_limits.size} entries for {m.n_inputs} inputs {list(m.input_names)}")
    if m.intermediate_limits.size != m.n_intermediates:
        c.problem(f"limits: intermediate_limits has {m.intermediate_limits.size} entries for "
                  f"{m.n_intermediates} intermediates {list(m.intermediate_names)}")
    if isinstance(m, ParallelMechanism):
        lo, hi = m.constraint_limits()
        n = len(m.constraint_names)
        if np.size(lo) != n or np.size(hi) != n:
            c.problem(f"names: constraint_names has {n} names but constraint_limits() gives {np.size(lo)} minima "
                      f"and {np.size(hi)} maxima")


def _within(c: _Checker, what: str, values: np.ndarray, lo: np.ndarray, hi: np.ndarray, names: tuple[str, ...]) -> None:
    tol = 1e-9 * max(1.0, float(np.max(np.abs(np.concatenate([lo[np.isfinite(lo)], hi[np.isfinite(hi)], [0.0]])))))
    for i, (x, a, b) in enumerate(zip(values, lo, hi)):
        if not (a - tol <= x <= b + tol):
            name = names[i] if i < len(names) else f"#{i}"
            c.problem(f"home: {what} {name} = {x:.9g} is outside its limits [{a:g}, {b:g}]; home() must lie within the limits")


def _check_home(c: _Checker) -> tuple[np.ndarray, np.ndarray] | None:
    m = c.m
    try:
        a, w = m.home()  # type: ignore[attr-defined]
    except TracerError as exc:
        c.problem(f"home: raised {type(exc).__name__}: {exc}")
        return None
    a, w = np.asarray(a, float), np.asarray(w, float)
    first, n_first = ("u", m.n_outputs) if isinstance(m, ParallelMechanism) else ("v", m.n_inputs)
    if a.shape != (n_first,) or w.shape != (m.n_intermediates,):
        c.problem(f"home: returned shapes {a.shape} and {w.shape}; expected ({n_first},) for {first} and "
                  f"({m.n_intermediates},) for w")
        return None
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(w))):
        c.problem(f"home: returned non-finite values {first} = {a.tolist()}, w = {w.tolist()}")
        return None
    lim = m.input_limits
    if isinstance(m, ParallelMechanism):
        _within(c, "input", np.asarray(m.inputs(a, w), float), lim.lo, lim.hi, m.input_names)
        if m.constraint_names:
            lo, hi = m.constraint_limits()
            _within(c, "constraint", np.asarray(m.constraints(a, w)[0], float), np.asarray(lo, float),
                    np.asarray(hi, float), m.constraint_names)
    else:
        _within(c, "input", a, lim.lo, lim.hi, m.input_names)
    il = m.intermediate_limits
    _within(c, "intermediate", w, il.lo, il.hi, m.intermediate_names)
    return a, w


def _check_parallel(c: _Checker, m: ParallelMechanism, u: np.ndarray, w: np.ndarray) -> None:
    at = f"u = {np.round(u, 6).tolist()}, w = {np.round(w, 6).tolist()}"
    nv = m.n_inputs
    v = np.asarray(m.inputs(u, w), float)
    if v.shape != (nv,):
        c.problem(f"inputs: returned shape {v.shape}; expected ({nv},)")
        return
    num_u = _fd(lambda x: m.inputs(x, w), u, nv, c.step)
    num_w = _fd(lambda x: m.inputs(u, x), w, nv, c.step)
    du, dw = m.inputs_jacobian(u, w)
    c.compare("inputs_jacobian", "dv/du", du, num_u, m.input_names, m.output_names, at)
    c.compare("inputs_jacobian", "dv/dw", dw, num_w, m.input_names, m.intermediate_names, at)
    v2, du2, dw2 = m.inputs_with_jacobian(u, w)
    c.same("inputs_with_jacobian", "v", v2, v, at)
    c.compare("inputs_with_jacobian", "dv/du", du2, num_u, m.input_names, m.output_names, at)
    c.compare("inputs_with_jacobian", "dv/dw", dw2, num_w, m.input_names, m.intermediate_names, at)
    nc = len(m.constraint_names)
    cv, dcu, dcw = m.constraints(u, w)
    if np.size(cv) != nc:
        c.problem(f"constraints: returned {np.size(cv)} values for constraint_names {list(m.constraint_names)}")
        return
    if nc:
        c.compare("constraints", "dc/du", dcu, _fd(lambda x: m.constraints(x, w)[0], u, nc, c.step),
                  m.constraint_names, m.output_names, at)
        c.compare("constraints", "dc/dw", dcw, _fd(lambda x: m.constraints(u, x)[0], w, nc, c.step),
                  m.constraint_names, m.intermediate_names, at)
    if type(m).rows_with_jacobian is not ParallelMechanism.rows_with_jacobian:
        # an own one-pass evaluation (the tracer's hot path) must equal the separate calls it replaces
        for modes in (False, True):
            g, dg = m.rows_with_jacobian(u, w, modes)
            g0, dg0 = ParallelMechanism.rows_with_jacobian(m, u, w, modes)
            c.same("rows_with_jacobian", f"the values (modes={modes})", g, g0, at)
            c.same("rows_with_jacobian", f"the Jacobian (modes={modes})", dg, dg0, at)


def _check_serial(c: _Checker, m: SerialMechanism, v: np.ndarray, w: np.ndarray) -> None:
    at = f"v = {np.round(v, 6).tolist()}, w = {np.round(w, 6).tolist()}"
    nu = m.n_outputs
    u = np.asarray(m.outputs(v, w), float)
    if u.shape != (nu,):
        c.problem(f"outputs: returned shape {u.shape}; expected ({nu},)")
        return
    num_v = _fd(lambda x: m.outputs(x, w), v, nu, c.step)
    num_w = _fd(lambda x: m.outputs(v, x), w, nu, c.step)
    dv, dw = m.outputs_jacobian(v, w)
    c.compare("outputs_jacobian", "du/dv", dv, num_v, m.output_names, m.input_names, at)
    c.compare("outputs_jacobian", "du/dw", dw, num_w, m.output_names, m.intermediate_names, at)
    u2, dv2, dw2 = m.outputs_with_jacobian(v, w)
    c.same("outputs_with_jacobian", "u", u2, u, at)
    c.compare("outputs_with_jacobian", "du/dv", dv2, num_v, m.output_names, m.input_names, at)
    c.compare("outputs_with_jacobian", "du/dw", dw2, num_w, m.output_names, m.intermediate_names, at)


def check_mechanism(m: Mechanism, samples: int = 4, seed: int = 0, spread: float = 0.05, rtol: float = 1e-5,
                    step: float = 1e-6, strict: bool = False) -> MechanismCheck:
    """Check a mechanism's names, its ``home()`` and every analytic Jacobian.

    Parameters
    ----------
    m : Mechanism
    samples : int
        Configurations besides ``home()`` at which Jacobians are compared: home
        moved by random offsets of relative size ``spread`` (seeded by ``seed``).
    rtol : float
        Allowed disagreement of an entry, relative to the block's largest entry.
    step : float
        Relative step of the central finite differences.
    strict : bool
        Raise :class:`MechanismCheckError` (a ``TracerError``) listing the problems.

    Returns
    -------
    MechanismCheck
        ``ok`` and the problems, each naming the function, the block and the
        entry, e.g. ``inputs_jacobian: dv/du[2, 0] (d l3 / d x) = ...``.

    Examples
    --------
    >>> from tracer.mechanisms import PlanarStewart
    >>> check_mechanism(PlanarStewart()).ok
    True
    """
    c = _Checker(m, rtol, step)
    _check_names(c)
    home = _check_home(c)
    if home is not None:
        a, w = home
        rng = np.random.default_rng(seed)
        points = [(a, w)] + [(a + spread * (1.0 + np.abs(a)) * rng.standard_normal(a.size),
                              w + spread * (1.0 + np.abs(w)) * rng.standard_normal(w.size)) for _ in range(samples)]
        for x, y in points:
            if isinstance(m, ParallelMechanism):
                _check_parallel(c, m, x, y)
            elif isinstance(m, SerialMechanism):
                _check_serial(c, m, x, y)
        c.report.points = len(points)
    seen: set[str] = set()
    kept = []
    for p in c.report.problems:  # one line per function, block and entry (the first configuration's)
        key = p.split(" = ")[0].split(" at ")[0]
        if key not in seen:
            seen.add(key)
            kept.append(p)
    c.report.problems = kept
    if strict and not c.report.ok:
        raise MechanismCheckError(str(c.report))
    return c.report
