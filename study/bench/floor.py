"""``sari bench floor``: where a participant's CPU time goes, and what identical bits keep.

A study's recordings must stay the same bit for bit when it gets faster, so the
arithmetic it does must stay too: the same PyBullet steps, the same torch
kernels (MKL's ``sgemm`` and VML's ``tanh``) in training, the same NumPy loops
and BLAS/LAPACK calls in the control step. What can go is the overhead around
them: the Python interpreter, NumPy's and torch's per-call machinery (argument
parsing, dtype resolution, allocation). This benchmark measures how the CPU
splits between the two.

It runs ``sari bench study --profiles PROFILE --json`` (the CPU ledger of
:mod:`study.bench.cpu`, in one process) under the sampling profiler py-spy
with native frames (the optional extra ``profile``), and sorts every sample by
where it is:

- *training* (under ``Model.fit``) and *simulation* (under ``run_trial``);
  the simulation's *physics* is the arm's ``Panda.apply``, the rest is the
  control step;
- by the innermost frames below the last Python frame (:func:`kind_of`): the
  interpreter itself, NumPy's machinery or its arithmetic loops, BLAS/LAPACK,
  PyBullet, torch's kernels (gemm, tanh, others) or its dispatch.

The *floor* is the ledger's CPU seconds with every overhead share taken out:
physics, plus training's kernel share of training, plus the control step's
arithmetic share, plus recording and the rest at today's cost. Sampling shares
carry a binomial error of about ``1/sqrt(samples)``; the samples are reported.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from study.bench.machine import machine
from study.errors import UsageError

KINDS = (
    "interpreter",
    "numpy calls",
    "numpy loops",
    "blas/lapack",
    "gemm",
    "tanh",
    "other kernels",
    "torch other",
    "pybullet",
    "other",
)
"""Where a sample is (:func:`kind_of`); ``ledger`` (the CPU ledger's own clock reads) is
left out of every share."""

ARITHMETIC = frozenset({"numpy loops", "blas/lapack", "gemm", "tanh", "other kernels"})
"""The kinds that are the computation itself, which identical recordings keep. Copies,
allocation and PyBullet's reads are not counted, so the floor is on the low side."""

_PYTHON_FRAME = re.compile(r"\((?:.*\.py|<string>|<frozen [^>]*>):\d+\)$")
_LEDGER_FRAME = re.compile(r"\(study/bench/cpu\.py:\d+\)$")
_NUMPY_LOOP = re.compile(
    r"^(?:BOOL|BYTE|UBYTE|SHORT|USHORT|INT|UINT|LONG|ULONG|LONGLONG|ULONGLONG|HALF|FLOAT|"
    r"DOUBLE|LONGDOUBLE|CFLOAT|CDOUBLE)_\w+|simd_|pairwise_sum|npyv_"
)
_GEMM = re.compile(r"mkl_blas|sgemm|gemm_kernel")
_TANH = re.compile(r"mkl_vml\w*[Tt]anh|Sleef_tanh")
_TORCH_KERNEL = re.compile(
    r"(?<!wrap)_kernel(?!_functor)|serial_for_each|TensorIteratorBase::for_each|mkl_vml|Sleef_|"
    r"fused_adam\b|VectorizedLoop|vectorized_loop|basic_loop"
)
"""A torch kernel's frame: its loops and ``*_kernel`` functions (not the dispatcher's
``wrap_kernel_functor`` wrappers)."""


def function_of(frame: str) -> str:
    """The function name of a py-spy frame ``"name (file:line)"`` or ``"name (library)"``."""
    return frame.split(" (", 1)[0]


def kind_of(frames: Sequence[str]) -> str:
    """Where one sample is (one of :data:`KINDS`, or ``ledger``), from its frames, outermost first.

    The frames below the last Python frame are native code the Python code
    called; with none, the sample is in the interpreter. A BLAS or LAPACK
    frame anywhere below is arithmetic however it was reached (NumPy's
    ``matmul``, SciPy's ``dpotrf``), and so are MKL's gemm and VML's tanh under
    torch and torch's other kernels (a TensorIterator loop, a ``*_kernel``);
    the rest of torch is its dispatch, allocation and copies. NumPy's typed
    inner loops are its arithmetic, its other functions its per-call machinery.
    """
    last = max((i for i, f in enumerate(frames) if _PYTHON_FRAME.search(f)), default=-1)
    if last >= 0 and _LEDGER_FRAME.search(frames[last]):
        return "ledger"
    native = list(frames[last + 1 :])
    if not native:
        return "interpreter"
    names = [function_of(f) for f in native]
    joined = ";".join(native)
    if "openblas" in joined or "lapack" in joined.lower():
        return "blas/lapack"
    if any(_GEMM.search(n) for n in names):
        return "gemm"
    if any(_TANH.search(n) for n in names):
        return "tanh"
    if "libtorch" in joined or "libc10" in joined:
        return "other kernels" if any(_TORCH_KERNEL.search(n) for n in names) else "torch other"
    if "numpy" in native[0]:
        return "numpy loops" if any(_NUMPY_LOOP.search(n) for n in names) else "numpy calls"
    if "pybullet" in joined or native[0].endswith(".cpp)"):
        return "pybullet"
    if "libpython" in native[0]:
        return "interpreter"
    return "other"


def parse_raw(lines: Iterable[str]) -> list[tuple[list[str], int]]:
    """py-spy's ``--format raw`` lines (``frame;frame;... count``) as (frames, count).

    Raises:
        UsageError: On a line that does not end in a sample count.
    """
    out = []
    for number, line in enumerate(lines, 1):
        line = line.rstrip("\n")
        if not line:
            continue
        stack, _, count = line.rpartition(" ")
        if not stack or not count.isdigit():
            raise UsageError(f"py-spy output line {number} has no sample count: {line[:80]!r}")
        out.append((stack.split(";"), int(count)))
    return out


def _index(frames: Sequence[str], name: str) -> int:
    return next((i for i, f in enumerate(frames) if function_of(f) == name), -1)


def split_samples(stacks: Iterable[tuple[list[str], int]]) -> dict[str, Counter[str]]:
    """Sample counts by part (``training``, ``physics``, ``control``) and kind."""
    parts: dict[str, Counter[str]] = {p: Counter() for p in ("training", "physics", "control")}
    for frames, count in stacks:
        fit, trial = _index(frames, "Model.fit"), _index(frames, "run_trial")
        if fit >= 0 and (trial < 0 or fit < trial):
            parts["training"][kind_of(frames[fit:])] += count
        elif trial >= 0:
            inner = frames[trial:]
            if _index(inner, "Panda.apply") >= 0:
                parts["physics"]["all"] += count
            else:
                parts["control"][kind_of(inner)] += count
    return parts


def floor(cpu: dict[str, float], parts: dict[str, Counter[str]]) -> dict[str, Any]:
    """The CPU split by kind and the floor at identical bits, per participant.

    Args:
        cpu: The ledger's mean CPU seconds per participant (``total``, ``training``,
            ``simulation``, ``physics``, ``recording``, ``other``).
        parts: :func:`split_samples`.

    Raises:
        UsageError: If training or the control step has no samples.
    """
    training = Counter({k: v for k, v in parts["training"].items() if k in KINDS})
    control = Counter({k: v for k, v in parts["control"].items() if k in KINDS})
    n_train, n_control = sum(training.values()), sum(control.values())
    if n_train == 0 or n_control == 0:
        raise UsageError("bench floor: no samples of training or of the control step")
    physics = float(cpu["physics"])
    control_cpu = float(cpu["simulation"]) - physics
    train_kernels = sum(training[k] for k in ARITHMETIC) / n_train
    control_arith = sum(control[k] for k in ARITHMETIC) / n_control
    kept = {
        "physics": physics,
        "training_kernels": float(cpu["training"]) * train_kernels,
        "control_arithmetic": control_cpu * control_arith,
        "recording": float(cpu["recording"]),
        "other": float(cpu["other"]),
    }

    def over_physics(value: float) -> float | None:
        return round(value / physics, 3) if physics > 0 else None

    return {
        "samples": {
            "training": n_train,
            "control": n_control,
            "physics": sum(parts["physics"].values()),
            "ledger": parts["training"]["ledger"] + parts["control"]["ledger"],
        },
        "training_share": {k: round(training[k] / n_train, 3) for k in KINDS if training[k]},
        "control_over_physics": over_physics(control_cpu),
        "control_over_physics_by_kind": {
            k: over_physics(control_cpu * control[k] / n_control) for k in KINDS if control[k]
        },
        "floor_cpu_s": {k: round(v, 2) for k, v in kept.items()},
        "floor_cpu_s_per_participant": round(sum(kept.values()), 2),
        "training_floor_share": round(train_kernels, 3),
        "control_floor_over_physics": over_physics(control_cpu * control_arith),
        "share_error": round(1.0 / math.sqrt(min(n_train, n_control)), 3),
    }


def py_spy() -> str:
    """The py-spy executable (the optional extra ``profile``).

    Raises:
        UsageError: If it is not installed.
    """
    found = shutil.which("py-spy") or shutil.which("py-spy", path=str(Path(sys.executable).parent))
    if found is None:
        raise UsageError(
            "`sari bench floor` samples with py-spy: install it with "
            "`.venv/bin/pip install -e '.[profile]'`"
        )
    return found


def bench_floor(
    participants: int = 1, seed: int = 1, profile: str = "fast", rate: int = 100
) -> dict[str, object]:
    """``sari bench floor``: ``bench study`` of one profile under py-spy, split by kind.

    Args:
        participants: Simulated participants of ``protocols/paper.yaml``.
        seed: The run seed.
        profile: The training profile.
        rate: Samples per second.

    Raises:
        UsageError: Without py-spy, or if the sampled run fails.
    """
    spy = py_spy()
    with tempfile.TemporaryDirectory(prefix="sari-floor-") as tmp:
        raw = Path(tmp) / "stacks.txt"
        child = [sys.executable, "-m", "study.cli", "bench", "study", "--json"]
        child += ["--participants", str(participants), "--seed", str(seed), "--profiles", profile]
        cmd = [spy, "record", "--native", "--rate", str(rate), "--format", "raw"]
        done = subprocess.run(
            [*cmd, "--output", str(raw), "--", *child], capture_output=True, text=True
        )
        if done.returncode != 0 or not raw.exists():
            tail = (done.stderr or done.stdout).strip().splitlines()[-3:]
            raise UsageError("bench floor: the sampled run failed: " + " | ".join(tail))
        lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
        if not lines:
            raise UsageError("bench floor: the sampled run printed no result")
        study = json.loads(lines[-1])
        stacks = parse_raw(raw.read_text().splitlines())
    cpu = study["settings"][profile]["cpu_s_per_participant"]
    return {
        "protocol": study["protocol"],
        "participants": participants,
        "seed": seed,
        "profile": profile,
        "rate": rate,
        "cpu_s_per_participant": cpu,
        **floor(cpu, split_samples(stacks)),
        **machine(),
    }
