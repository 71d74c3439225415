"""cosim.gym: the Gymnasium environment against Gymnasium's checker, the PD policy
against `cosim run` bit for bit, seeding, randomisation, the vector env against N single
envs, rendering and the refusals."""

import gymnasium
import numpy as np
import pytest
from gymnasium.error import InvalidAction, ResetNeeded
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import SyncVectorEnv

import cosim
import cosim.gym as cg


def episode(env, policy, seed, options=None):
    """The observations, rewards and flags of one episode of ``policy``."""
    observation, info = env.reset(seed=seed, options=options)
    if hasattr(policy, "reset"):
        policy.reset()
    observations, rewards = [observation], []
    while True:
        observation, reward, terminated, truncated, _ = env.step(policy(observation))
        observations.append(observation)
        rewards.append(reward)
        if terminated or truncated:
            return np.array(observations), np.array(rewards), terminated, info


@pytest.mark.parametrize("action", ["discrete", "continuous"])
@pytest.mark.parametrize("true_state", [False, True])
def test_gymnasium_checks_every_variant(action, true_state, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = gymnasium.make("BalancingRobot-v0", action=action, true_state=true_state, render_mode="rgb_array")
    check_env(env.unwrapped)
    assert env.observation_space.shape == (13 if true_state else 9,)
    assert env.unwrapped.observation_space.high[0] == 4095.0  # the 12-bit ADC of the Cortex


def test_the_pd_policy_balances_as_cosim_run_bit_for_bit():
    env = cg.BalancingRobotEnv(action="continuous", true_state=True, time_limit=3.0)
    observations, _, fallen, info = episode(env, cg.PDPolicy(env), seed=11)
    assert not fallen and len(observations) == 3001
    result = cosim.run(params=info["params"], stop_time=3.0)
    for column, name in enumerate(cg.SENSORS + cg.STATE):
        assert np.array_equal(observations[:, column], result[name]), name
    assert np.abs(result["plant.theta"]).max() < 0.1


def test_the_vex_like_preset_goes_to_plant_and_controller():
    env = cg.BalancingRobotEnv(action="continuous", true_state=True, time_limit=1.0, preset="vex-like")
    observations, _, _, info = episode(env, cg.PDPolicy(env), seed=2)
    vex = cosim.system_path("params/vex-like")
    result = cosim.run(params=info["params"], param_files=[vex], stop_time=1.0)
    assert np.array_equal(observations[:, cg.COLUMNS.index("plant.theta")], result["plant.theta"])


def test_a_seed_fixes_the_episode_and_another_changes_it():
    env = cg.BalancingRobotEnv(action="continuous", time_limit=0.3)
    push = lambda observation: np.array([40.0])  # noqa: E731
    first, second, other = (episode(env, push, seed)[0] for seed in (5, 5, 6))
    assert np.array_equal(first, second)
    assert not np.array_equal(first, other)
    assert env.reset(seed=5)[1] == env.reset(seed=5)[1]
    assert env.reset(seed=5)[1]["params"]["plant.noise_seed"] != env.reset(seed=6)[1]["params"]["plant.noise_seed"]


def test_randomisation_draws_within_the_ranges_and_reaches_the_plant():
    ranges = {"plant.m": (0.15, 0.25), "plant.backlash": (0.0, 0.1), "plant.ir_latency": (0.0, 0.05),
              "plant.battery_voltage": (6.5, 8.0)}
    env = cg.BalancingRobotEnv(true_state=True, randomize=ranges, time_limit=0.2)
    drawn = [env.reset(seed=seed)[1]["params"] for seed in range(20)]
    for name, (low, high) in ranges.items():
        values = [d[name] for d in drawn]
        assert all(low <= v <= high for v in values) and len(set(values)) == 20, name
    env.reset(seed=1)
    assert env.unwrapped._native.get("plant.m") == drawn[1]["plant.m"]
    _, info = env.reset(seed=1, options={"randomize": {"plant.m": (1.0, 1.0)}, "params": {"plant.M": 0.3}})
    assert (info["params"]["plant.m"], env._native.get("plant.m"), env._native.get("plant.M")) == (1.0, 1.0, 0.3)


def test_ranges_outside_a_parameter_are_refused_with_its_name():
    with pytest.raises(ValueError, match=r"randomize plant.backlash: \(0.0, 2.0\) is outside .* \[0.0, 1.0\]"):
        cg.BalancingRobotEnv(randomize={"plant.backlash": (0.0, 2.0)})
    with pytest.raises(ValueError, match="randomize plant.m: .* outside"):
        cg.BalancingRobotEnv(randomize={"plant.m": (-1.0, 0.2)})
    with pytest.raises(ValueError, match="randomize plant.m: .*not a range"):
        cg.BalancingRobotEnv(randomize={"plant.m": (0.3, 0.2)})
    with pytest.raises(cosim.Error, match="plant.mass"):
        cg.BalancingRobotEnv(randomize={"plant.mass": (0.1, 0.2)})
    env = cg.BalancingRobotEnv()
    with pytest.raises(ValueError, match="randomize plant.ir_latency"):
        env.reset(options={"randomize": {"plant.ir_latency": (0.0, 1.0)}})


def test_bad_actions_and_steps_out_of_order_are_refused():
    env = cg.BalancingRobotEnv(time_limit=0.01)
    with pytest.raises(ResetNeeded):
        env.step(127)
    env.reset(seed=0)
    for action in (255, -1, 3.0, "1", np.array([1, 2]), float("nan")):
        with pytest.raises(InvalidAction):
            env.step(action)
    for _ in range(10):
        env.step(np.int64(127))
    with pytest.raises(ResetNeeded):
        env.step(127)
    box = cg.BalancingRobotEnv(action="continuous")
    box.reset(seed=0)
    for action in (np.array([127.5]), np.array([1.0, 2.0]), 3.0):
        with pytest.raises(InvalidAction):
            box.step(action)
    with pytest.raises(InvalidAction, match="NaN"):
        box.step(np.array([np.nan]))
    box.step([12.5])


def test_the_vector_env_is_n_single_envs():
    keywords = dict(time_limit=0.4, randomize={"plant.m": (0.1, 0.3)})
    vector = cg.BalancingRobotVectorEnv(5, **keywords)
    singles = SyncVectorEnv([lambda: cg.BalancingRobotEnv(**keywords) for _ in range(5)])
    rng = np.random.default_rng(0)
    assert np.array_equal(vector.reset(seed=9)[0], singles.reset(seed=9)[0])
    ends = 0
    for _ in range(1000):  # two and a half episodes, the autoresets in between
        actions = rng.integers(0, 255, size=5)
        ours, theirs = vector.step(actions), singles.step(actions)
        for mine, sync in zip(ours[:4], theirs[:4]):
            assert np.array_equal(mine, sync)
        ends += int(ours[3].sum())
    assert ends == 10
    with pytest.raises(InvalidAction):
        vector.step(np.full(5, 300))
    with pytest.raises(InvalidAction, match="NaN"):
        cg.BalancingRobotVectorEnv(2, action="continuous").step(np.full((2, 1), np.nan))


def test_frames_show_the_robot_and_human_mode_writes_the_view(tmp_path):
    env = cg.BalancingRobotEnv(render_mode="rgb_array", action="continuous")
    env.reset(seed=0, options={"params": {"plant.theta0": 0.0}})
    upright = env.render()
    assert upright.shape == (320, 480, 3) and upright.dtype == np.uint8
    env.reset(seed=0, options={"params": {"plant.theta0": 0.5}})
    leaning = env.render()
    assert (upright != leaning).any(axis=2).sum() > 500
    path = tmp_path / "episode.html"
    human = cg.BalancingRobotEnv(render_mode="human", view_path=str(path), time_limit=0.5)
    human.reset(seed=0)
    while not any(human.step(127)[2:4]):
        pass
    assert path.is_file() and "plant.theta" in path.read_text()
    assert human.episode().rows == 501


def test_a_linear_policy_learned_with_numpy_balances():
    policy = cg.train_linear_policy(seed=0)
    env = cg.BalancingRobotEnv(action="continuous", true_state=True)
    for seed in (123, 2024):
        observations, _, fallen, _ = episode(env, policy, seed=seed)
        assert len(observations) == 10_001, "a whole episode of the default 10 s"
        assert not fallen and np.abs(observations[:, cg.COLUMNS.index("plant.theta")]).max() < 0.3
    with pytest.raises(ValueError, match="weights: 18 values are needed"):
        cg.LinearPolicy(np.zeros(9), 0.0, policy.center, policy.scale)
