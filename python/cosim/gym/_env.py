"""The single-robot environment, ``BalancingRobot-v0``."""

from __future__ import annotations

import json
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.error import InvalidAction, ResetNeeded

from .. import _native
from .._data import fmu_path, system_path
from .._result import Result
from .._settings import param_text, settings, source
from ._render import frame

# What the real controller reads (systems/robot.json connects exactly these).
SENSORS = ("plant.ir_front_left", "plant.ir_front_right", "plant.ir_back_left", "plant.ir_back_right",
           "plant.encoder_left", "plant.encoder_right", "plant.gyro", "plant.accelerometer_x",
           "plant.accelerometer_z")
# The true state, observed with ``true_state=True``.
STATE = ("plant.p", "plant.p_dot", "plant.theta", "plant.theta_dot")
# Every column an episode records: the observation first, then what the reward, the
# termination, the frames and the view read.
COLUMNS = SENSORS + STATE + ("plant.fallen", "plant.motor_command")
# Sensors read through the ADC: 0 … 2**adc_bits - 1.
ADC_SENSORS = SENSORS[:4] + SENSORS[6:]
# The parameter sets of systems/params/ by name (plant and controller parts).
PRESETS = {"tutorial": "params/tutorial", "vex-like": "params/vex-like", "line-tracker": "params/line-tracker"}
# The motor command's range, and the discrete actions' offset (action a is command a - 127).
COMMAND_LIMIT = 127
# Noise seeds are drawn from the env's generator in the range of an FMI Integer.
SEED_LIMIT = 2**31 - 1

Ranges = Mapping[str, Tuple[float, float]]
Observation = npt.NDArray[np.float64]


def preset_parameters(preset: Optional[str], instance: str) -> Dict[str, Any]:
    """The ``instance.name`` values of a preset (None: none) for one instance."""
    if preset is None:
        return {}
    if preset not in PRESETS:
        raise ValueError("no preset %r (presets: %s)" % (preset, ", ".join(PRESETS)))
    with open(system_path(PRESETS[preset]), encoding="utf-8") as file:
        values = json.load(file)["parameters"].get(instance, {})
    return {"%s.%s" % (instance, name): value for name, value in values.items()}


def plant_system(step_size: float, time_limit: float) -> Dict[str, Any]:
    """The plant alone for one episode: its stop time is the time limit."""
    return {"fmus": [{"path": fmu_path("BalancingRobot"), "name": "plant"}], "start_time": 0.0,
            "stop_time": float(time_limit), "step_size": float(step_size), "record": list(COLUMNS)}


def check_ranges(limits: Any, ranges: Ranges) -> Dict[str, Tuple[float, float]]:
    """The randomisation ranges, each inside its parameter's declared min and max."""
    checked = {}
    for name, (low, high) in ranges.items():
        low, high = float(low), float(high)
        least, most = limits(name)
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ValueError("randomize %s: (%r, %r) is not a range of finite numbers" % (name, low, high))
        if (least is not None and low < least) or (most is not None and high > most):
            raise ValueError("randomize %s: (%r, %r) is outside the parameter's range [%s, %s]"
                             % (name, low, high, "-inf" if least is None else repr(least),
                                "inf" if most is None else repr(most)))
        checked[name] = (low, high)
    return checked


def episode_parameters(rng: np.random.Generator, initial_tilt: float, ranges: Ranges,
                       explicit: Mapping[str, Any]) -> Dict[str, Any]:
    """One episode's parameters, drawn in this order: the noise seed, the initial tilt,
    each randomised parameter; then the explicit ones over them."""
    values: Dict[str, Any] = {"plant.noise_seed": int(rng.integers(0, SEED_LIMIT))}
    if initial_tilt:
        values["plant.theta0"] = float(rng.uniform(-initial_tilt, initial_tilt))
    for name, (low, high) in ranges.items():
        values[name] = float(rng.uniform(low, high))
    values.update(explicit)
    return values


class BalancingRobotEnv(gymnasium.Env[Observation, Union[int, npt.NDArray[np.float64]]]):
    """The balancing robot, ``BalancingRobot-v0``: the plant FMU stepped by the master, one
    env step per controller sample (``step_size``, 1 ms), the agent as the controller.

    - action: ``"discrete"`` (default): ``Discrete(255)``, action a is the motor command
      a - 127; ``"continuous"``: ``Box(-127, 127, (1,), float64)``, the command itself.
    - observation: the nine sensor counts of :data:`SENSORS` (float64), and with
      ``true_state=True`` also p, p', θ, θ' (:data:`STATE`).
    - reward: 1 - 0.5·min(1, (θ/0.2)²) - 0.3·min(1, ((p - reference)/0.5)²)
      - 0.2·(command/127)², in [0, 1].
    - terminated when the plant says ``fallen``; truncated at ``time_limit`` seconds.
    - ``reset(seed=…)`` seeds the env's generator, which draws each episode's noise seed,
      initial tilt (uniform in ±``initial_tilt``) and randomised parameters (``randomize``:
      ranges by ``plant.name``, within each parameter's min and max); ``options`` may
      give ``"params"`` (explicit values) and ``"randomize"`` (ranges) for one episode.
      ``info["params"]`` says what the episode used: ``cosim.run(params=…)`` repeats it.
    - ``preset``: a parameter set of systems/params/ (``"tutorial"``, ``"vex-like"``),
      ``params`` fixed parameters over it.
    - render: ``"rgb_array"`` (frames of the robot), ``"human"`` (the episode's animated
      view written to ``view_path`` when it ends; :meth:`episode` gives its rows).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}

    def __init__(self, render_mode: Optional[str] = None, *, action: str = "discrete",
                 true_state: bool = False, step_size: float = 0.001, time_limit: float = 10.0,
                 initial_tilt: float = 0.05, reference: float = 0.0, preset: Optional[str] = None,
                 params: Optional[Mapping[str, Any]] = None, randomize: Optional[Ranges] = None,
                 view_path: Optional[str] = "episode.html") -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError("render_mode %r: use one of %s or None" % (render_mode, self.metadata["render_modes"]))
        if action not in ("discrete", "continuous"):
            raise ValueError("action %r: use 'discrete' or 'continuous'" % action)
        self.render_mode = render_mode
        self.step_size, self.time_limit, self.reference = float(step_size), float(time_limit), float(reference)
        self.initial_tilt, self.view_path, self.preset = float(initial_tilt), view_path, preset
        self.params = {**preset_parameters(preset, "plant"), **(params or {})}
        self._observed = len(SENSORS) + (len(STATE) if true_state else 0)
        self._native = _native.NativeEnv(*self.native_arguments())
        self.randomize = check_ranges(self._native.limits, randomize or {})
        self._native.reset([], False)
        self.observation_space = spaces.Box(*self._bounds(), dtype=np.float64)
        self.action_space: spaces.Space[Any]
        if action == "discrete":
            self.action_space = spaces.Discrete(2 * COMMAND_LIMIT + 1)
        else:
            self.action_space = spaces.Box(-COMMAND_LIMIT, COMMAND_LIMIT, (1,), dtype=np.float64)
        self._discrete = action == "discrete"
        self._running = False
        self._episode_params: Dict[str, Any] = {}
        self._geometry = (self._native.get("plant.l"), self._native.get("plant.wheel_radius"))

    def native_arguments(self) -> Tuple[Any, Dict[str, Any], int, float]:
        """The plant's system, settings, observed columns and reference, as the native
        envs take them."""
        system = plant_system(self.step_size, self.time_limit)
        return source(system), settings({"params": self.params}), self._observed, self.reference

    def _bounds(self) -> Tuple[Observation, Observation]:
        """The observation's bounds: declared min and max where the table has them, the ADC's
        range for its counts, an FMI Integer's for the encoders, else unbounded."""
        adc = 2.0 ** self._native.get("plant.adc_bits") - 1
        low, high = [], []
        for name in COLUMNS[:self._observed]:
            least, most = self._native.limits(name)
            if name in ADC_SENSORS:
                default = (0.0, adc)
            elif name in SENSORS:
                default = (-2.0**31, 2.0**31 - 1)
            else:
                default = (-math.inf, math.inf)
            low.append(default[0] if least is None else least)
            high.append(default[1] if most is None else most)
        return np.array(low), np.array(high)

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[Observation, Dict[str, Any]]:
        super().reset(seed=seed)
        self._episode_params = self.draw_parameters(self.np_random, options)
        data = self._native.reset(parameter_texts(self._episode_params), self.render_mode == "human")
        self._running = True
        if self.render_mode == "rgb_array":
            self._geometry = (self._native.get("plant.l"), self._native.get("plant.wheel_radius"))
        return np.frombuffer(data, dtype=np.float64), {"params": dict(self._episode_params)}

    def draw_parameters(self, rng: np.random.Generator, options: Optional[Mapping[str, Any]]) -> Dict[str, Any]:
        """One episode's parameters from ``rng`` (see :func:`episode_parameters`)."""
        options = options or {}
        ranges = self.randomize
        if "randomize" in options:
            ranges = {**ranges, **check_ranges(self._native.limits, options["randomize"])}
        return episode_parameters(rng, self.initial_tilt, ranges, options.get("params", {}))

    def step(self, action: Union[int, npt.NDArray[np.float64]]) -> Tuple[Observation, float, bool, bool, Dict[str, Any]]:
        if not self._running:
            raise ResetNeeded("step: the episode is over (or has not begun): call reset() first")
        data, reward, terminated, truncated = self._native.step(self.command(action))
        if terminated or truncated:
            self._running = False
            if self.render_mode == "human":
                self.render()
        return np.frombuffer(data, dtype=np.float64), reward, terminated, truncated, {}

    def command(self, action: Any) -> float:
        """The motor command of an action; an action outside the space, or NaN, is refused
        with :class:`gymnasium.error.InvalidAction`."""
        if self._discrete:
            if action.__class__ is int and 0 <= action <= 2 * COMMAND_LIMIT:
                return float(action - COMMAND_LIMIT)
            if self.action_space.contains(action):
                return float(int(action) - COMMAND_LIMIT)
        elif isinstance(action, np.ndarray) and action.shape == (1,) and -COMMAND_LIMIT <= action[0] <= COMMAND_LIMIT:
            return float(action[0])
        elif isinstance(action, Sequence) and len(action) == 1:
            return self.command(np.asarray(action, dtype=np.float64))
        if np.any(np.isnan(np.asarray(action, dtype=np.float64))):
            raise InvalidAction("action %r: NaN is not a motor command" % (action,))
        raise InvalidAction("action %r (%s) is not in %s" % (action, type(action).__name__, self.action_space))

    def render(self) -> Optional[npt.NDArray[np.uint8]]:
        """``rgb_array``: a frame of the robot now; ``human``: writes the episode's view so
        far to ``view_path`` (if set)."""
        if self.render_mode == "rgb_array":
            row = np.frombuffer(self._native.row(), dtype=np.float64)
            p, theta = row[COLUMNS.index("plant.p")], row[COLUMNS.index("plant.theta")]
            return frame(p, theta, *self._geometry, self.reference)
        if self.render_mode == "human" and self.view_path is not None:
            self.episode().view(self.view_path)
        return None

    def episode(self) -> Result:
        """The episode's rows (``render_mode="human"``), for ``.view()`` or a notebook."""
        run = self._native.episode()
        if run is None:
            raise _native.Error("episode(): the rows are kept with render_mode='human', after reset()")
        return Result(run)

    def close(self) -> None:
        self._running = False
        self._native.close()


def parameter_texts(values: Mapping[str, Any]) -> List[str]:
    return [param_text(name, value) for name, value in values.items()]
