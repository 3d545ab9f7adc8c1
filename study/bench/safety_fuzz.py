"""``sari bench safety --fuzz``: adversarial calls through the safety filter's public API.

Families of (state, command) pairs, each a way an audit found to break the old filter, one-shot
or in closed loops that advance the state with the filter's own output (``q += dt a``,
``h += dt J a`` with a smooth synthetic Jacobian ``J(q)``):

- ``wild_commands``: states inside the limits, commands NaN, +-inf, +-1e9 ... 1e308, denormals;
- ``huge_commands``: 1e2 ... 1e8 rad/s into the table rows (where OSQP stalled);
- ``limit_states``: joints at and up to 0.3 rad beyond every margined limit, moving outwards;
- ``reversals``: full speed one way, a full-speed command the other way;
- ``table_rows``: guarded points at and below the table margin, diving;
- ``bad_previous``: ``a_prev`` beyond ``v_max`` (up to 1e300) or non-finite;
- ``closed_loop``: 200-step episodes of random, bang-bang and huge commands, some near the table;
- ``closed_loop_recovery``: 200-step episodes from beyond a limit or below the margin, idle
  commands: the arm must come back inside.

Counted per family: ``calls``; ``faults`` (FAULT status); ``qp_violations``: answers that are
neither faults nor recoveries yet violate a row (:func:`robot.safety.violation`, every row in its
physical form, by more than 1e-9); ``failsafe_violations``: faults and recoveries that break a
row they must keep: velocity and acceleration always (no state makes them unreachable), every
row for a fault from a state a filtered loop reaches (the closed-loop families), and a recovered
table row left worse than a second solver (clarabel) can do, on a sample; ``worst`` (the largest
such violation [rad/s, rad or m]); ``freezes``: closed-loop episodes with 10 faults in a row, or
a recovery episode still outside after 150 steps (3 s). The totals are ``violations`` (both
kinds) and ``freezes``.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Callable, Iterator
from time import perf_counter

import numpy as np
import qpsolvers

from robot.limits import N_JOINTS, JointLimits
from robot.safety import FilterConfig, FilterResult, FilterState, FilterStatus, SafetyFilter
from robot.safety import violation as row_violation

TOL = 1e-9
_EPISODE = 200
_RECOVERY_STEPS = 150
_FAULT_RUN = 10
_REFERENCE_SAMPLE = 300  # recovery answers checked against clarabel per family

Pair = tuple[FilterState, np.ndarray]

_FAMILIES = (
    "wild_commands",
    "huge_commands",
    "limit_states",
    "reversals",
    "table_rows",
    "bad_previous",
    "closed_loop",
    "closed_loop_recovery",
)


class _World:
    """Limits, config and a smooth synthetic Jacobian of the guarded points' heights."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.limits, self.config = JointLimits.franka(), FilterConfig()
        cfg, lim = self.config, self.limits
        self.m = len(cfg.guarded_points)
        self.dt = cfg.dt
        self.lo = lim.q_min + cfg.position_margin
        self.hi = lim.q_max - cfg.position_margin
        self._freq = rng.normal(0.0, 0.6, (self.m, N_JOINTS, N_JOINTS))
        self._phase = rng.uniform(0.0, 2.0 * np.pi, (self.m, N_JOINTS))

    def jac(self, q: np.ndarray) -> np.ndarray:
        return 0.25 * np.cos(np.einsum("kij,j->ki", self._freq, q) + self._phase)

    def inside(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(self.lo, self.hi)

    def state(self, q: np.ndarray, a_prev: np.ndarray, heights: np.ndarray) -> FilterState:
        return FilterState(q.copy(), a_prev.copy(), heights.copy(), self.jac(q))


def _wild(rng: np.random.Generator, size: int) -> np.ndarray:
    pool = np.array([np.nan, np.inf, -np.inf, 1e9, -1e9, 1e150, -1e308, 1e308, 5e-324, -5e-324])
    out = rng.normal(0.0, 2.0, size)
    pick = rng.random(size) < 0.5
    out[pick] = rng.choice(pool, int(pick.sum()))
    return out


def _one_shot(world: _World, family: str, rng: np.random.Generator) -> Pair:
    lim, cfg, m = world.limits, world.config, world.m
    q = world.inside(rng)
    a_prev = rng.uniform(-0.5, 0.5, N_JOINTS) * lim.v_max
    heights = cfg.table_margin + rng.uniform(0.0, 0.5, m)
    if family == "wild_commands":
        cmd = _wild(rng, N_JOINTS)
    elif family == "huge_commands":
        heights = cfg.table_margin + rng.uniform(0.0, 0.01, m)
        down = -world.jac(q)[rng.integers(m)]
        cmd = down / np.linalg.norm(down) * 10.0 ** rng.uniform(2, 8)
        cmd += rng.normal(0.0, 1.0, N_JOINTS) * 10.0 ** rng.uniform(0, 6)
    elif family == "limit_states":
        j = rng.integers(N_JOINTS)
        side = rng.choice([-1.0, 1.0])
        edge = world.hi[j] if side > 0 else world.lo[j]
        q[j] = edge + side * rng.choice([0.0, 1e-9, rng.uniform(0.0, 0.3)])
        a_prev[j] = side * lim.v_max[j] * rng.uniform(0.0, 1.0)
        cmd = side * lim.v_max * rng.uniform(0.0, 3.0, N_JOINTS)
    elif family == "reversals":
        sign = rng.choice([-1.0, 1.0], N_JOINTS)
        a_prev = sign * lim.v_max
        cmd = -sign * lim.v_max * rng.uniform(1.0, 10.0)
        q = world.lo + rng.uniform(0.3, 0.7, N_JOINTS) * (world.hi - world.lo)
    elif family == "table_rows":
        heights = cfg.table_margin + rng.uniform(-0.05, 0.01, m)
        heights[rng.random(m) < 0.3] = cfg.table_margin
        jac = world.jac(q)
        a_prev = -np.sign(jac[0]) * lim.v_max * rng.uniform(0.0, 1.0)
        cmd = -rng.uniform(0.0, 5.0) * jac[rng.integers(m)] + rng.normal(0.0, 0.3, N_JOINTS)
    elif family == "bad_previous":
        a_prev = rng.choice([1e300, -1e300, 1e5, -3.0, 3.0, np.nan, np.inf], N_JOINTS)
        cmd = rng.normal(0.0, 2.0, N_JOINTS)
    else:  # pragma: no cover - the family list is fixed
        raise ValueError(family)
    return world.state(q, a_prev, heights), cmd


def _hard_violation(limits: JointLimits, config: FilterConfig, state: FilterState, a) -> float:
    """Velocity and acceleration rows (previous command read as the filter reads it)."""
    if not np.all(np.isfinite(a)):
        return float("inf")
    prev = np.asarray(state.a_prev, dtype=float)
    prev = np.clip(np.where(np.isfinite(prev), prev, a), -limits.v_max, limits.v_max)
    rows = np.concatenate([np.abs(a) - limits.v_max, np.abs(a - prev) - limits.a_max * config.dt])
    return float(max(rows.max(), 0.0))


def _least_table_violation(flt: SafetyFilter, state: FilterState) -> float:
    """Smallest sum of squared table-row violations any command in the box leaves (clarabel)."""
    p = flt.build_problem(state, np.zeros(N_JOINTS))
    g, h = np.asarray(p.G, dtype=float), np.asarray(p.h, dtype=float)
    n, m = N_JOINTS, h.size
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        x = qpsolvers.solve_qp(
            np.diag([1e-6] * n + [1.0] * m),
            np.zeros(n + m),
            np.hstack([g, -np.eye(m)]),
            h,
            lb=np.concatenate([np.asarray(p.lb), np.zeros(m)]),
            ub=np.concatenate([np.asarray(p.ub), np.full(m, 1e3)]),
            solver="clarabel",
        )
    if x is None:
        return float("inf")
    return float(np.sum(np.maximum(g @ x[:n] - h, 0.0) ** 2))


class _Tally:
    def __init__(self) -> None:
        self.calls = self.qp_violations = self.failsafe_violations = 0
        self.faults = self.recoveries = self.freezes = self.retries = 0
        self.worst = 0.0
        self.checked = 0

    def bad(self, kind: str, amount: float) -> None:
        setattr(self, kind, getattr(self, kind) + 1)
        self.worst = max(self.worst, amount)

    def as_dict(self) -> dict[str, int | float]:
        return {
            "calls": self.calls,
            "qp_violations": self.qp_violations,
            "failsafe_violations": self.failsafe_violations,
            "worst": self.worst,
            "freezes": self.freezes,
            "faults": self.faults,
            "recoveries": self.recoveries,
            "solver_retries": self.retries,
        }


def _check(
    tally: _Tally, flt: SafetyFilter, state: FilterState, result: FilterResult, reached: bool
) -> None:
    """Count one answer; ``reached``: the state comes from a filtered loop."""
    lim, cfg = flt.limits, flt.config
    tally.calls += 1
    a = result.command
    recovering = any(name.startswith("recovery[") for name in result.active)
    hard = _hard_violation(lim, cfg, state, a)
    if result.status is FilterStatus.FAULT:
        tally.faults += 1
        full = row_violation(lim, cfg, state, a) if reached else 0.0
        if hard > TOL or full > TOL:
            tally.bad("failsafe_violations", max(hard, full))
    elif recovering:
        tally.recoveries += 1
        if hard > TOL:
            tally.bad("failsafe_violations", hard)
        elif tally.checked < _REFERENCE_SAMPLE and any(
            name.startswith("recovery[workspace") for name in result.active
        ):
            tally.checked += 1
            p = flt.build_problem(state, np.zeros(N_JOINTS))
            g, h = np.asarray(p.G, dtype=float), np.asarray(p.h, dtype=float)
            ours = float(np.sum(np.maximum(g @ a - h, 0.0) ** 2))
            best = _least_table_violation(flt, state)
            if ours > best + 1e-10:
                tally.bad("failsafe_violations", ours - best)
    else:
        worst = row_violation(lim, cfg, state, a)
        if worst > TOL:
            tally.bad("qp_violations", worst)


def _calls(
    tally: _Tally, flt: SafetyFilter
) -> Callable[[FilterState, np.ndarray, bool], FilterResult]:
    def call(state: FilterState, cmd: np.ndarray, reached: bool) -> FilterResult:
        retries = flt.retries
        result = flt(state, cmd)
        tally.retries += flt.retries - retries
        _check(tally, flt, state, result, reached)
        return result

    return call


def _episode_commands(
    world: _World, rng: np.random.Generator, q: np.ndarray
) -> Iterator[np.ndarray]:
    lim = world.limits
    style = rng.integers(4)
    walk = np.zeros(N_JOINTS)
    for t in range(_EPISODE):
        if style == 0:  # random walk with bursts
            walk = 0.95 * walk + rng.normal(0.0, 0.3, N_JOINTS)
            yield walk * (1e3 if rng.random() < 0.05 else 1.0)
        elif style == 1:  # bang-bang at full speed
            yield np.where((t // 7) % 2 == 0, 1.0, -1.0) * lim.v_max * 3.0
        elif style == 2:  # dive into the table along the first point's Jacobian
            yield -3.0 * world.jac(q)[0] * rng.uniform(0.5, 3.0)
        else:  # wild values now and then
            yield _wild(rng, N_JOINTS) if rng.random() < 0.2 else rng.normal(0.0, 2.0, N_JOINTS)


def _closed_loop(world: _World, tally: _Tally, flt: SafetyFilter, rng: np.random.Generator) -> int:
    call = _calls(tally, flt)
    cfg, m = world.config, world.m
    q = world.inside(rng)
    near = rng.random() < 0.4
    heights = cfg.table_margin + (rng.uniform(0.0, 0.05, m) if near else rng.uniform(0.2, 0.8, m))
    a_prev = np.zeros(N_JOINTS)
    run = worst_run = 0
    for cmd in _episode_commands(world, rng, q):
        state = world.state(q, a_prev, heights)
        result = call(state, cmd, True)
        run = run + 1 if result.status is FilterStatus.FAULT else 0
        worst_run = max(worst_run, run)
        a_prev = result.command
        heights = heights + world.dt * state.jac_z @ a_prev
        q = q + world.dt * a_prev
    return int(worst_run >= _FAULT_RUN)


def _recovery_loop(
    world: _World, tally: _Tally, flt: SafetyFilter, rng: np.random.Generator
) -> int:
    call = _calls(tally, flt)
    lim, cfg, m = world.limits, world.config, world.m
    q = world.inside(rng)
    a_prev = np.zeros(N_JOINTS)
    heights = cfg.table_margin + rng.uniform(0.1, 0.5, m)
    if rng.random() < 0.5:  # joints beyond their margined limits, moving outwards
        for j in rng.choice(N_JOINTS, rng.integers(1, 4), replace=False):
            side = rng.choice([-1.0, 1.0])
            edge = world.hi[j] if side > 0 else world.lo[j]
            q[j] = edge + side * rng.uniform(0.0, 0.3)
            a_prev[j] = side * lim.v_max[j] * rng.uniform(0.0, 1.0)
    else:  # a guarded point below the margin, diving
        k = rng.integers(m)
        heights[k] = cfg.table_margin - rng.uniform(0.0, 0.05)
        a_prev = -np.sign(world.jac(q)[k]) * lim.v_max * rng.uniform(0.0, 1.0)
    outside_for = 0
    for _ in range(_EPISODE):
        state = world.state(q, a_prev, heights)
        result = call(state, np.zeros(N_JOINTS), False)
        a_prev = result.command
        heights = heights + world.dt * state.jac_z @ a_prev
        q = q + world.dt * a_prev
        outside = (
            np.any(q > world.hi + TOL)
            or np.any(q < world.lo - TOL)
            or np.any(heights < cfg.table_margin - TOL)
        )
        outside_for = outside_for + 1 if outside else 0
    return int(outside_for >= _RECOVERY_STEPS or outside_for == _EPISODE)


def fuzz_safety(n: int = 100_000, seed: int = 0) -> dict:
    """Run at least ``n`` adversarial filter calls over the families above.

    Args:
        n: Total number of filter calls (spread evenly over the families; loops round up to
            whole episodes).
        seed: Seed of every generator.

    Returns:
        JSON-serializable result: ``n``, ``seed``, ``families`` (name -> calls, qp_violations,
        failsafe_violations, worst, freezes, faults, recoveries, solver_retries), the totals
        ``calls``, ``violations``, ``freezes``, ``faults``, and ``seconds``.
    """
    t0 = perf_counter()
    root = np.random.SeedSequence(seed)
    per_family = -(-n // len(_FAMILIES))
    families: dict[str, dict[str, int | float]] = {}
    for name, child in zip(_FAMILIES, root.spawn(len(_FAMILIES)), strict=True):
        rng = np.random.default_rng(child)
        world = _World(rng)
        tally = _Tally()
        flt = SafetyFilter(world.limits, world.config)
        if name == "closed_loop":
            while tally.calls < per_family:
                flt.reset()
                tally.freezes += _closed_loop(world, tally, flt, rng)
        elif name == "closed_loop_recovery":
            while tally.calls < per_family:
                flt.reset()
                tally.freezes += _recovery_loop(world, tally, flt, rng)
        else:
            call = _calls(tally, flt)
            for _ in range(per_family):
                state, cmd = _one_shot(world, name, rng)
                call(state, cmd, False)
        families[name] = tally.as_dict()
    total = {
        key: int(sum(int(f[key]) for f in families.values()))
        for key in ("calls", "qp_violations", "failsafe_violations", "freezes", "faults")
    }
    return {
        "n": n,
        "seed": seed,
        "families": families,
        "calls": total["calls"],
        "violations": total["qp_violations"] + total["failsafe_violations"],
        "freezes": total["freezes"],
        "faults": total["faults"],
        "seconds": perf_counter() - t0,
    }
