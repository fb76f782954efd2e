"""gen-reference: the stage end to end, and the dataset's layout and robot checks."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from gcpo_cli.env.factory import env_config
from gcpo_cli.env.layout import obs_names
from gcpo_cli.env.randomize import draw_episode
from gcpo_cli.env.settings import ETA_NAMES, KAPPA_NAMES
from gcpo_cli.errors import GcpoError
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose
from gcpo_cli.reference.dataset import (
    ACTION_COLUMNS,
    CONTACT_COLUMNS,
    EXECUTED_COLUMNS,
    columns,
    load_dataset,
)
from gcpo_cli.reference.perturbations import ActionNoise, NoiseInjector, WeakDrives
from gcpo_cli.robot import JOINT_NAMES
from gcpo_cli.stages.gen_reference import _Log, schedule
from tests.conftest import configured, trot_batch
from tests.test_cli import gcpo, run_dirs


def test_trot_at_half_a_metre_per_second_moves_forward():
    env, trot, obs = trot_batch(0.5)
    for t in range(int(3.0 / env.cfg.control_dt)):
        obs, _, terminated, _, _ = env.step(trot.act(obs))
        assert not terminated[0], t
        assert obs[0, 0] > 0.35  # the base stays up
    assert env.state.base_pos[0, 0] > 1.0
    env.close()


@pytest.mark.parametrize(("task", "most_axes"), [("walk_omni", 1), ("velocity", 3)])
def test_random_segments_draw_commands_as_training_does(task, most_axes):
    """``task.command_axes=one`` (walk_omni) gives one axis per random segment, as in training;
    the default draws every axis at once."""
    overrides = [f"task={task}", "actuator=sea", "gen_reference.random_segments=12"]
    cfg = compose("gen_reference", overrides)
    env = env_config(resolved(cfg))
    fixed = len(cfg.gen_reference.schedule)
    drawn = schedule(cfg, env, np.random.default_rng(0))[fixed:]
    axes = [int(np.count_nonzero(s.command)) for s in drawn]
    assert len(drawn) == 12 and max(axes) == most_axes, axes


def action_noise(**changes) -> ActionNoise:
    return configured(ActionNoise, "gen_reference", "gen_reference.action_noise", **changes)


@pytest.fixture(scope="module")
def smoke_dataset(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("genref")
    res = gcpo("gen-reference", "debug=smoke", "actuator=sea", "gen_reference.name=smoke", cwd=cwd)
    assert res.returncode == 0, res.stderr
    return cwd


def test_gen_reference_writes_a_dataset_that_reloads(smoke_dataset, default_cfg):
    path = smoke_dataset / "data" / "reference" / "smoke.parquet"
    table = pd.read_parquet(path)
    assert list(table.columns) == columns()
    meta = json.loads(path.with_suffix(".json").read_text())
    steps = int(round(3.0 / 0.0025))
    assert 0.9 * 2 * steps <= len(table) <= 2 * steps and len(table) == meta["rows"]
    obs, actions, sidecar = load_dataset(path, default_cfg.robot.digest())
    assert obs.shape == (len(table), 109) and actions.shape == (len(table), 12)
    assert obs.flags.c_contiguous and actions.flags.c_contiguous  # minibatches gather rows
    np.testing.assert_allclose(obs[:, 106], 0.5)  # the schedule's command is in every row
    assert sidecar["schedule"] == [{"command": [0.5, 0.0, 0.0], "duration_s": 3.0}]
    assert sidecar["seed"] == 0 and sidecar["robot_digest"] == default_cfg.robot.digest()
    (run,) = run_dirs(smoke_dataset, "gen-reference")
    summary = json.loads((run / "summary.json").read_text())
    segment = summary["segments"][0]
    assert segment["falls"] == 0 and segment["min_contacts"] >= 1
    assert segment["falls_by_cause"] == dict.fromkeys(ETA_NAMES, 0)
    # the feet's contacts after each step: a trot at 0.5 m/s lands a diagonal pair every half
    # period, and the 30 ms after each landing are a real share of the pairs (but not all)
    feet = table[CONTACT_COLUMNS].to_numpy()
    assert feet.dtype == bool and 2 <= feet.sum(axis=1).mean() <= 4
    landing = sidecar["since_touchdown"] < 12
    assert 0.05 < landing.mean() < 0.6
    assert 0.0 < segment["rms_forward_settled"] < 0.2


def test_gen_reference_counts_each_fall_by_the_eta_terms_that_ended_it(tmp_path):
    """Under noise far past DART's (0.3 rad on every target) with eta on, the teacher's legs
    break the eta joint-acceleration limit: the terminations are counted by cause (at least one
    cause per termination in all), that limit among them."""
    noisy = ("gen_reference.action_noise.std=0.3", "constraints.eta.enabled=true")
    res = gcpo("gen-reference", "debug=smoke", "actuator=sea", *noisy, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (run,) = run_dirs(tmp_path, "gen-reference")
    (segment,) = json.loads((run / "summary.json").read_text())["segments"]
    causes = segment["falls_by_cause"]
    assert list(causes) == list(ETA_NAMES) and segment["falls"] > 0
    assert segment["falls"] <= sum(causes.values()) and causes["joint_acceleration"] > 0


def test_gen_reference_names_the_robot_of_each_fall(tmp_path):
    """Under the paper's randomisation with every robot's drives at 30 % (s_t 0.3: the stance
    knees can give 10.5 N m of the ~21 N m walking asks) the trot falls, and the summary lists
    each fall with its robot's draw, and the console their torque scales."""
    weak = ("randomization=paper", "randomization.torque_scale.range=[0.3,0.3]")
    res = gcpo("gen-reference", "debug=smoke", "actuator=sea", *weak, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (run,) = run_dirs(tmp_path, "gen-reference")
    summary = json.loads((run / "summary.json").read_text())
    fallen = summary["fallen_robots"]
    assert summary["falls"] > 0 and len(fallen) == summary["falls"]
    assert all(r["torque_scale"] == 0.3 and r["segment"] == 0 for r in fallen)
    assert all(0.95 * 9.81 <= r["gravity"] <= 1.05 * 9.81 for r in fallen)
    assert "fallen robots' torque scales s_t: 0.30" in res.stdout


def test_a_fall_is_charged_to_the_robot_that_fell():
    """The environment resets itself on a fall, so its draws already hold the next robot when
    the stage sees the termination: the log keeps each episode's draw from its start."""
    cfg = env_config(compose("env_info", ["randomization=paper"]))
    rng = np.random.default_rng(0)
    first, second = (draw_episode(cfg, rng, 1.0) for _ in range(2))
    assert first.torque_scale != second.torque_scale
    log, n = _Log(1), 1
    info = {
        "torque": np.zeros((n, 12)),
        "contacts": np.ones((n, 4), dtype=bool),
        "costs": np.zeros((n, len(KAPPA_NAMES))),
        "eta": np.zeros((n, len(ETA_NAMES)), dtype=bool),
    }
    obs, action = np.zeros((n, len(obs_names()))), np.zeros((n, 12))
    log.new_episodes(np.array([0]), [first])
    log.add(0, 0, obs, action, action, obs, info, np.array([False]))
    log.add(0, 1, obs, action, action, obs, info, np.array([True]))
    log.new_episodes(np.array([0]), [second])  # the reset after the fall
    log.add(1, 0, obs, action, action, obs, info, np.array([False]))
    assert log.fallen_robots() == [{"segment": 0, "env": 0, **first.scalars()}]
    assert _Log(1).fallen_robots() is None  # draws unknown (worker processes)


def test_an_unchanged_dataset_is_read_once(smoke_dataset, default_cfg, tmp_path, monkeypatch):
    """train checks its dataset before Hydra starts the job, then trains on it: one read."""
    path = tmp_path / "copy.parquet"
    source = smoke_dataset / "data" / "reference" / "smoke.parquet"
    path.write_bytes(source.read_bytes())
    path.with_suffix(".json").write_bytes(source.with_suffix(".json").read_bytes())
    reads = []
    real = pd.read_parquet
    monkeypatch.setattr(pd, "read_parquet", lambda p, **kw: reads.append(p) or real(p, **kw))
    digest = default_cfg.robot.digest()
    first, again = load_dataset(path, digest), load_dataset(path, digest)
    assert len(reads) == 1 and first[0] is again[0] and not first[0].flags.writeable
    table = real(path)
    table.iloc[:-1].to_parquet(path)  # rewritten: read (and checked) afresh
    assert len(load_dataset(path, digest)[0]) == len(table) - 1 and len(reads) == 2


def test_layout_and_robot_mismatch_are_refused(smoke_dataset, default_cfg, tmp_path):
    path = smoke_dataset / "data" / "reference" / "smoke.parquet"
    table = pd.read_parquet(path)
    meta = path.with_suffix(".json").read_text()

    renamed = tmp_path / "renamed.parquet"
    table.rename(columns={obs_names()[10]: "joint_position_XX"}).to_parquet(renamed)
    renamed.with_suffix(".json").write_text(meta)
    with pytest.raises(GcpoError, match="observation/action layout"):
        load_dataset(renamed, default_cfg.robot.digest())

    swapped = tmp_path / "swapped.parquet"
    order = list(table.columns)
    order[-1], order[-2] = order[-2], order[-1]
    table[order].to_parquet(swapped)
    swapped.with_suffix(".json").write_text(meta)
    with pytest.raises(GcpoError, match="another order"):
        load_dataset(swapped, default_cfg.robot.digest())

    with pytest.raises(GcpoError, match="was made for robot"):
        load_dataset(path, "0123456789abcdef")
    with pytest.raises(GcpoError, match="does not exist"):
        load_dataset(tmp_path / "missing.parquet", default_cfg.robot.digest())
    assert ACTION_COLUMNS[0] == "target_LF_HAA"


@pytest.mark.parametrize(
    ("arg", "needle"),
    [
        ("gen_reference.num_envs=0", "gen_reference.num_envs"),
        ("gen_reference.delay_ms=-5", "gen_reference.delay_ms"),
        ("gen_reference.weak_drives.share=1.5", "gen_reference.weak_drives.share"),
        ("gen_reference.weak_drives.gain=0", "gen_reference.weak_drives.gain"),
        ("gen_reference.name=../escape", "gen_reference.name"),
        (
            "gen_reference.schedule=[{command:[0.5,0.0],duration_s:1.0}]",
            "gen_reference.schedule[0].command",
        ),
        ("controller.no_such_gain=1", "no_such_gain"),
        ("controller.stance_mode=springs", "controller.stance_mode"),
        ("+controller.balance.no_such_gain=1", "controller.balance.no_such_gain"),
    ],
)
def test_bad_gen_reference_input_writes_nothing(tmp_path, arg, needle):
    res = gcpo("gen-reference", "actuator=sea", arg, cwd=tmp_path)
    assert res.returncode == 2 and needle in res.stderr, res.stderr
    assert not (tmp_path / "data").exists() and not (tmp_path / "outputs").exists()


def test_noise_injection_by_hand():
    """DART's noise: none at std 0; per-environment stds; held for hold_steps; its own stream."""
    action = np.ones((3, 12))
    off = NoiseInjector(action_noise(std=0.0), 3, seed=0)
    assert off(action) is action
    linear = NoiseInjector(action_noise(std=0.1, spread="linear"), 3, seed=0)
    draws = np.stack([linear(action) - action for _ in range(4000)])
    assert (draws[:, 0] == 0).all()  # the first environment runs clean
    np.testing.assert_allclose(draws[:, 1:].std(axis=(0, 2)), [0.05, 0.1], rtol=0.05)
    action = action[:2]
    held = NoiseInjector(action_noise(std=0.1, hold_steps=3), 2, seed=1)
    noise = [held(action) - action for _ in range(6)]
    assert (noise[0] == noise[1]).all() and (noise[1] == noise[2]).all()
    assert not (noise[2] == noise[3]).any() and (noise[3] == noise[5]).all()
    again = NoiseInjector(action_noise(std=0.1, hold_steps=3), 2, seed=1)
    np.testing.assert_array_equal(again(action) - action, noise[0])  # seeded


def test_the_label_is_the_clean_action_and_the_drives_got_the_noisy_one(smoke_dataset):
    """In the smoke dataset (std 0.05 rad by default): executed = label + noise of that std,
    and the next observation's previous-action block holds the executed targets."""
    table = pd.read_parquet(smoke_dataset / "data" / "reference" / "smoke.parquet")
    label = table[ACTION_COLUMNS].to_numpy()
    executed = table[EXECUTED_COLUMNS].to_numpy()
    assert (executed - label).std() == pytest.approx(0.05, rel=0.05)
    first = table[table["env"] == 0].sort_values("step")
    previous = first[[f"action_t-1_{j}" for j in JOINT_NAMES]].to_numpy()[1:]
    np.testing.assert_allclose(previous, first[EXECUTED_COLUMNS].to_numpy()[:-1], atol=1e-6)
    assert np.abs(previous - first[ACTION_COLUMNS].to_numpy()[:-1]).mean() > 0.02


def test_steps_since_start_counts_from_each_move_after_standing():
    from gcpo_cli.reference.dataset import steps_since_start

    command = [0, 0, 0.3, 0.3, 0.3, 0, 0.5, 0.5, 0.4, 0.2, 0.2]  # episode 0; episode 1 below
    table = pd.DataFrame(
        {
            "command_forward": command + [0.2, 0.2],
            "command_lateral": 0.0,
            "command_yaw_rate": 0.0,
        }
    )
    keys = np.array([0] * len(command) + [1, 1])
    far = 10**9
    got = steps_since_start(table, keys).tolist()
    # moving from standing at 2 and at 6 (0.5 -> 0.4 is a change of speed, not a start); the
    # second episode starts moving at its first step
    assert got == [far, far, 0, 1, 2, far, 0, 1, 2, 3, 4, 0, 1]


def test_steps_since_touchdown_counts_from_each_step_that_lands_a_foot():
    from gcpo_cli.reference.dataset import CONTACT_COLUMNS, steps_since_touchdown

    lf = [1, 1, 0, 0, 1, 1, 1, 1, 1]  # LF lifts after step 1 and lands at step 4
    rh = [1, 0, 0, 1, 1, 1, 0, 0, 1]  # RH lands at steps 3 and 8
    feet = np.zeros((len(lf) + 3, 4), dtype=bool)
    feet[: len(lf), 0], feet[: len(lf), 3] = lf, rh
    feet[len(lf) :] = [[0, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]]  # episode 1 lands at its step 1
    table = pd.DataFrame(feet, columns=CONTACT_COLUMNS)
    keys = np.array([0] * len(lf) + [1] * 3)
    far = 10**9
    # nothing has landed in episode 0 before step 3 (its first row has no step before it), and
    # episode 1 does not count episode 0's touchdowns
    got = steps_since_touchdown(table, keys).tolist()
    assert got == [far, far, far, 0, 0, 1, 2, 3, 0, far, 0, 1]


def test_delayed_recording_applies_an_earlier_label_and_keeps_the_prompt_one(tmp_path):
    """gen_reference.delay_ms: the first environment runs without delay, the last one's drives
    get at every step one of the labels of the last round(17.5 ms / 2.5 ms) = 7 steps, late on
    most steps; the label is the action of the state observed."""
    res = gcpo(
        "gen-reference",
        "debug=smoke",
        "actuator=sea",
        "gen_reference.name=late",
        "gen_reference.action_noise.std=0",
        "gen_reference.delay_ms=17.5",
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    table = pd.read_parquet(tmp_path / "data" / "reference" / "late.parquet")
    prompt, late = (table[table["env"] == e].sort_values("step") for e in (0, 1))
    np.testing.assert_array_equal(prompt[EXECUTED_COLUMNS].to_numpy(), prompt[ACTION_COLUMNS])
    label, executed = late[ACTION_COLUMNS].to_numpy(), late[EXECUTED_COLUMNS].to_numpy()
    lag = []
    for t in range(7, len(late)):
        k = [j for j in range(8) if np.array_equal(executed[t], label[t - j])]
        assert k, f"step {t}: the drives got no label of the last 7 steps"
        lag.append(k[0])
    assert np.mean(np.array(lag) > 0) > 0.8 and max(lag) == 7  # U[0, 17.5] ms: mostly late
    assert np.mean(lag) == pytest.approx(3.5, abs=0.5)


def test_weak_drives_by_hand():
    """One drive weakened in each of the first round(share N) environments, different drives in
    turn, over the actuator's own gain scale; none at share 0."""
    weak = WeakDrives(share=0.5, gain=0.5)
    names = weak.drives(5, seed=3)
    assert names[3:] == [None, None] and len(set(names[:3])) == 3
    assert names == weak.drives(5, seed=3) and names != weak.drives(5, seed=4)  # seeded
    base = np.full(12, 2.0)
    scale = weak.gain_scales(5, 3, base.tolist())
    for row, name in zip(scale, names, strict=True):
        expected = base.copy()
        if name is not None:
            expected[JOINT_NAMES.index(name)] = 1.0
        np.testing.assert_array_equal(row, expected)
    assert WeakDrives(share=0.0, gain=0.5).gain_scales(5, 3, None) is None
    assert len(set(WeakDrives(share=1.0, gain=0.5).drives(12, seed=0))) == 12


def test_reference_robust_weakens_every_drive_once_under_the_delays():
    """experiment=reference_robust (the shipped policy's data): the transitions schedule, each of
    the twelve drives weak in exactly one environment, as many nominal ones, delays to 17.5 ms."""
    cfg = compose("gen_reference", ["experiment=reference_robust"])
    g = cfg.gen_reference
    transitions = compose("gen_reference", ["experiment=reference_transitions"]).gen_reference
    assert g.schedule == transitions.schedule and g.delay_ms == 17.5
    weak = WeakDrives(share=g.weak_drives.share, gain=g.weak_drives.gain)
    names = weak.drives(g.num_envs, seed=int(cfg.seed))
    assert sorted(n for n in names if n) == sorted(JOINT_NAMES)
    assert names.count(None) == len(JOINT_NAMES)


def test_a_weak_drive_recording_sags_that_joint_in_its_environment_only(tmp_path):
    """gen_reference.weak_drives: the first of two environments has one drive at half its gain;
    without noise the two run the same commands from the same stance, so only the weak joint's
    following error tells them apart at first, and it is the larger one."""
    res = gcpo(
        "gen-reference",
        "debug=smoke",
        "actuator=sea",
        "gen_reference.name=weak",
        "gen_reference.action_noise.std=0",
        "gen_reference.weak_drives.share=0.5",
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    sidecar = json.loads((tmp_path / "data" / "reference" / "weak.json").read_text())
    name, nominal = sidecar["weak_drive"]
    assert name in JOINT_NAMES and nominal is None
    table = pd.read_parquet(tmp_path / "data" / "reference" / "weak.parquet")
    weak_env, full_env = (table[table["env"] == e].sort_values("step").head(200) for e in (0, 1))
    error = {
        e: (t[f"target_{name}"] - t[f"joint_position_{name}"]).abs().mean()
        for e, t in ((0, weak_env), (1, full_env))
    }
    assert error[0] > 1.15 * error[1], error  # 0.37 against 0.28 rad when written
