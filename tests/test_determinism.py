"""Same seed, same rollout, however the instances are spread over processes."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

import gcpo_cli
from gcpo_cli.env.factory import env_config, make_vector_env
from gcpo_cli.env.protocol import FINAL, INFO, STEP, reward_term_names

NET = str(Path(gcpo_cli.__file__).parents[1] / "pretrained" / "anydrive.pt")  # shipped, in git


def _rollout(
    num_envs: int, workers: int, seed: int, steps: int = 120, extra: tuple[str, ...] = ()
) -> np.ndarray:
    env = gym.make_vec(
        gcpo_cli.ENV_ID,
        num_envs=num_envs,
        workers=workers,
        overrides=["randomization=paper", "task.max_episode_steps=50", *extra],
    )
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    nominal = env_config().robot.nominal_q
    out = [obs]
    for _ in range(steps):
        action = nominal + 0.05 * rng.standard_normal((num_envs, 12))
        obs, reward, *_ = env.step(action)
        out.append(obs)
        out.append(reward[:, None].repeat(109, axis=1))
    env.close()
    return np.stack(out)


def test_same_seed_same_rollout():
    a, b = _rollout(2, 1, seed=5), _rollout(2, 1, seed=5)
    np.testing.assert_array_equal(a, b)
    c = _rollout(2, 1, seed=6)
    assert np.abs(a - c).max() > 1e-3


def test_worker_processes_give_the_same_rollout():
    np.testing.assert_array_equal(_rollout(3, 1, seed=2), _rollout(3, 2, seed=2))


def test_worker_processes_give_the_same_rollout_on_the_actuator_network():
    """The network's torques for an instance do not depend on how many instances share its
    process (36 rows in one, 24 and 12 over two): `gcpo train` drives it, with workers."""
    net = ("actuator=net", f"actuator.path={NET}")
    np.testing.assert_array_equal(
        _rollout(3, 1, seed=2, extra=net), _rollout(3, 2, seed=2, extra=net)
    )


def _steps(workers: int, seed: int = 3) -> list[tuple]:
    """Every step's five returns for 4 instances: 80 quiet steps (episodes end by the time
    limit), then large random targets (they end by eta terms, with causes)."""
    overrides = ["randomization=paper", "task.max_episode_steps=60"]
    env = make_vector_env(4, None, overrides, workers=workers)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    nominal = env_config().robot.nominal_q
    out = []
    for t in range(160):
        scale = 0.6 if t >= 80 else 0.05
        out.append(env.step(nominal + scale * rng.standard_normal((4, 12))))
    env.close()
    return out


def _same(a, b, where: str) -> None:
    if isinstance(a, dict):
        assert list(a) == list(b), where
        for key in a:
            _same(a[key], b[key], f"{where}.{key}")
        return
    assert a.dtype == b.dtype and a.shape == b.shape, where
    np.testing.assert_array_equal(a, b, err_msg=where)


def test_worker_processes_give_the_same_info_field_for_field():
    """The workers' shared table carries every field of the step schema unchanged: the same
    keys in the same order, dtypes, shapes and values as the in-process env."""
    here, spread = _steps(1), _steps(2)
    for t, (a, b) in enumerate(zip(here, spread, strict=True)):
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"step {t}, return {k}")
    assert sum(s[3].sum() for s in here) > 0, "no episode ended by the time limit"
    causes = {c for s in here for c in s[4]["termination_cause"] if c}
    assert causes, "no episode ended by an eta term"


def test_step_info_has_the_declared_fields_shapes_and_dtypes():
    n = 3
    env = make_vector_env(n, None, ["task.max_episode_steps=2"])
    env.reset(seed=0)
    returned = env.step(np.tile(env_config().robot.nominal_q, (n, 1)))
    *arrays, info = env.step(np.tile(env_config().robot.nominal_q, (n, 1)))  # they reset
    env.close()
    assert list(info) == [f.name for f in (*INFO, *FINAL)]
    for f, value in zip(STEP, arrays, strict=True):
        assert value.shape == (n, *f.shape) and value.dtype == f.dtype, f.name
    for f in (*INFO, *FINAL):
        if f.dtype is dict:
            assert list(info[f.name]) == reward_term_names(env_config())
            assert all(v.shape == (n,) and v.dtype == np.float64 for v in info[f.name].values())
        else:
            assert info[f.name].shape == (n, *f.shape) and info[f.name].dtype == f.dtype, f.name
    assert "final_obs" not in returned[4]
