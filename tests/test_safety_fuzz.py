"""The safety fuzz (``sari bench safety --fuzz``), run small: no violation, no freeze."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

_PATH = Path(__file__).resolve().parents[1] / "study" / "bench" / "safety_fuzz.py"


def _fuzz_module():
    spec = importlib.util.spec_from_file_location("safety_fuzz", _PATH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_small_fuzz_finds_no_violation_and_no_freeze_in_any_family():
    result = _fuzz_module().fuzz_safety(n=1600, seed=5)
    json.dumps(result)  # JSON-able as the CLI prints it
    families = result["families"]
    assert set(families) >= {"wild_commands", "limit_states", "table_rows", "closed_loop"}
    assert result["calls"] >= 1600
    assert result["violations"] == 0 and result["freezes"] == 0
    for name, family in families.items():
        assert family["calls"] >= 200, name
        assert family["qp_violations"] == family["failsafe_violations"] == 0, name
    assert families["wild_commands"]["faults"] > 0  # non-finite commands are faults
    assert families["limit_states"]["recoveries"] > 0  # beyond-limit states are recovered
