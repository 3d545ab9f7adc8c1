"""The numeric environment the golden arrays of ``tests/data`` were written in, pinned.

On x86-64, NumPy picks its vector loops and OpenBLAS its kernels by the CPU at
import: with AVX-512 (NumPy's ``X86_V4`` loops, OpenBLAS's ``SkylakeX`` kernels)
some results differ in the last bit from the AVX2 ones (``X86_V3``, ``Haswell``),
and a trial through PyBullet can then part from its golden after a few hundred
steps. The goldens were written with the AVX2 code paths, so the suite pins
those: :func:`pin` sets ``NPY_DISABLE_CPU_FEATURES`` (only where the CPU has
AVX-512) and ``OPENBLAS_CORETYPE`` before NumPy is first imported (the test
processes, xdist's workers and spawned workers inherit them), and
:func:`require_pinned` fails a golden test with the reason when they did not
take effect. Same-machine identity of whole runs does not depend on this.
"""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

AVX512_LOOPS = "X86_V4 AVX512_ICL AVX512_SPR"
"""NumPy's dispatch targets above AVX2, switched off on a CPU that has them."""

BLAS_CORE = "Haswell"
"""The OpenBLAS kernels of the goldens (an AVX2 CPU without AVX-512 picks these or Zen's)."""


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def pin() -> None:
    """Pin the goldens' code paths for this process and its children (before NumPy loads)."""
    if platform.machine() not in ("x86_64", "AMD64") or "numpy" in sys.modules:
        return
    flags = _cpu_flags()
    if not {"avx2", "fma"} <= flags:
        return  # no AVX2: neither setting applies (and the goldens cannot match)
    os.environ.setdefault("OPENBLAS_CORETYPE", BLAS_CORE)
    if "avx512f" in flags:
        os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", AVX512_LOOPS)


def require_pinned() -> None:
    """Fail with the reason unless NumPy and OpenBLAS run the goldens' code paths."""
    import pytest

    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.fail(f"the golden arrays were written on x86-64, not {platform.machine()}")
    from numpy._core._multiarray_umath import __cpu_features__
    from threadpoolctl import threadpool_info

    if __cpu_features__.get("X86_V4"):
        pytest.fail(
            "NumPy runs its AVX-512 loops: the goldens need NPY_DISABLE_CPU_FEATURES="
            f"'{AVX512_LOOPS}' set before NumPy's import (tests/conftest.py does it first)"
        )
    cores = {
        i.get("architecture") for i in threadpool_info() if i.get("internal_api") == "openblas"
    }
    if not cores <= {BLAS_CORE, "Zen"}:
        pytest.fail(
            f"OpenBLAS runs {sorted(cores)} kernels; the goldens need OPENBLAS_CORETYPE=Haswell"
        )
