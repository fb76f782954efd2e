"""The learning algorithm against hand computations, toy problems and exact replays."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import configured, make_batch

from gcpo_cli.env.layout import OBS_DIM
from gcpo_cli.hydra_configs import compose
from gcpo_cli.rl.algorithm import AlgParams, plan
from gcpo_cli.rl.build import constraint_params
from gcpo_cli.rl.checkpoint import build_policy, export, policy_from_checkpoint, save_checkpoint
from gcpo_cli.rl.eta import discard_after_violation
from gcpo_cli.rl.gae import gae
from gcpo_cli.rl.guided import (
    GuidedParams,
    ImitationParams,
    ReferencePool,
    guided_update,
    imitation_loss,
)
from gcpo_cli.rl.ppo import PPOParams, backtrack, cost_surrogate, loss_terms, surrogate
from gcpo_cli.rl.runner import Runner
from gcpo_cli.rl.storage import Rollout, SampleBatch
from gcpo_cli.rl.storage import make_batch as make_ppo_batch
from gcpo_cli.rl.trainer import Curriculum, Exploration, Trainer


def algo(cls, key: str, **changes):
    """``cls`` from conf/algo/gcpo.yaml's ``key``, with the test's ``changes``."""
    return configured(cls, "train", f"algo.{key}", **changes)


ARCH = {"actor_hidden": [32, 16], "critic_hidden": [32, 16], "init_std": 0.1}


def policy(seed: int = 0):
    torch.manual_seed(seed)
    return build_policy(ARCH, np.linspace(-0.5, 0.5, 12))


def test_gae_by_hand_with_truncation_and_termination():
    # step 1 is a time-limit truncation (bootstrap from V(final obs) = 9), step 2 a termination
    rewards = np.array([[1.0], [2.0], [3.0]])
    values = np.array([[0.5], [0.4], [0.3]])
    next_values = np.array([[0.4], [9.0], [0.7]])
    terminated = np.array([[False], [False], [True]])
    truncated = np.array([[False], [True], [False]])
    adv, ret = gae(rewards, values, next_values, terminated, truncated, gamma=0.9, lam=0.8)
    expected = [0.86 + 0.9 * 0.8 * 9.7, 2 + 0.9 * 9.0 - 0.4, 3 - 0.3]
    np.testing.assert_allclose(adv[:, 0], expected)
    np.testing.assert_allclose(ret, adv + values)
    # the same flags serve a trailing cost dimension, each cost on its own
    costs = np.stack([rewards, 2 * rewards], axis=2)
    cadv, _ = gae(costs, np.zeros((3, 1, 2)), np.zeros((3, 1, 2)), terminated, truncated, 0.9, 0.8)
    np.testing.assert_allclose(cadv[:, 0, 0], [1 + 0.72 * 2, 2, 3])
    np.testing.assert_allclose(cadv[:, 0, 1], 2 * cadv[:, 0, 0])


def test_clipped_surrogates_by_hand():
    ratio = torch.tensor([0.5, 1.0, 1.5])
    adv = torch.tensor([1.0, -1.0, 2.0])
    assert float(surrogate(ratio, adv, 0.2)) == pytest.approx((0.5 - 1.0 + 2.4) / 3)
    # costs take the pessimistic side: the larger estimate of the cost change
    change = cost_surrogate(ratio, adv[:, None], 0.2)
    assert float(change[0]) == pytest.approx((0.8 - 1.0 + 3.0) / 3)


def test_acppo_loss_matches_a_hand_computation():
    pi = policy()
    g = torch.Generator().manual_seed(1)
    obs = torch.randn(6, OBS_DIM, generator=g)
    actions = pi.mean(obs).detach() + 0.1 * torch.randn(6, 12, generator=g)
    batch = SampleBatch(
        obs=obs,
        actions=actions,
        logp=torch.randn(6, generator=g) * 0.1 + 20.0,
        advantages=torch.randn(6, generator=g),
        returns=torch.randn(6, 6, generator=g),
        cost_advantages=torch.randn(6, 5, generator=g),
        mean_costs=torch.rand(5, generator=g),
        kept=1.0,
        discarded=0,
        advantage_std=4.0,  # the reward advantages were divided by 4: so is the cost term
    )
    p = algo(PPOParams, "ppo", clip=0.2, value_coef=0.5, entropy_coef=0.01)
    zeta = torch.tensor([1.0, 0.5, 0.0, 2.0, 1.0])
    terms = loss_terms(pi, batch, torch.arange(6), p, zeta)
    with torch.no_grad():
        mu, log_std = pi.mean(obs), pi.log_std
        std = log_std.exp()
        logp = (-0.5 * ((actions - mu) / std) ** 2 - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
        r = torch.exp(logp - batch.logp)
        rc = r.clamp(0.8, 1.2)
        l_clip = torch.min(r * batch.advantages, rc * batch.advantages).mean()
        a_c = batch.cost_advantages
        j_c = batch.mean_costs + torch.max(r[:, None] * a_c, rc[:, None] * a_c).mean(0)
        l_cclip = l_clip - (zeta * j_c).sum() / 4.0
        l_vf = ((pi.values(obs) - batch.returns) ** 2).mean()
        entropy = (0.5 + 0.5 * math.log(2 * math.pi) + log_std).sum()
        expected = -(l_cclip - 0.5 * l_vf + 0.01 * entropy)
    assert float(terms["loss"].detach()) == pytest.approx(float(expected), rel=1e-5)
    penalty = float((zeta * j_c).sum()) / 4
    assert float(terms["penalty"].detach()) == pytest.approx(penalty, rel=1e-5)


def test_backtracking_rejects_a_step_that_breaks_the_constraint():
    # maximise theta subject to theta^2 <= 1, from theta_k = 0.5; the update jumps to 2.0
    theta = torch.nn.Parameter(torch.tensor([2.0]))
    step = backtrack(
        [torch.tensor([0.5])],
        [torch.tensor([2.0])],
        [theta],
        lambda: theta.detach().numpy() ** 2,
        limits=np.array([1.0]),
        start=np.array([0.25]),
        shrink=0.5,
        max_steps=10,
    )
    assert step == 0.25 and float(theta.detach()) == pytest.approx(0.875)  # 0.875^2 <= 1 < 1.25^2
    # pi_k already breaks the limit and every step makes it worse: revert to theta_k
    theta = torch.nn.Parameter(torch.tensor([3.0]))
    step = backtrack(
        [torch.tensor([2.0])],
        [torch.tensor([3.0])],
        [theta],
        lambda: theta.detach().numpy() ** 2,
        limits=np.array([1.0]),
        start=np.array([4.0]),
        shrink=0.5,
        max_steps=5,
    )
    assert step == 0.0 and float(theta.detach()) == 2.0


def test_guided_update_reduces_the_error_and_consumes_the_pairs(rng):
    pi = policy()
    obs = rng.normal(0, 1, (500, OBS_DIM)).astype(np.float32)
    target = np.tanh(obs[:, :12]) * 0.3 + 0.1
    pool = ReferencePool(obs, target, rng)
    opt = torch.optim.Adam(pi.actor.parameters(), lr=1e-2)
    p = algo(
        GuidedParams,
        "guided",
        n_batch=10,
        lr=1e-2,
        entropy_decrease=0.2,
        min_log_std=-5,
        mode="literal",
    )
    log_std = pi.log_std.detach().clone()
    out = guided_update(pi, opt, pool, it_max=2000, p=p)
    assert out["guided_pairs"] == 200 and len(pool) == 300
    assert out["guided_mse_after"] < 0.5 * out["guided_mse_before"]
    torch.testing.assert_close(pi.log_std.detach(), log_std - 0.2)
    used = set(map(tuple, obs[:, :3].round(5).tolist())) - {
        tuple(r) for r in pool.obs[pool.remaining, :3].round(5).tolist()
    }
    assert len(used) == 200  # the used pairs are gone from D


def test_fit_mode_keeps_whole_episodes_out_and_never_empties_the_set(rng):
    """fit: it_max pair visits in minibatches over the training episodes; the held-out episodes
    are never trained on, and their MSE is what is logged."""
    pi = policy()
    obs = rng.normal(0, 1, (600, OBS_DIM)).astype(np.float32)
    target = np.tanh(obs[:, :12]) * 0.3 + 0.1
    episodes = np.repeat(np.arange(20), 30)  # 20 episodes of 30 steps
    pool = ReferencePool(obs, target, np.random.default_rng(0), episodes, val_fraction=0.1)
    held = set(episodes[pool.val_idx].tolist())
    assert len(held) == 2 and not held & set(episodes[pool.train_idx].tolist())
    seen = []
    original = pool.minibatch

    def spy(size):
        batch = original(size)
        seen.extend(batch[0][:, 0].tolist())
        return batch

    pool.minibatch = spy
    opt = torch.optim.Adam(pi.actor.parameters(), lr=3e-3)
    p = algo(
        GuidedParams,
        "guided",
        lr=3e-3,
        entropy_decrease=0.0,
        mode="fit",
        minibatch=64,
        val_fraction=0.1,
    )
    first = guided_update(pi, opt, pool, it_max=64 * 150, p=p)
    assert first["guided_steps"] == 150 and first["guided_val_pairs"] == 60
    assert first["guided_mse_val"] < 0.5 * first["guided_mse_before"]
    assert not set(seen) & set(obs[pool.val_idx, 0].tolist())  # held-out pairs never visited
    assert len(set(seen)) == len(pool.train_idx)  # every training pair, in passes
    again = guided_update(pi, opt, pool, it_max=64 * 10, p=p)
    assert again["guided_pairs"] == 640  # D is not used up


def test_eta_discard_on_crafted_episodes():
    steps = 10
    terminated = np.zeros((steps, 4), dtype=bool)
    truncated = np.zeros((steps, 4), dtype=bool)
    violating = np.zeros((steps, 4), dtype=bool)
    violating[5:8, 0], terminated[7, 0] = True, True  # kappa from step 5, eta at 7
    terminated[3, 1] = True  # eta without a kappa violation at its step
    truncated[2, 2], violating[3:7, 2], terminated[6, 2] = True, True, True  # violating from reset
    violating[:, 3], terminated[9, 3] = True, True  # longer than max_discard
    keep, terminal = discard_after_violation(terminated, violating, truncated, max_discard=4)
    assert keep[:, 0].tolist() == [True] * 5 + [False] * 3 + [True] * 2
    assert np.flatnonzero(terminal[:, 0]).tolist() == [4]
    assert keep[:, 1].all() and np.flatnonzero(terminal[:, 1]).tolist() == [3]
    assert (~keep[3:7, 2]).all() and keep[:3, 2].all() and not terminal[:, 2].any()
    assert keep[:6, 3].all() and (~keep[6:, 3]).all() and np.flatnonzero(terminal[:, 3]) == [5]


def test_batch_drops_discarded_steps_and_penalises_the_last_kept_one():
    r = Rollout(6, 1, OBS_DIM, 12, 5)
    r.obs[:] = np.random.default_rng(0).normal(0, 1, r.obs.shape)
    r.rewards[:] = 1.0
    r.costs[3:, 0, 1] = 1.0  # joint acceleration violated from step 3 ...
    r.terminated[5, 0] = True  # ... until the no-go termination at step 5
    batch = make_ppo_batch(r, policy(), gamma=0.5, lam=1.0, max_discard=100, terminal_reward=-8)
    assert len(batch.obs) == 3 and batch.discarded == 3
    values = policy().values(torch.as_tensor(r.obs[:3, 0])).detach().numpy()[:, 0]
    # returns with the penalty on step 2, which is now terminal: 1 + 0.5 (1 + 0.5 (1 - 8))
    np.testing.assert_allclose(
        batch.returns[:, 0].numpy(), [1 + 0.5 * (1 + 0.5 * -7), 1 + 0.5 * -7, -7], rtol=1e-5
    )
    assert values.shape == (3,)


def small_trainer(seed: int = 0, update_threads: int = 1) -> Trainer:
    env = make_batch(2, ("randomization=paper", "task.max_episode_steps=1000"))
    reference = np.random.default_rng(seed).normal(0, 1, (400, OBS_DIM)).astype(np.float32)
    pool = ReferencePool(reference, reference[:, 10:22] * 0.1, np.random.default_rng(seed))
    constraints = dataclasses.replace(
        constraint_params(compose("train").algo.constraints),
        zeta=np.ones(5),
        limits=np.full(5, 0.05),
        hard=np.array([True, True, True, False, True]),
        indicator=True,
        eta_terminal_reward=-1.0,
        eta_max_discard=50,
    )
    torch.manual_seed(seed)
    return Trainer(
        env,
        build_policy(ARCH, env.cfg.robot.nominal_q),
        16,
        algo(PPOParams, "ppo", epochs=2, minibatches=2),
        3e-4,
        constraints,
        Curriculum(0.1, 0.9, 0.3, 0.9),
        algo(GuidedParams, "guided", n_batch=4, minibatch=32),
        pool,
        seed,
        algo(Exploration, "exploration"),
        critic_warmup=0,
        freeze_norm=False,  # this test trainer's normaliser follows its rollouts
        imitation=algo(ImitationParams, "imitation"),
        update_threads=update_threads,
    )


def run_plan(trainer: Trainer, steps, until: int) -> list[dict]:
    rows = []
    while trainer.plan_index < until:
        s = steps[trainer.plan_index]
        rows.append(
            trainer.guided(s.it_max) if s.kind == "guided" else trainer.policy_optimization(s.kind)
        )
        trainer.plan_index += 1
    return rows


SCHEDULE = AlgParams(
    "gcpo", outer_iterations=3, c_max=64, s_max=400, lambda_d=-1.0, hard_iterations=1, c_max_hard=32
)


def test_hard_alpha_puts_a_guided_update_before_each_hard_iteration():
    two_hard = dataclasses.replace(SCHEDULE, hard_iterations=2, c_max_hard=64, hard_alpha=0.25)
    steps = plan(two_hard, batch_steps=32)
    hard = [(s.kind, s.phase, s.it_max) for s in steps if s.phase == "h"]
    assert hard == [("guided", "h", 100), ("hcppo", "h", 0), ("hcppo", "h", 0)] * 2
    # without it (Alg. 1 as written), and for cppo with it: no guided step in the hard loop
    for other in (
        dataclasses.replace(two_hard, hard_alpha=0.0),
        dataclasses.replace(two_hard, name="cppo"),
    ):
        assert [s.kind for s in plan(other, 32) if s.phase == "h"] == ["hcppo"] * 4


def test_plan_is_alg1_unrolled():
    kinds = [s.kind for s in plan(SCHEDULE, batch_steps=32)]
    assert kinds == ["guided", "guided", "guided", "acppo", "acppo", "hcppo"]
    assert [s.kind for s in plan(AlgParams("cppo", *list(vars(SCHEDULE).values())[1:]), 32)] == [
        "acppo",
        "acppo",
        "acppo",
        "acppo",
        "acppo",
        "acppo",
        "hcppo",
    ]
    assert {s.kind for s in plan(AlgParams("ppo", *list(vars(SCHEDULE).values())[1:]), 32)} == {
        "ppo"
    }


def _same_rows(xs: list[dict], ys: list[dict]) -> None:
    for x, y in zip(xs, ys, strict=True):
        assert x.keys() == y.keys()
        for k in x.keys() - {"collect_s", "update_s"}:  # timings differ run to run
            assert x[k] == y[k] or (np.isnan(x[k]) and np.isnan(y[k])), k


def test_same_seed_same_run():
    steps = plan(SCHEDULE, batch_steps=32)
    _same_rows(
        run_plan(small_trainer(), steps, len(steps)), run_plan(small_trainer(), steps, len(steps))
    )


def test_updates_run_on_update_threads_and_rollouts_on_the_stages_own(monkeypatch):
    """train.update_threads: the PPO and guided updates use more torch threads (the workers
    wait meanwhile), the rollouts go on with the stage's one, and a run is still the same
    under its seed."""
    import gcpo_cli.rl.trainer as trainer_module

    seen = {"update": set(), "guided": set(), "collect": set()}
    real_update, real_guided = trainer_module.update, trainer_module.guided_update

    def update(*args, **kwargs):
        seen["update"].add(torch.get_num_threads())
        return real_update(*args, **kwargs)

    def guided(*args, **kwargs):
        seen["guided"].add(torch.get_num_threads())
        return real_guided(*args, **kwargs)

    monkeypatch.setattr(trainer_module, "update", update)
    monkeypatch.setattr(trainer_module, "guided_update", guided)
    torch.set_num_threads(1)
    steps = plan(SCHEDULE, batch_steps=32)
    runs = []
    for _ in range(2):
        t = small_trainer(update_threads=2)
        real_step = t.env.step

        def step(actions, real_step=real_step):
            seen["collect"].add(torch.get_num_threads())
            return real_step(actions)

        t.env.step = step
        runs.append(run_plan(t, steps, len(steps)))
    assert seen == {"update": {2}, "guided": {2}, "collect": {1}}
    assert torch.get_num_threads() == 1
    _same_rows(*runs)


def test_episodes_span_policy_iterations():
    """No reset between rollouts: every environment's step counter runs on unless its episode
    ended (the env's own autoreset restarts only those)."""
    t = small_trainer()
    t.collect()
    after_one = t.env.steps.copy()
    assert (after_one == 16).all()  # 16 steps each, from a reset
    t.collect()
    assert (t.env.steps == 32).all()  # the same episodes, 16 steps further
    assert (t._length == 32).all()


def test_discounted_return_of_an_episode_that_spans_rollouts():
    """An episode's discounted return accumulates over the rollouts it spans (by hand, from
    the stored rewards), and the statistic averages ended and still-running episodes."""
    t = small_trainer()
    t.env.cfg = dataclasses.replace(t.env.cfg, max_episode_steps=24)  # ends in rollout 2
    gamma = t.ppo.gamma
    t.collect()
    first = t.rollout.rewards.copy()  # (16, 2)
    discount = gamma ** np.arange(16)[:, None]
    np.testing.assert_allclose(t._return, (first * discount).sum(0))
    stats = t.collect()
    second = t.rollout.rewards
    assert t.rollout.truncated[7].all() and stats["episodes_ended"] == 2
    whole = np.concatenate([first, second[:8]])  # the 24 steps of each ended episode
    ended = (whole * gamma ** np.arange(24)[:, None]).sum(0)
    running = (second[8:] * gamma ** np.arange(8)[:, None]).sum(0)  # the next 8 steps
    assert stats["discounted_return"] == pytest.approx(np.mean([*ended, *running]))


def test_resume_restores_everything_but_the_episodes(tmp_path):
    """A resumed run starts fresh episodes at its resume point (simulator states are not
    checkpointed); everything else continues exactly: it equals the uninterrupted run with its
    environments reset at that point."""
    steps = plan(SCHEDULE, batch_steps=32)
    b = small_trainer()
    run_plan(b, steps, 4)
    save_checkpoint(tmp_path / "mid.pt", b.state_dict(), ARCH, {}, {})
    payload = torch.load(tmp_path / "mid.pt", weights_only=True)
    c = small_trainer(seed=0)
    c.load_state_dict(payload["trainer"])
    assert c.iteration == b.iteration and c.noise_scale == b.noise_scale and c._obs is None
    b._obs = None  # what resuming means: the next rollout starts from a seeded reset
    _same_rows(run_plan(b, steps, len(steps)), run_plan(c, steps, len(steps)))
    for pb, pc in zip(b.policy.parameters(), c.policy.parameters(), strict=True):
        torch.testing.assert_close(pb, pc, rtol=0, atol=0)
    assert b.env_steps == c.env_steps and b.reward_scale == c.reward_scale


def test_a_kill_right_after_last_pt_leaves_every_row_it_holds_in_metrics(tmp_path):
    """metrics.csv is written before the last.pt that holds its step, so a resume (rows before
    the checkpoint's plan index) never has a gap; written after it, a SIGKILL between the two
    lost a row (tests/faults/test_kill.py, measured)."""
    killed = []

    def save(name: str, state: dict) -> None:
        save_checkpoint(tmp_path / name, state, ARCH, {}, {})
        if name == "last.pt" and not killed:
            killed.append(name)
            raise KeyboardInterrupt  # the process dies right after the write

    steps = plan(SCHEDULE, batch_steps=32)
    runner = Runner(small_trainer(), steps, tmp_path, save=save, checkpoint_every=1)
    with pytest.raises(KeyboardInterrupt):
        runner.learn()
    saved = torch.load(tmp_path / "last.pt", weights_only=True)["trainer"]["counters"]
    rows = pd.read_csv(tmp_path / "metrics.csv")["plan_index"].tolist()
    assert saved["plan_index"] >= 1 and steps[saved["plan_index"] - 1].kind != "guided"
    assert [r for r in rows if r < saved["plan_index"]] == list(range(saved["plan_index"]))


def test_the_cost_penalty_is_in_reward_units():
    # zeta_i is the reward per step a violating step costs: with ten times the reward, the
    # normalised reward surrogate is unchanged and the cost term weighs a tenth as much.
    gen = np.random.default_rng(5)
    r = Rollout(8, 2, OBS_DIM, 12, 5)
    r.obs[:] = gen.normal(0, 1, r.obs.shape)
    r.next_obs[:] = gen.normal(0, 1, r.next_obs.shape)
    r.actions[:] = gen.normal(0, 0.1, r.actions.shape)
    r.rewards[:] = gen.normal(0, 1, r.rewards.shape)
    r.costs[:] = gen.random(r.costs.shape) < 0.3
    pi, zeta = policy(), torch.ones(5)
    with torch.no_grad():  # V = 0: the advantages are the discounted sums, linear in the reward
        for prm in pi.critic.parameters():
            prm.zero_()
    terms = []
    for scale in (1.0, 10.0):
        r.rewards *= scale
        b = make_ppo_batch(r, pi, gamma=0.9, lam=0.9, max_discard=0, terminal_reward=0)
        terms.append(loss_terms(pi, b, torch.arange(len(b.obs)), algo(PPOParams, "ppo"), zeta))
    assert float(terms[1]["surrogate"]) == pytest.approx(float(terms[0]["surrogate"]), abs=1e-6)
    assert float(terms[1]["penalty"]) == pytest.approx(float(terms[0]["penalty"]) / 10, rel=1e-4)


def test_a_truncated_step_bootstraps_from_its_final_observation():
    r = Rollout(3, 1, OBS_DIM, 12, 5)
    gen = np.random.default_rng(4)
    r.obs[:] = gen.normal(0, 1, r.obs.shape)
    r.next_obs[:] = gen.normal(0, 1, r.next_obs.shape)
    r.rewards[:] = 1.0
    r.truncated[1, 0] = True  # a time limit after step 1; step 2 starts a new episode
    pi = policy()
    batch = make_ppo_batch(r, pi, gamma=0.5, lam=1.0, max_discard=10, terminal_reward=-1)
    with torch.no_grad():
        v = lambda o: float(pi.values(torch.as_tensor(o[None]))[0, 0])  # noqa: E731
    ret = batch.returns[:, 0].numpy()
    assert ret[1] == pytest.approx(1 + 0.5 * v(r.next_obs[1, 0]), rel=1e-5)  # V(final obs)
    assert ret[0] == pytest.approx(1 + 0.5 * ret[1], rel=1e-5)
    assert ret[2] == pytest.approx(1 + 0.5 * v(r.next_obs[2, 0]), rel=1e-5)  # the rollout's end


def test_checkpoint_round_trip_and_exports_give_the_same_actions(tmp_path):
    import onnxruntime

    t = small_trainer()
    run_plan(t, plan(SCHEDULE, 32), 4)
    save_checkpoint(tmp_path / "last.pt", t.state_dict(), ARCH, {"seed": 0}, {})
    again = policy_from_checkpoint(torch.load(tmp_path / "last.pt", weights_only=True))
    obs = torch.as_tensor(np.random.default_rng(3).normal(0, 1, (7, OBS_DIM)), dtype=torch.float32)
    with torch.no_grad():
        expected = t.policy.mean(obs)
        torch.testing.assert_close(again.mean(obs), expected, rtol=0, atol=0)
    ts_path, onnx_path = export(tmp_path / "last.pt", tmp_path)
    with torch.no_grad():
        torch.testing.assert_close(torch.jit.load(str(ts_path))(obs), expected)
    session = onnxruntime.InferenceSession(str(onnx_path))
    (onnx_out,) = session.run(None, {"obs": obs.numpy()})
    np.testing.assert_allclose(onnx_out, expected.numpy(), rtol=1e-5, atol=1e-6)


def test_imitation_loss_is_the_teachers_nll_without_the_log_std_term(rng):
    pi = policy()
    obs = rng.normal(0, 1, (64, OBS_DIM)).astype(np.float32)
    target = rng.normal(0, 0.1, (64, 12)).astype(np.float32)
    pool = ReferencePool(obs, target, np.random.default_rng(1))
    loss = imitation_loss(pi, pool, 64)  # one pass: every pair once
    with torch.no_grad():
        var = torch.exp(pi.log_std) ** 2
        order = pool.order[:64]
        mu = pi.mean(torch.as_tensor(obs[order]))
        hand = (((mu - torch.as_tensor(target[order])) ** 2) / (2 * var)).sum(-1).mean()
    assert float(loss.detach()) == pytest.approx(float(hand), rel=1e-5)
    loss.backward()
    assert pi.log_std.grad is None  # sigma is left to the RL objective


def test_ar1_exploration_keeps_the_marginal_and_correlates_in_time():
    t = small_trainer()
    t.exploration = algo(Exploration, "exploration", kind="ar1", correlation=0.9)
    noise, draws = torch.zeros(2000, 12), []
    for _ in range(400):
        noise = t._draw_noise(noise, np.zeros(2000, bool))
        draws.append(noise.clone())
    x = torch.stack(draws)[100:]  # past the start-up
    assert float(x.std()) == pytest.approx(1.0, abs=0.03)
    lag1 = float((x[1:] * x[:-1]).mean() / (x * x).mean())
    assert lag1 == pytest.approx(0.9, abs=0.02)
    fresh = t._draw_noise(noise, np.ones(2000, bool))  # a new episode: uncorrelated again
    assert abs(float((fresh * noise).mean())) < 0.05


def test_periodic_evaluation_of_a_standing_policy_scores_the_commands(tmp_path):
    """A policy that holds the nominal stance stands: its settled forward RMS is the command
    itself and nothing falls."""
    from gcpo_cli.hydra_app import resolved
    from gcpo_cli.hydra_configs import compose
    from gcpo_cli.rl.evaluation import EvalParams, PeriodicEvaluation

    plain = resolved(compose("train", ["actuator=pd", "task=walk"]))
    commands = ((0.25, 0, 0), (0.5, 0, 0))
    p = configured(
        EvalParams, "train", "train.eval", every=1, commands=commands, seconds=1.0, settle_s=0.5
    )
    evaluation = PeriodicEvaluation(plain, p)
    pi = policy()
    with torch.no_grad():
        pi.actor[-1].weight.zero_()  # the mean is exactly the nominal offset
    pi.action_offset.copy_(torch.as_tensor(evaluation.env.cfg.robot.nominal_q))
    out = evaluation(pi)
    evaluation.close()
    assert out["eval_falls"] == 0 and out["eval_two_feet_pct"] == 100.0
    assert out["eval_rms_forward_0.25_0_0"] == pytest.approx(0.25, abs=0.02)
    assert out["eval_rms_forward_0.5_0_0"] == pytest.approx(0.5, abs=0.02)  # task=walk resamples
    assert out["eval_rms_forward_max"] == out["eval_rms_forward_0.5_0_0"]  # ... not here


def test_background_evaluation_judges_the_policy_as_it_was_submitted():
    """train.eval.background: the evaluation in a child process gives the in-process figures,
    for the policy as it was when submitted (an update after it does not reach the copy)."""
    from gcpo_cli.hydra_app import resolved
    from gcpo_cli.hydra_configs import compose
    from gcpo_cli.rl.evaluation import BackgroundEvaluation, EvalParams, PeriodicEvaluation

    plain = resolved(compose("train", ["actuator=pd", "task=walk"]))
    p = configured(
        EvalParams,
        "train",
        "train.eval",
        every=1,
        commands=((0.5, 0, 0),),
        seconds=0.4,
        settle_s=0.2,
    )
    here, there = PeriodicEvaluation(plain, p), BackgroundEvaluation(plain, p)
    pi = policy()
    try:
        there.submit(7, pi)
        expected = here(pi)
        with torch.no_grad():
            pi.actor[-1].bias.add_(0.3)  # the next update
        (tag, figures), *more = there.wait()
    finally:
        here.close()
        there.close()
    assert tag == 7 and not more and figures["eval_s"] > 0
    assert {k: figures[k] for k in expected} == expected


def test_periodic_evaluation_can_start_each_command_from_standing_still():
    """With stand_s the policy first sees a zero command, then the command; the RMS counts from
    settle_s after the command (a standing policy still scores the command itself)."""
    from gcpo_cli.env.layout import obs_slices
    from gcpo_cli.hydra_app import resolved
    from gcpo_cli.hydra_configs import compose
    from gcpo_cli.rl.evaluation import EvalParams, PeriodicEvaluation

    plain = resolved(compose("train", ["actuator=pd", "task=walk"]))
    timing = dict(seconds=0.5, settle_s=0.25, stand_s=0.25)
    p = configured(EvalParams, "train", "train.eval", every=1, commands=((0.5, 0, 0),), **timing)
    evaluation = PeriodicEvaluation(plain, p)
    pi = policy()
    with torch.no_grad():
        pi.actor[-1].weight.zero_()
    pi.action_offset.copy_(torch.as_tensor(evaluation.env.cfg.robot.nominal_q))
    seen = []

    class Recording:
        def mean(self, obs):
            seen.append(obs[0, obs_slices()["command"]].clone())
            return pi.mean(obs)

    out = evaluation(Recording())
    evaluation.close()
    stand = int(round(0.25 / evaluation.dt))
    assert len(seen) == evaluation.steps == stand + int(round(0.5 / evaluation.dt))
    assert all(float(c.abs().max()) == 0 for c in seen[:stand])
    assert all(c.tolist() == pytest.approx([0.5, 0, 0]) for c in seen[stand:])
    assert out["eval_rms_forward_0.5_0_0"] == pytest.approx(0.5, abs=0.02)


def test_init_from_starts_from_a_checkpoints_policy_and_refuses_another_shape(tmp_path):
    from gcpo_cli.errors import GcpoError
    from gcpo_cli.hydra_app import resolved
    from gcpo_cli.hydra_configs import compose
    from gcpo_cli.rl.build import initial_policy

    cfg = compose("train", ["actuator=pd", "policy.actor_hidden=[32,16]"])
    env = make_batch(1)
    trained = policy(seed=3)
    trained.log_std.data.fill_(-2.0)
    arch = {**ARCH, "critic_hidden": list(cfg.policy.critic_hidden)}
    trained = build_policy(arch, env.cfg.robot.nominal_q)
    trained.log_std.data.fill_(-2.0)
    save_checkpoint(tmp_path / "t.pt", {"policy": trained.state_dict()}, arch, resolved(cfg), {})
    cfg.train.init_from = str(tmp_path / "t.pt")
    cfg.policy.init_std = ARCH["init_std"]
    started = initial_policy(cfg, env, env.cfg)
    for a, b in zip(started.state_dict().values(), trained.state_dict().values(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    cfg.policy.actor_hidden = [64]
    with pytest.raises(GcpoError, match="train.init_from"):
        initial_policy(cfg, env, env.cfg)
    env.close()


def test_hcppo_recovery_weights_exactly_the_hard_constraints_pi_k_breaks():
    t = small_trainer()
    t.c = dataclasses.replace(t.c, limits=np.zeros(5), recovery_zeta=2.5)  # any cost breaks
    stats = t.policy_optimization("hcppo")
    for k, name in enumerate(("joint_speed", "joint_acceleration", "foot_region", "zmp")):
        broken = t.c.hard[k] and stats[f"cost_{name}"] > 0
        assert stats[f"zeta_{name}"] == (2.5 if broken else 0.0), name
    assert stats["zeta_zmp"] == 0.0  # not a hard constraint (the paper leaves ZMP out of hCPPO)


def test_hcppo_exploration_std_is_set_once_at_the_phases_start_and_survives_a_resume(tmp_path):
    t = small_trainer()
    t.exploration = dataclasses.replace(t.exploration, hard_std=0.02)
    t.imitation = dataclasses.replace(t.imitation, coef=1.0, floor=0.1, hard_coef=0.06)
    acppo = t.policy_optimization("acppo", alpha=0.5)
    assert acppo["log_std_mean"] == pytest.approx(np.log(0.1), abs=0.05)  # aCPPO: untouched
    assert acppo["imitation_weight"] == pytest.approx(0.5)
    with torch.no_grad():
        t.policy.log_std += 0.3  # the set std is not the aCPPO phase's ...
    first = t.policy_optimization("hcppo")
    assert first["imitation_weight"] == pytest.approx(0.006)  # hard_coef x the floor
    assert first["log_std_mean"] == pytest.approx(np.log(0.02), abs=0.05)
    # a guided update of the hard loop (hard_alpha) lowers it by entropy_decrease as usual but
    # does not lift it back to min_log_std (-2.5: sigma 0.082), and stops at log(hard_std)
    with torch.no_grad():
        t.policy.log_std.add_(0.03)  # a little above the floor: the decrease shows, then stops
    before = t.policy.log_std.detach().clone()
    assert t.guided(64)["guided_pairs"] > 0
    assert torch.equal(t.policy.log_std.detach(), before.sub(0.05).clamp(min=np.log(0.02)))
    assert float(t.policy.log_std.min()) > float(before.min()) - 0.05  # the clamp acted
    assert float(t.policy.log_std.max()) < t.guided_params.min_log_std
    with torch.no_grad():
        t.policy.log_std += 0.3
    save_checkpoint(tmp_path / "h.pt", t.state_dict(), ARCH, {}, {})
    resumed = small_trainer()
    resumed.exploration = t.exploration
    resumed.load_state_dict(torch.load(tmp_path / "h.pt", weights_only=True)["trainer"])
    later = resumed.policy_optimization("hcppo")  # ... neither later nor after a resume
    assert later["log_std_mean"] == pytest.approx(np.log(0.02) + 0.3, abs=0.05)


def test_pair_weights_by_hand():
    """Starts at start_weight, the first touchdown_window_s after a landing at touchdown_weight,
    the larger where both hold; touchdown_weight 1 leaves the start weights as they were."""
    from gcpo_cli.rl.guided import pair_weights

    p = algo(GuidedParams, "guided", start_weight=20.0, start_window_s=0.01)
    far = 10**9
    since_start = np.array([0, 3, 4, far, far, far])  # 0.01 s = 4 steps of 2.5 ms
    since_touchdown = np.array([far, 0, far, 11, 12, far])  # 0.03 s = 12 steps
    assert pair_weights(since_start, since_touchdown, p, 0.0025).tolist() == [20, 20, 1, 1, 1, 1]
    p = dataclasses.replace(p, touchdown_weight=5.0)
    assert pair_weights(since_start, since_touchdown, p, 0.0025).tolist() == [20, 20, 1, 5, 1, 1]
    p = dataclasses.replace(p, touchdown_weight=50.0)
    assert pair_weights(since_start, since_touchdown, p, 0.0025).tolist() == [20, 50, 1, 50, 1, 1]


def test_start_pairs_are_drawn_in_proportion_to_their_weight(rng):
    obs = rng.normal(0, 1, (1000, OBS_DIM)).astype(np.float32)
    obs[:, 0] = np.arange(1000)
    weights = np.ones(1000)
    weights[:50] = 20.0  # 50 start pairs at 20x: half of all draws
    pool = ReferencePool(obs, obs[:, :12], np.random.default_rng(0), weights=weights)
    drawn = np.concatenate([pool.minibatch(500)[0][:, 0] for _ in range(40)])
    assert (drawn < 50).mean() == pytest.approx(50 * 20 / (50 * 20 + 950), abs=0.02)


def test_weighted_draws_are_numpys_choice_pair_for_pair(rng):
    """The pool inverts the weights' cumulative distribution, built once; numpy's
    ``choice(p=...)`` builds it on every call. Same pairs, same generator state after, over
    minibatches of several sizes and a held-out part."""
    n = 5000
    obs = rng.normal(0, 1, (n, OBS_DIM)).astype(np.float32)
    obs[:, 0] = np.arange(n)
    weights = rng.choice([1.0, 5.0, 20.0], n, p=[0.9, 0.07, 0.03])
    episodes = np.repeat(np.arange(50), 100)
    pool = ReferencePool(
        obs, obs[:, :12], np.random.default_rng(3), episodes, val_fraction=0.1, weights=weights
    )
    shadow = np.random.default_rng(3)  # the same draws up to the pool's first minibatch
    held = shadow.choice(np.unique(episodes), 5, replace=False)
    train = np.flatnonzero(~np.isin(episodes, held))
    shadow.permutation(train), shadow.permutation(train)  # the literal and fit orders
    p = weights[train] / weights[train].sum()
    for size in (1, 7, 512, 4096, 3):
        drawn = pool.minibatch(size)[0][:, 0].astype(int)
        np.testing.assert_array_equal(drawn, shadow.choice(train, size, p=p))
    assert pool.rng.random() == shadow.random()


def test_reference_states_get_the_observation_noise_and_the_labels_stay_clean(rng):
    """``algo.guided.obs_noise``: every minibatch's states carry fresh noise of the given std per
    observation entry (zero std: untouched), their labels are the clean actions, and the
    held-out states stay clean."""
    obs = rng.normal(0, 1, (4000, OBS_DIM)).astype(np.float32)
    obs[:, 0] = np.arange(4000)  # the row, to match each draw with its stored pair
    std = np.zeros(OBS_DIM, dtype=np.float32)
    std[5:10] = 0.2
    episodes = np.repeat(np.arange(40), 100)
    pool = ReferencePool(
        obs, obs[:, :12] * 2, np.random.default_rng(0), episodes, val_fraction=0.1, obs_noise=std
    )
    noises = []
    for _ in range(2):  # two minibatches of one pass over the 3,600 training pairs
        drawn, labels = pool.minibatch(1500)
        rows = drawn[:, 0].astype(int)
        np.testing.assert_array_equal(labels, obs[rows, :12] * 2)
        noises.append(drawn - obs[rows])
        assert np.all(noises[-1][:, std == 0] == 0)
        assert np.std(noises[-1][:, 5:10]) == pytest.approx(0.2, rel=0.05)
    assert not np.allclose(noises[0][:, 5:10], noises[1][:, 5:10])  # fresh every minibatch
    np.testing.assert_array_equal(pool.held_out()[0], obs[pool.val_idx])


def test_gradients_are_clipped_as_clip_grad_norm_does_and_a_nan_is_named():
    """``clip_finite_gradients``: the same gradients as ``clip_grad_norm_`` bit for bit (finite,
    and overflowing to an infinite total norm, which zeroes them in both), and a NaN stops the
    step naming the parameter that holds it."""
    from gcpo_cli.rl.finite import NonFinite, clip_finite_gradients

    def net(scale: float) -> torch.nn.Module:
        torch.manual_seed(0)
        m = torch.nn.Sequential(torch.nn.Linear(5, 7), torch.nn.Tanh(), torch.nn.Linear(7, 2))
        for p in m.parameters():
            p.grad = torch.randn_like(p) * scale
        return m

    for scale in (0.1, 10.0, 1e25):  # under and over the max norm; a total norm of inf
        mine, theirs = net(scale), net(scale)
        clip_finite_gradients(mine, 1.0)
        torch.nn.utils.clip_grad_norm_(theirs.parameters(), 1.0)
        for a, b in zip(mine.parameters(), theirs.parameters(), strict=True):
            assert torch.equal(a.grad, b.grad)
    broken = net(1.0)
    broken[2].bias.grad[1] = float("nan")
    with pytest.raises(NonFinite, match=r"the gradient of 2\.bias holds NaN/Inf"):
        clip_finite_gradients(broken, 1.0)
