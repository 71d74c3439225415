"""Baseline policies over the env's observations: the paper's PD controller (the
PDController FMU itself) and a linear policy learned by cross-entropy search."""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional

import gymnasium
import numpy as np
import numpy.typing as npt

from .._data import fmu_path
from .._system import System
from ._env import COMMAND_LIMIT, SENSORS, BalancingRobotEnv, preset_parameters
from ._vector import BalancingRobotVectorEnv

# The controller's inputs, in the order of the observation's sensors.
CONTROLLER_INPUTS = tuple("controller." + name.split(".", 1)[1] for name in SENSORS)


def _action(command: float, discrete: bool) -> Any:
    """The env action of a motor command."""
    if discrete:
        return int(round(command)) + COMMAND_LIMIT
    return np.array([command], dtype=np.float64)


class PDPolicy:
    """The paper's PD controller as a policy: the PDController FMU, stepped through the
    master in a system of its own, reads the observation's sensors as its inputs and
    gives its ``motor_command``. Called once per env step in Gauss-Seidel order (the
    plant steps, then the controller sees its outputs), it makes the trajectory of
    ``cosim run`` with the same parameters bit for bit (continuous actions; discrete ones
    round the command). Call :meth:`reset` after each ``env.reset``."""

    def __init__(self, env: gymnasium.Env[Any, Any], *, params: Optional[Mapping[str, Any]] = None) -> None:
        robot = env.unwrapped
        if not isinstance(robot, BalancingRobotEnv):
            raise TypeError("PDPolicy needs a BalancingRobotEnv, not %s" % type(robot).__name__)
        self._discrete = isinstance(robot.action_space, gymnasium.spaces.Discrete)
        self.params: Dict[str, Any] = {**preset_parameters(robot.preset, "controller"),
                                       "controller.sample_period": robot.step_size, **(params or {})}
        self._system = {"fmus": [{"path": fmu_path("PDController"), "name": "controller"}],
                        "stop_time": robot.time_limit, "step_size": robot.step_size}
        self._controller: Optional[System] = None
        self._started = False

    def reset(self) -> None:
        """A new episode: a new controller instance."""
        if self._controller is not None:
            self._controller.terminate()
        self._controller = System(self._system, params=self.params)
        self._started = False

    def __call__(self, observation: npt.NDArray[np.float64]) -> Any:
        """The action for an observation: the controller initialized with the first one,
        stepped once for each later one."""
        if self._controller is None:
            self.reset()
        controller = self._controller
        assert controller is not None
        for name, value in zip(CONTROLLER_INPUTS, observation):
            controller.set(name, float(value))
        if self._started:
            controller.step()
        else:
            controller.initialize()
            self._started = True
        return _action(controller.get("controller.motor_command"), self._discrete)


class LinearPolicy:
    """command = clip(weights · features + bias, ±127), the features the nine sensor counts
    of the observation, centred and scaled, and their change since the previous step
    (the speeds no count shows: a law on the counts alone has no damping of the cart's
    drift). ``weights`` has 18 entries, the counts' then the changes'. Call
    :meth:`reset` at the start of each episode; its first step sees no change."""

    def __init__(self, weights: npt.NDArray[np.float64], bias: float, center: npt.NDArray[np.float64],
                 scale: npt.NDArray[np.float64], discrete: bool = False) -> None:
        self.weights, self.bias = np.asarray(weights, dtype=np.float64), float(bias)
        if self.weights.shape != (2 * len(SENSORS),):
            raise ValueError("weights: %d values are needed (the counts' then their changes'), not %s"
                             % (2 * len(SENSORS), self.weights.shape))
        self.center, self.scale, self.discrete = center, scale, discrete
        self._previous: Optional[npt.NDArray[np.float64]] = None

    def reset(self) -> None:
        """Forgets the previous step's counts: a new episode starts."""
        self._previous = None

    def __call__(self, observation: npt.NDArray[np.float64]) -> Any:
        sensors = np.asarray(observation[:len(SENSORS)], dtype=np.float64)
        features = _features(sensors, sensors if self._previous is None else self._previous, self.center, self.scale)
        self._previous = sensors.copy()
        command = float(np.clip(self.weights @ features + self.bias, -COMMAND_LIMIT, COMMAND_LIMIT))
        return _action(command, self.discrete)


def _features(sensors: npt.NDArray[np.float64], previous: npt.NDArray[np.float64], center: npt.NDArray[np.float64],
              scale: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The linear policy's features of one robot (1-D) or of many (one row each)."""
    return np.concatenate([(sensors - center) / scale, sensors - previous], axis=-1)


def _returns(envs: BalancingRobotVectorEnv, candidates: npt.NDArray[np.float64], center: npt.NDArray[np.float64],
             scale: npt.NDArray[np.float64], seed: int) -> npt.NDArray[np.float64]:
    """Each candidate's return over one episode of its own robot."""
    observations, _ = envs.reset(seed=seed)
    previous = observations[:, :len(SENSORS)].copy()
    weights, bias = candidates[:, :-1], candidates[:, -1]
    total = np.zeros(len(candidates))
    alive = np.ones(len(candidates), dtype=np.bool_)
    while alive.any():
        sensors = observations[:, :len(SENSORS)]
        features = _features(sensors, previous, center, scale)
        previous = sensors.copy()
        commands = np.clip(np.einsum("ij,ij->i", weights, features) + bias, -COMMAND_LIMIT, COMMAND_LIMIT)
        observations, rewards, terminated, truncated, _ = envs.step(commands[:, None])
        total += np.where(alive, rewards, 0.0)
        alive &= ~(terminated | truncated)
    return total


def train_linear_policy(*, iterations: int = 25, population: int = 48, elite: int = 8, episode_time: float = 10.0,
                        seed: int = 0, threads: Optional[int] = None, **keywords: Any) -> LinearPolicy:
    """A :class:`LinearPolicy` found by the cross-entropy method with numpy alone: each
    iteration draws ``population`` weight vectors from a Gaussian, runs one episode of
    ``episode_time`` seconds for each on a vector env (one robot each, every core), and
    refits the Gaussian to the ``elite`` best. ``keywords`` go to the envs."""
    rng = np.random.default_rng(seed)
    envs = BalancingRobotVectorEnv(population, threads=threads, action="continuous", time_limit=episode_time,
                                   **keywords)
    upright, _ = envs.reset(seed=seed, options={"params": {"plant.theta0": 0.0}})
    center = np.median(upright[:, :len(SENSORS)], axis=0)
    scale = np.maximum(upright[:, :len(SENSORS)].std(axis=0), 1.0)
    mean, std = np.zeros(2 * len(SENSORS) + 1), np.full(2 * len(SENSORS) + 1, 5.0)
    for iteration in range(iterations):
        candidates = mean + std * rng.standard_normal((population, len(mean)))
        best = candidates[np.argsort(_returns(envs, candidates, center, scale, seed + 1 + iteration))[-elite:]]
        mean, std = best.mean(axis=0), best.std(axis=0) + 0.5
    envs.close()
    return LinearPolicy(mean[:-1], mean[-1], center, scale)
