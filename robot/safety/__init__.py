"""The safety filter: settings, the QP's rows (built apart from solving), the persistent solver.

- :mod:`robot.safety.config`: :class:`FilterConfig`, :class:`FilterStatus`, :class:`FilterResult`.
- :mod:`robot.safety.rows`: the box kinds and barrier rows, :func:`build_problem` (a
  ``qpsolvers.Problem`` to inspect without a solver) and :func:`violation` (the physical check).
- :mod:`robot.safety.solver`: the persistent OSQP problem (pinned start, fresh retry),
  :class:`SolverFault`.
- :mod:`robot.safety.dense`: the second solver (DAQP) and the recovery QP for table rows that
  cannot all be met.
- :mod:`robot.safety.fallback`: the braking target of a fault (one common factor).
- :mod:`robot.safety.filter`: :class:`SafetyFilter`, which puts them together and fails closed.

:class:`FilterState` lives in :mod:`robot.state` and is re-exported here.
"""

from robot.safety.config import FilterConfig, FilterResult, FilterStatus
from robot.safety.dense import daqp_qp, recovery_qp
from robot.safety.fallback import common_brake
from robot.safety.filter import SafetyFilter
from robot.safety.rows import BOX_KINDS, SafetyRows, build_problem, violation
from robot.safety.solver import PersistentOsqp, SolverFault
from robot.state import FilterState

__all__ = [
    "BOX_KINDS",
    "FilterConfig",
    "FilterResult",
    "FilterState",
    "FilterStatus",
    "PersistentOsqp",
    "SafetyFilter",
    "SafetyRows",
    "SolverFault",
    "build_problem",
    "common_brake",
    "daqp_qp",
    "recovery_qp",
    "violation",
]
