"""``sari bench floor`` sorts py-spy's samples by what they are and keeps only the arithmetic."""

from __future__ import annotations

from argparse import Namespace
from collections import Counter

import pytest
from hypothesis import given
from hypothesis import strategies as st

from study.bench import floor as fl
from study.commands.bench import _profiles, bench
from study.errors import UsageError

NUMPY = "numpy/_core/_multiarray_umath.cpython-311-x86_64-linux-gnu.so"
TORCH = "libtorch_cpu.so"
PY = ["<module> (study/cli.py:108)", "main (study/cli.py:95)"]
FIT = [*PY, "Model.fit (study/run/learners.py:181)", "policy_loop (assist/recipe.py:254)"]
TRIAL = [
    *PY,
    "run_trial (study/trial/loop.py:273)",
    "SariAssistant.act (assist/sari/assistant.py:105)",
]


def _n(name: str, lib: str) -> str:
    return f"{name} ({lib})"


@pytest.mark.parametrize(
    ("native", "kind"),
    [
        ([], "interpreter"),
        (
            [_n("ufunc_generic_fastcall", NUMPY), _n("PyArray_NewFromDescr_int", NUMPY)],
            "numpy calls",
        ),
        ([_n("ufunc_generic_fastcall", NUMPY), _n("DOUBLE_tanh_X86_V4", NUMPY)], "numpy loops"),
        (
            [_n("array_matmul", NUMPY), _n("scipy_cblas_dgemv64_", "libscipy_openblas64_-32a4.so")],
            "blas/lapack",
        ),
        ([_n("f2py_rout__flapack_dpotrf", "scipy/linalg/_flapack.cpython-311.so")], "blas/lapack"),
        (
            [_n("at::native::cpublas::gemm", TORCH), _n("mkl_blas_def_sgemm_kernel_0_zen", TORCH)],
            "gemm",
        ),
        ([_n("wrapper_CPU_tanh_", TORCH), _n("mkl_vml_kernel_sTanh_EXHAynn", TORCH)], "tanh"),
        ([_n("at::TensorIteratorBase::serial_for_each", TORCH)], "other kernels"),
        ([_n("at::native::(anonymous namespace)::tanh_backward_kernel", TORCH)], "other kernels"),
        # the dispatcher's wrapper is not a kernel, though its name says so
        ([_n("c10::impl::wrap_kernel_functor_unboxed_<...>::call", TORCH)], "torch other"),
        ([_n("torch::FunctionSignature::parse", "libtorch_python.so")], "torch other"),
        ([_n("pybullet_calculateJacobian", "pybullet.c:9000")], "pybullet"),
        ([_n("b3SubmitClientCommand", "PhysicsClientC_API.cpp")], "pybullet"),
        ([_n("_PyEval_EvalFrameDefault", "libpython3.11.so.1.0")], "interpreter"),
        ([_n("math_sqrt", "mathmodule.c:1330")], "other"),
    ],
)
def test_each_sample_is_sorted_by_the_native_code_below_its_last_python_frame(
    native: list[str], kind: str
) -> None:
    assert fl.kind_of([*TRIAL, *native]) == kind


def test_native_code_above_a_python_frame_does_not_decide_the_kind() -> None:
    # BLAS called a Python callback: the sample is in that Python code now
    frames = [*TRIAL, _n("scipy_cblas_dgemv64_", "libscipy_openblas64_.so"), "cb (assist/x.py:3)"]
    assert fl.kind_of(frames) == "interpreter"


def test_the_ledgers_own_clock_reads_are_told_apart() -> None:
    frames = [*TRIAL, "CpuLedger._timed.<locals>.wrapped (study/bench/cpu.py:96)"]
    assert fl.kind_of([*frames, _n("clock_gettime", "libc.so.6")]) == "ledger"


def test_raw_lines_parse_and_a_line_without_a_count_is_an_error() -> None:
    lines = ["a (x.py:1);b (y.so) 12", "", "c (z.py:2) 3\n"]
    assert fl.parse_raw(lines) == [(["a (x.py:1)", "b (y.so)"], 12), (["c (z.py:2)"], 3)]
    with pytest.raises(UsageError, match="line 2 has no sample count"):
        fl.parse_raw(["a (x.py:1) 4", "a (x.py:1) four"])


def test_samples_split_into_training_physics_and_the_control_step() -> None:
    apply = "Panda.apply (robot/panda.py:225)"
    stacks = [
        ([*FIT, _n("mkl_blas_sgemm", TORCH)], 5),
        ([*TRIAL, apply, _n("pybullet_stepSimulation", "pybullet.c:370")], 7),
        ([*TRIAL], 2),
        ([*TRIAL, _n("DOUBLE_add", NUMPY)], 1),
        ([*PY, "write_trial (study/run/store.py:10)"], 9),  # neither: not counted
    ]
    parts = fl.split_samples(stacks)
    assert parts["training"] == Counter({"gemm": 5})
    assert parts["physics"] == Counter({"all": 7})
    assert parts["control"] == Counter({"interpreter": 2, "numpy loops": 1})


CPU = {"total": 30.0, "training": 12.0, "simulation": 16.0, "physics": 8.0}
CPU |= {"recording": 1.0, "other": 1.0}


def test_the_floor_keeps_physics_the_arithmetic_shares_and_recording() -> None:
    parts = {
        "training": Counter({"gemm": 30, "tanh": 20, "torch other": 40, "interpreter": 10}),
        "physics": Counter({"all": 50}),
        "control": Counter({"interpreter": 45, "numpy loops": 5, "ledger": 900}),
    }
    out = fl.floor(CPU, parts)
    # the ledger's clock reads are out of the shares: 5 of 50 control samples are arithmetic
    assert out["control_floor_over_physics"] == pytest.approx(8.0 * 0.1 / 8.0)
    assert out["training_floor_share"] == pytest.approx(0.5)
    assert out["floor_cpu_s"]["training_kernels"] == pytest.approx(6.0)
    assert out["floor_cpu_s_per_participant"] == pytest.approx(8.0 + 6.0 + 0.8 + 1.0 + 1.0)
    assert out["control_over_physics_by_kind"] == {"interpreter": 0.9, "numpy loops": 0.1}
    assert out["samples"]["ledger"] == 900


counts = st.integers(0, 1000)


@given(
    st.dictionaries(st.sampled_from(fl.KINDS), counts, min_size=1),
    st.dictionaries(st.sampled_from(fl.KINDS), counts, min_size=1),
)
def test_the_floor_is_never_above_todays_cost(
    training: dict[str, int], control: dict[str, int]
) -> None:
    parts = {"training": Counter(training), "physics": Counter(), "control": Counter(control)}
    if not sum(training.values()) or not sum(control.values()):
        with pytest.raises(UsageError, match="no samples"):
            fl.floor(CPU, parts)
        return
    out = fl.floor(CPU, parts)
    assert out["floor_cpu_s_per_participant"] <= CPU["total"] + 1e-9
    assert 0.0 <= out["training_floor_share"] <= 1.0
    shares = out["control_over_physics_by_kind"].values()
    assert sum(shares) == pytest.approx(out["control_over_physics"], abs=0.01)


def test_without_py_spy_the_command_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(fl.shutil, "which", lambda *a, **k: None)
    args = Namespace(what="floor", n=None, fuzz=False, participants=1, seed=0, profiles=None)
    with pytest.raises(UsageError, match=r"\[profile\]"):
        bench(args)


def test_floor_samples_exactly_one_profile() -> None:
    assert _profiles(Namespace(profiles=None), 1, most=1, default="fast") == ("fast",)
    with pytest.raises(UsageError, match="needs one name of"):
        _profiles(Namespace(profiles="paper,fast"), 1, most=1, default="fast")
