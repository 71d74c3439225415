"""N robots stepped in one native call: ``BalancingRobotVectorEnv``."""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt
from gymnasium.error import InvalidAction
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _native
from ._env import COMMAND_LIMIT, BalancingRobotEnv, parameter_texts

Observations = npt.NDArray[np.float64]


class BalancingRobotVectorEnv(VectorEnv[Observations, npt.NDArray[Any], npt.NDArray[Any]]):
    """``num_envs`` robots, each as :class:`BalancingRobotEnv` with the same keywords,
    stepped together in one native call spread over ``threads`` threads (default: every
    core). Next-step autoreset, as Gymnasium's own vector envs: the step after a robot's
    episode ended resets it (its action is ignored, reward 0). Robot i is seeded with
    ``seed + i`` and draws its episodes from its own generator, so the robots are exactly
    ``SyncVectorEnv`` of N single envs (tested)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int, *, threads: Optional[int] = None, **keywords: Any) -> None:
        if num_envs < 1:
            raise ValueError("num_envs must be at least 1, not %d" % num_envs)
        if keywords.get("render_mode") is not None:
            raise ValueError("the vector env does not render (render a BalancingRobotEnv)")
        self._single = BalancingRobotEnv(**keywords)
        self.num_envs = num_envs
        self.single_observation_space = self._single.observation_space
        self.single_action_space = self._single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._discrete = keywords.get("action", "discrete") == "discrete"
        threads = threads or os.cpu_count() or 1
        self._native = _native.NativeVector(*self._single.native_arguments(), num_envs, threads)
        self._single.close()
        self._rngs: List[Optional[np.random.Generator]] = [None] * num_envs
        self._pending = np.zeros(num_envs, dtype=np.bool_)

    def reset(self, *, seed: Union[None, int, Sequence[Optional[int]]] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[Observations, Dict[str, Any]]:
        super().reset(seed=seed if isinstance(seed, int) else None)
        if seed is None or isinstance(seed, int):
            seeds: Sequence[Optional[int]] = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            seeds = seed
        rows = []
        for index, robot_seed in enumerate(seeds):
            if robot_seed is not None or self._rngs[index] is None:
                self._rngs[index], _ = seeding.np_random(robot_seed)
            rows.append(self._reset_robot(index, options))
        self._pending[:] = False
        return np.stack(rows), {}

    def _reset_robot(self, index: int, options: Optional[Dict[str, Any]]) -> Observations:
        rng = self._rngs[index]
        assert rng is not None
        values = self._single.draw_parameters(rng, options)
        return np.frombuffer(self._native.reset(index, parameter_texts(values)), dtype=np.float64)

    def step(self, actions: npt.NDArray[Any]) -> Tuple[Observations, npt.NDArray[np.float64], npt.NDArray[np.bool_],
                                                       npt.NDArray[np.bool_], Dict[str, Any]]:
        commands = self.commands(actions)
        for index in np.flatnonzero(self._pending):
            self._reset_robot(int(index), None)
        data, rewards, terminated, truncated = self._native.step(commands.tobytes(), self._pending.tobytes())
        observations = np.frombuffer(data, dtype=np.float64).reshape(self.num_envs, -1)
        terminated_array = np.frombuffer(terminated, dtype=np.bool_)
        truncated_array = np.frombuffer(truncated, dtype=np.bool_)
        self._pending = terminated_array | truncated_array
        return observations, np.frombuffer(rewards, dtype=np.float64), terminated_array, truncated_array, {}

    def commands(self, actions: Any) -> npt.NDArray[np.float64]:
        """Every robot's motor command; actions outside the batched space, or NaN, are
        refused with :class:`gymnasium.error.InvalidAction`."""
        values = np.asarray(actions)
        if self._discrete:
            shape_ok = values.shape == (self.num_envs,) and np.issubdtype(values.dtype, np.integer)
            if shape_ok and values.min() >= 0 and values.max() <= 2 * COMMAND_LIMIT:
                return values.astype(np.float64) - COMMAND_LIMIT
        elif values.shape == (self.num_envs, 1) and np.issubdtype(values.dtype, np.number):
            flat = values.astype(np.float64).reshape(self.num_envs)
            if np.isnan(flat).any():
                raise InvalidAction("actions: NaN is not a motor command (robots %s)" % np.flatnonzero(np.isnan(flat)))
            if np.abs(flat).max() <= COMMAND_LIMIT:
                return flat
        if np.issubdtype(values.dtype, np.floating) and np.isnan(values).any():
            raise InvalidAction("actions: NaN is not a motor command")
        raise InvalidAction("actions of shape %s (%s) are not in %s" % (values.shape, values.dtype, self.action_space))

    def close_extras(self, **kwargs: Any) -> None:
        del self._native
