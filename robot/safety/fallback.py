"""The braking target of the fail-safe: slow the whole previous command by one common factor.

Scaling every joint by the same factor keeps the direction of every point's velocity (to first
order), so a hand moving along the table keeps moving along it while it slows down; braking each
joint at its own rate, as the old fail-safe did, changes the direction, and vertical components
that cancelled stop cancelling (3-6 cm below the table margin in the safety fuzz). The factor is
the smallest the acceleration limits allow, so the target is the fastest such stop. The filter
then projects this target onto all of its rows (table rows included) when the state is finite.
"""

from __future__ import annotations

import math


def clipped_previous(ps: list[float], own: list[float], v_max: list[float]) -> list[float]:
    """The previous command to brake from: finite, within ``v_max``.

    Args:
        ps: The previous command as given [rad/s].
        own: The filter's own previous output, used for non-finite entries [rad/s].
        v_max: Velocity limits [rad/s].
    """
    out = []
    for p, o, v in zip(ps, own, v_max, strict=True):
        p = p if math.isfinite(p) else o
        out.append(v if p > v else -v if p < -v else p)
    return out


def common_brake(base: list[float], a_dt: list[float]) -> list[float]:
    """``lambda * base`` with the smallest ``lambda`` in [0, 1] the acceleration limits allow.

    Args:
        base: Previous command, finite [rad/s].
        a_dt: Largest velocity change per step per joint, ``a_max dt`` [rad/s].
    """
    ratio = min((d / abs(b) for b, d in zip(base, a_dt, strict=True) if b != 0.0), default=1.0)
    lam = max(0.0, 1.0 - ratio)
    return [lam * b for b in base]
