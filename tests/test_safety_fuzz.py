"""The safety fuzz (``sari bench safety --fuzz``), run small: no violation, no freeze."""

from __future__ import annotations

import json

from study.bench.safety_fuzz import fuzz_safety


def test_a_small_fuzz_finds_no_violation_and_no_freeze_in_any_family():
    result = fuzz_safety(n=1600, seed=5)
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
