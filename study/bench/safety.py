"""Benchmark of the safety filter against a fresh QP solve per step.

The states are either supplied (e.g. recorded from a physics rollout) or generated here by running
the filter itself along a random-walk command stream, so every ``a_prev`` is a command the filter
really produced from the previous state.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from time import perf_counter_ns

import numpy as np
import qpsolvers

from robot.limits import N_JOINTS, JointLimits
from robot.safety import FilterConfig, FilterState, FilterStatus, SafetyFilter, violation

_EPISODE = 200  # [steps] between resets of the synthetic arm
_FRESH_MAX = 1000  # fresh solves are slow: time at most this many


def synthetic_states(
    n: int, seed: int, limits: JointLimits, config: FilterConfig
) -> list[tuple[FilterState, np.ndarray]]:
    """Recorded-like (state, command) pairs from a filtered random walk.

    Heights follow ``h += dt J a`` with a smooth synthetic Jacobian ``J(q)`` (rows of norm about
    0.5 m/rad). One episode in five starts just above the table margin and drifts down; 15% of the
    commands exceed the velocity limits and 10% drive a guarded point straight into the table.

    Args:
        n: Number of pairs.
        seed: Seed of the generator.
        limits: Joint limits of the arm.
        config: Filter settings (defines the number of guarded points).

    Returns:
        The pairs, in time order.
    """
    rng = np.random.default_rng(seed)
    m, dt = len(config.guarded_points), config.dt
    flt = SafetyFilter(limits, config)
    freq = rng.normal(0.0, 0.6, (m, N_JOINTS, N_JOINTS))
    phase = rng.uniform(0.0, 2.0 * np.pi, (m, N_JOINTS))
    lo = limits.q_min + config.position_margin
    hi = limits.q_max - config.position_margin
    pairs: list[tuple[FilterState, np.ndarray]] = []
    for t in range(n):
        if t % _EPISODE == 0:
            q = rng.uniform(lo, hi)
            near, gap = rng.random(N_JOINTS) < 0.2, rng.uniform(0.0, 0.05, N_JOINTS)
            q = np.where(near, np.where(rng.random(N_JOINTS) < 0.5, lo + gap, hi - gap), q)
            near_table = m > 0 and rng.random() < 0.2
            heights = config.table_margin + (
                rng.uniform(0.005, 0.05, m) if near_table else rng.uniform(0.2, 0.8, m)
            )
            a_prev, walk = np.zeros(N_JOINTS), np.zeros(N_JOINTS)
        jac_z = 0.25 * np.cos(np.einsum("kij,j->ki", freq, q) + phase)
        up = jac_z / np.linalg.norm(jac_z, axis=1, keepdims=True)  # fastest way up, per point
        walk = 0.98 * walk + rng.normal(0.0, 0.05, N_JOINTS)
        cmd = walk.copy()
        if near_table:  # drift down into the margin
            cmd -= 0.3 * up[0]
        else:  # otherwise the operator keeps clear of the table
            cmd += 0.3 * up[heights - config.table_margin < 0.15].sum(axis=0)
        u = rng.random()
        if u < 0.15:
            fast = rng.random(N_JOINTS) < 0.3
            fast[rng.integers(N_JOINTS)] = True
            sign = rng.choice([-1.0, 1.0], N_JOINTS)
            cmd[fast] = (sign * limits.v_max * rng.uniform(1.1, 3.0, N_JOINTS))[fast]
        elif u < 0.25 and m > 0:
            cmd = -rng.uniform(1.0, 4.0) * up[rng.integers(m)]
        state = FilterState(q=q.copy(), a_prev=a_prev, heights=heights.copy(), jac_z=jac_z)
        pairs.append((state, cmd))
        a_prev = flt(state, cmd).command
        q = q + dt * a_prev
        heights = heights + dt * jac_z @ a_prev
    return pairs


def _percentiles(samples_ns: list[int]) -> tuple[float, float]:
    p50, p99 = np.percentile(np.array(samples_ns) * 1e-3, [50, 99])
    return float(p50), float(p99)


def _run_filter(
    flt: SafetyFilter, pairs: list[tuple[FilterState, np.ndarray]]
) -> tuple[list[int], list[np.ndarray | None], int]:
    """Time every call.

    Returns:
        The call times [ns], the commands (None for faults) and the count of unsafe outputs.
    """
    times: list[int] = []
    commands: list[np.ndarray | None] = []
    unsafe = 0
    for state, cmd in pairs:
        t0 = perf_counter_ns()
        result = flt(state, cmd)
        times.append(perf_counter_ns() - t0)
        if result.status is FilterStatus.FAULT:
            commands.append(None)
        else:
            commands.append(result.command)
            unsafe += violation(flt.limits, flt.config, state, result.command) > 1e-9
    return times, commands, unsafe


def bench_safety(
    n: int = 10000,
    seed: int = 0,
    states: list[tuple[FilterState, np.ndarray]] | None = None,
) -> dict:
    """Time the filter, the filter without its exact shortcut, a fresh QP solve and a bare clip.

    The fresh solve is ``qpsolvers.solve_qp(..., solver="osqp")`` on :meth:`build_problem`'s
    problem, with the filter's tolerance and polishing, on at most 1000 evenly spaced pairs.

    Args:
        n: Number of generated pairs (ignored when ``states`` is given).
        seed: Seed of the generated pairs.
        states: (state, command) pairs to use instead, e.g. recorded from a physics rollout.

    Returns:
        JSON-serializable figures: p50/p99 call times [us] (``filter_*``, ``osqp_*`` without the
        shortcut, ``fresh_*``), ``clip_p50_us``, ``violations`` (non-fault outputs violating a row
        by more than 1e-9, over both filter runs; must be 0), ``faults`` and ``osqp_faults``,
        ``shortcut_fraction`` (calls the box clip answers exactly) with the filter's p50 on
        either path (``filter_shortcut_p50_us``, ``filter_solve_p50_us``), ``max_shortcut_diff``
        [rad/s] between the two runs, and the speedups of both runs over the fresh solve.
    """
    limits, config = JointLimits.franka(), FilterConfig()
    pairs = states if states is not None else synthetic_states(n, seed, limits, config)
    fast = SafetyFilter(limits, config)
    fast_times, fast_cmds, fast_unsafe = _run_filter(fast, pairs)
    full = SafetyFilter(limits, FilterConfig(exact_shortcut=False))
    full_times, full_cmds, full_unsafe = _run_filter(full, pairs)
    diffs = [
        float(np.max(np.abs(a - b)))
        for a, b in zip(fast_cmds, full_cmds, strict=True)
        if a is not None and b is not None
    ]

    problems = [fast.build_problem(state, cmd) for state, cmd in pairs]
    shortcut = [bool(np.all(p.G @ np.clip(-p.q, p.lb, p.ub) <= p.h)) for p in problems]
    by_path = {
        path: [t for t, s in zip(fast_times, shortcut, strict=True) if s is path] or [0]
        for path in (True, False)
    }
    clip_times: list[int] = []
    for p in problems:
        cmd = -p.q
        t0 = perf_counter_ns()
        np.clip(cmd, p.lb, p.ub)
        clip_times.append(perf_counter_ns() - t0)
    fresh_times: list[int] = []
    sample = problems[:: max(1, len(problems) // _FRESH_MAX)]
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")  # dense-to-sparse conversion and "not solved" notices
        for p in sample:
            t0 = perf_counter_ns()
            qpsolvers.solve_qp(
                p.P,
                p.q,
                p.G,
                p.h,
                lb=p.lb,
                ub=p.ub,
                solver="osqp",
                eps_abs=config.eps,
                eps_rel=config.eps,
                polishing=True,
            )
            fresh_times.append(perf_counter_ns() - t0)

    filter_p50, filter_p99 = _percentiles(fast_times)
    osqp_p50, osqp_p99 = _percentiles(full_times)
    fresh_p50, fresh_p99 = _percentiles(fresh_times)
    return {
        "n": len(pairs),
        "seed": seed,
        "filter_p50_us": filter_p50,
        "filter_p99_us": filter_p99,
        "osqp_p50_us": osqp_p50,
        "osqp_p99_us": osqp_p99,
        "fresh_p50_us": fresh_p50,
        "fresh_p99_us": fresh_p99,
        "fresh_n": len(sample),
        "clip_p50_us": _percentiles(clip_times)[0],
        "violations": int(fast_unsafe + full_unsafe),
        "faults": fast.faults,
        "osqp_faults": full.faults,
        "shortcut_fraction": sum(shortcut) / max(1, len(pairs)),
        "filter_shortcut_p50_us": _percentiles(by_path[True])[0],
        "filter_solve_p50_us": _percentiles(by_path[False])[0],
        "max_shortcut_diff": max(diffs, default=0.0),
        "speedup": fresh_p50 / filter_p50,
        "osqp_speedup": fresh_p50 / osqp_p50,
    }
