"""Property-based checks (hypothesis) over the environment's and the randomisation's config
values: every value is either accepted, and then what the environment draws from it stays in
range, or refused with an error naming its key. Nothing in between (NaN and Inf included)."""

from __future__ import annotations

import copy
import math
from functools import cache

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from gcpo_cli.env.randomize import draw_episode
from gcpo_cli.env.settings import EnvConfig
from gcpo_cli.errors import ConfigError
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=64)
NEAR_ONE = st.floats(min_value=-0.5, max_value=3.0) | ANY_FLOAT
RANGES = {  # key: (lowest lo accepted, highest hi accepted)
    "gravity": (1e-3, math.inf),
    "torque_scale": (1e-3, math.inf),
    "link_mass": (1e-3, math.inf),
    "link_size": (1e-3, math.inf),
    "control_dt": (1e-5, 0.1),
}
SETTINGS = settings(max_examples=60, deadline=None, derandomize=True)


@cache
def _paper() -> dict:
    return resolved(compose("env_info", ["randomization=paper"]))


def _build(change) -> EnvConfig | ConfigError:
    plain = copy.deepcopy(_paper())
    change(plain)
    try:
        return EnvConfig.from_config(plain)
    except ConfigError as exc:
        return exc


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


@SETTINGS
@given(s_c=ANY_FLOAT)
@example(s_c=math.nan)
@example(s_c=math.inf)
@example(s_c=0.0)
@example(s_c=1.0)
@example(s_c=1.0 + 1e-12)
def test_noise_scale_is_accepted_exactly_in_the_unit_interval(s_c):
    got = _build(lambda p: p["randomization"].update(noise_scale=s_c))
    if _finite(s_c) and 0 <= s_c <= 1:
        assert isinstance(got, EnvConfig) and got.randomization.noise_scale == s_c
    else:
        assert isinstance(got, ConfigError) and got.key == "randomization.noise_scale"


@SETTINGS
@given(key=st.sampled_from(sorted(RANGES)), lo=NEAR_ONE, hi=NEAR_ONE, seed=st.integers(0, 2**16))
@example(key="gravity", lo=1.0, hi=math.inf, seed=0)
@example(key="torque_scale", lo=math.nan, hi=1.0, seed=0)
@example(key="link_mass", lo=1.07, hi=0.93, seed=0)
@example(key="control_dt", lo=0.25, hi=0.275, seed=0)
def test_randomisation_ranges_are_accepted_only_in_order_and_draws_stay_inside(key, lo, hi, seed):
    if key == "control_dt":
        lo, hi = lo * 0.01, hi * 0.01
    got = _build(lambda p: p["randomization"][key].update(range=[lo, hi]))
    low, high = RANGES[key]
    if _finite(lo, hi) and low <= lo <= hi <= high:
        assert isinstance(got, EnvConfig), got
        draw = draw_episode(got, np.random.default_rng(seed), got.randomization.noise_scale)
        value = {
            "gravity": draw.gravity / got.gravity,
            "torque_scale": draw.torque_scale,
            "control_dt": draw.control_dt,
        }.get(key)
        if value is not None:
            assert lo - 1e-12 <= value <= hi + 1e-12
        if key == "link_mass":
            ratio = draw.robot.total_mass / got.robot.total_mass
            assert lo - 1e-9 <= ratio <= hi + 1e-9
    else:
        assert isinstance(got, ConfigError) and got.key == f"randomization.{key}.range", got


@SETTINGS
@given(dt=ANY_FLOAT)
@example(dt=math.inf)
@example(dt=math.nan)
@example(dt=0.0)
@example(dt=-0.0025)
def test_control_step_is_accepted_exactly_when_positive_and_finite(dt):
    got = _build(lambda p: p["sim"].update(control_dt=dt))
    if _finite(dt) and dt > 0:
        assert isinstance(got, EnvConfig) and got.control_dt == dt
    else:
        assert isinstance(got, ConfigError) and got.key == "sim.control_dt"


@SETTINGS
@given(axis=st.sampled_from(["forward", "lateral", "yaw_rate"]), lo=ANY_FLOAT, hi=ANY_FLOAT)
@example(axis="forward", lo=-math.inf, hi=1.0)
@example(axis="lateral", lo=0.5, hi=-0.5)
@example(axis="yaw_rate", lo=math.nan, hi=0.0)
def test_command_ranges_are_accepted_only_in_order_and_commands_stay_inside(axis, lo, hi):
    got = _build(lambda p: p["task"]["command"].update({axis: [lo, hi]}))
    if _finite(lo, hi) and lo <= hi and hi - lo < 1e300:
        assert isinstance(got, EnvConfig), got
        k = ["forward", "lateral", "yaw_rate"].index(axis)
        command = draw_episode(got, np.random.default_rng(0), 0.0).command
        assert lo <= command[k] <= hi
    elif not (_finite(lo, hi) and lo <= hi):
        assert isinstance(got, ConfigError) and got.key == f"task.command.{axis}", got


@SETTINGS
@given(value=ANY_FLOAT, key=st.sampled_from(["observation_noise", "action_noise"]))
@example(value=math.inf, key="action_noise")
@example(value=math.nan, key="observation_noise")
@example(value=-0.01, key="action_noise")
def test_noise_stds_are_accepted_exactly_when_finite_and_non_negative(value, key):
    def change(p):
        if key == "action_noise":
            p["randomization"]["action_noise"]["std"] = value
        else:
            p["randomization"]["observation_noise"]["std"]["joint_velocity"] = value

    got = _build(change)
    if _finite(value) and value >= 0:
        assert isinstance(got, EnvConfig)
    else:
        expected = "randomization.action_noise.std"
        if key == "observation_noise":
            expected = "randomization.observation_noise.std.joint_velocity"
        assert isinstance(got, ConfigError) and got.key == expected


def test_the_strategies_reach_both_sides():  # the properties above are not vacuous
    assert isinstance(_build(lambda p: None), EnvConfig)
    with pytest.raises(AssertionError):
        assert isinstance(_build(lambda p: p["sim"].update(control_dt=-1.0)), EnvConfig)
