"""``cosim.gym``: the balancing robot as a Gymnasium environment (docs/gym.md).

The plant FMU stepped through the Rust master, one env step per controller sample; the
agent replaces the controller FMU and sees what the real controller sees: four IR counts,
two encoder counts, the gyro and the accelerometer (optionally the true state too).

>>> import gymnasium, cosim.gym
>>> env = gymnasium.make("BalancingRobot-v0")                  # doctest: +SKIP
>>> envs = cosim.gym.BalancingRobotVectorEnv(64)               # doctest: +SKIP

- :class:`BalancingRobotEnv`: one robot (``BalancingRobot-v0``);
- :class:`BalancingRobotVectorEnv`: N robots stepped in one native call, on every core;
- :class:`PDPolicy`: the paper's PD controller (the PDController FMU itself) as a policy;
- :class:`LinearPolicy` and :func:`train_linear_policy`: a policy learned by cross-entropy
  search with numpy alone.
"""

import gymnasium

from ._env import COLUMNS, PRESETS, SENSORS, STATE, BalancingRobotEnv
from ._policies import LinearPolicy, PDPolicy, train_linear_policy
from ._vector import BalancingRobotVectorEnv

__all__ = [
    "COLUMNS",
    "PRESETS",
    "SENSORS",
    "STATE",
    "BalancingRobotEnv",
    "BalancingRobotVectorEnv",
    "LinearPolicy",
    "PDPolicy",
    "train_linear_policy",
]

if "BalancingRobot-v0" not in gymnasium.registry:
    gymnasium.register(
        id="BalancingRobot-v0",
        entry_point="cosim.gym:BalancingRobotEnv",
        vector_entry_point="cosim.gym:BalancingRobotVectorEnv",
    )
