"""The reward pays for walking: per term, the trot controller against a robot standing still."""

from __future__ import annotations

import pytest

from gcpo_cli.evaluate.reward_table import per_term
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose


@pytest.mark.parametrize("forward", [0.25, 0.5])
def test_trotting_earns_more_than_standing(forward):
    """Under a forward command the trot's reward per step beats standing's by a clear margin
    (with the kernel unscaled it did not: standing was the optimum). On the drive model, as
    train runs (the network is not fitted in CI)."""
    plain = resolved(compose("gen_reference", ["actuator=sea"]))
    stand = per_term(plain, "stand", (forward, 0.0, 0.0), seconds=2.5, settle_s=1.0)
    trot = per_term(plain, "trot", (forward, 0.0, 0.0), seconds=2.5, settle_s=1.0)
    assert stand["falls"] == trot["falls"] == 0
    assert trot["linear_velocity"] > stand["linear_velocity"] + 0.1
    assert trot["total"] > stand["total"] + 0.05, (trot, stand)
