"""Environments for learning controllers (docs/learning.md): :class:`VecEnv` (many envs stepped at
once, Gymnasium's vector-env conventions, same-step autoreset) and :class:`Env` (one env, Gymnasium's
Env conventions, no autoreset), over the C++ engine ``rovbench._BatchSimulator``: the benchmark ROV
on SIMD lanes, one RK4 step per control period.

Gymnasium itself is not imported (it is not a Debian package): the spaces are the small
:class:`Box` below, with the attributes and methods Gymnasium code reads (shape, low, high, dtype,
sample, contains, seed).

Units are SI: states [m, rad, m/s, rad/s], wrenches [N, N m], commands [V], time [s].
"""

import numpy as _np

from . import _rovbench

__all__ = ["Box", "VecEnv", "Env"]


class Box:
    """A box in R^shape: every entry within [low, high] (either may be infinite). ``sample()``
    draws from a numpy Generator, seeded by ``seed()`` or the constructor: uniform where both bounds
    are finite, normal where neither is, shifted exponential where one is, as Gymnasium's Box."""

    def __init__(self, low, high, shape=None, dtype=_np.float64, seed=None):
        self.dtype = _np.dtype(dtype)
        if shape is None:
            shape = _np.broadcast(_np.asarray(low), _np.asarray(high)).shape
        self.shape = tuple(int(n) for n in shape)
        self.low = _np.broadcast_to(_np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = _np.broadcast_to(_np.asarray(high, dtype=self.dtype), self.shape).copy()
        self.low.setflags(write=False)
        self.high.setflags(write=False)
        self._rng = _np.random.default_rng(seed)

    def seed(self, seed=None):
        """Reseeds the generator behind sample(); returns [seed] as Gymnasium's spaces do."""
        self._rng = _np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self):
        return self._rng

    def is_bounded(self):
        return bool(_np.all(_np.isfinite(self.low)) and _np.all(_np.isfinite(self.high)))

    def sample(self):
        lo_fin, hi_fin = _np.isfinite(self.low), _np.isfinite(self.high)
        out = _np.empty(self.shape, dtype=self.dtype)
        both = lo_fin & hi_fin
        out[both] = self._rng.uniform(self.low[both], self.high[both])
        neither = ~lo_fin & ~hi_fin
        out[neither] = self._rng.normal(size=int(neither.sum()))
        lower = lo_fin & ~hi_fin
        out[lower] = self.low[lower] + self._rng.exponential(size=int(lower.sum()))
        upper = ~lo_fin & hi_fin
        out[upper] = self.high[upper] - self._rng.exponential(size=int(upper.sum()))
        return out

    def contains(self, x):
        if not isinstance(x, _np.ndarray):
            try:
                x = _np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        return bool(
            _np.can_cast(x.dtype, self.dtype)
            and x.shape == self.shape
            and _np.all(x >= self.low)
            and _np.all(x <= self.high)
        )

    def __contains__(self, x):
        return self.contains(x)

    def __eq__(self, other):
        return (
            isinstance(other, Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and _np.array_equal(self.low, other.low)
            and _np.array_equal(self.high, other.high)
        )

    def __repr__(self):
        lo = _np.unique(self.low)
        hi = _np.unique(self.high)
        lo = lo[0] if lo.size == 1 else self.low
        hi = hi[0] if hi.size == 1 else self.high
        return f"Box({lo}, {hi}, {self.shape}, {self.dtype})"


def _engine(num_envs, autoreset, kwargs):
    return _rovbench._BatchSimulator(num_envs=num_envs, autoreset=autoreset, **kwargs)


def _check_options(where, options):
    if options is not None and options != {}:
        raise _rovbench.InputError(f"{where}: options: not supported (got {options!r}); pass None")


class _Common:
    # What VecEnv and Env share: the engine's description.

    @property
    def wrench_scale(self):
        """The wrench an action entry of 1 asks for with action='wrench', per DOF [N, N m] (6): the
        largest pure wrench the pseudo-inverse allocation delivers unclipped along that DOF."""
        return self._sim.wrench_scale

    @property
    def dt(self):
        """The control period [s]: one RK4 step of the plant per step."""
        return self._sim.dt

    @property
    def max_episode_steps(self):
        return self._sim.max_episode_steps

    @property
    def task(self):
        return self._sim.task

    @property
    def instruction_set(self):
        """The SIMD instruction set the envs run on ('avx512f', 'avx2' or 'sse2')."""
        return self._sim.instruction_set()

    @property
    def uncertain_parameters(self):
        return self._sim.uncertain_parameters

    @property
    def unwrapped(self):
        return self

    def close(self):
        """Releases nothing (the engine holds no outside resources); present for Gymnasium code."""
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class VecEnv(_Common):
    """num_envs benchmark-ROV episodes stepped at once, with Gymnasium's vector-env conventions
    (docs/learning.md).

    reset(seed=None, options=None) -> (obs, info); step(actions) -> (obs, reward, terminated,
    truncated, info), arrays with num_envs rows. Autoreset is Gymnasium's "same-step" mode: an env
    whose episode ends in a step starts its next episode in that step, so its row of ``obs`` is the
    new episode's first observation; the ended episode's last observation is in
    ``info["final_observation"]`` (an object array: the observation where ``info["_final_observation"]``
    is True, None elsewhere), and ``info["final_info"]`` holds a dict per ended env with
    ``episode`` ({"r": return, "l": length}), ``termination`` ("tilt", "distance", "plant_failure" or
    "" when truncated) and ``failure`` (the plant's message). ``info`` is {} when no episode ended.

    Arguments (SI units; defaults in docs/learning.md):
      task: "setpoint" (the book's: rest at the origin to x_d = y_d = 2 m), "station-keeping" or
        "waypoints"; vehicle: a Vehicle, a vehicle file path or None (the benchmark ROV);
      uncertainty: None (the nominal vehicle every episode), "default" (+-30 % on every added-mass
        and damping coefficient) or an uncertainty file path; uncertainty_yaml: its text;
      seed: episode k of env i depends only on (seed, i, k), never on num_envs;
      observation: "state" (12), "noisy_state" (12, noise_std per state) or "error" (12, 13 for
        waypoints); action: "wrench" (6, times wrench_scale) or "thrusters" (n, times the limits);
      control_period_s, max_episode_steps, tilt_limit_rad, distance_limit_m;
      current_ned_m_s (3) [m/s], disturbance_N (6, body frame) [N, N m], noise_std (12);
      reward: {position, attitude (3), velocity (6), action, termination_penalty};
      setpoint (6 or {x: .., y: ..}), station_keeping: {pose, initial_offset},
      waypoints (a list of poses), acceptance_radius_m [m].
    Bad arguments raise rovbench.InputError naming the argument.
    """

    metadata = {"autoreset_mode": "same-step", "render_modes": []}
    render_mode = None

    def __init__(self, num_envs=1, task="setpoint", vehicle=None, uncertainty=None, seed=0,
                 observation="state", action="wrench", **kwargs):
        self._sim = _engine(num_envs, True, dict(task=task, vehicle=vehicle, uncertainty=uncertainty, seed=seed,
                                                 observation=observation, action=action, **kwargs))
        self.num_envs = self._sim.num_envs
        d, a = self._sim.observation_dim, self._sim.action_dim
        self.single_observation_space = Box(self._sim.observation_low, self._sim.observation_high, (d,))
        self.single_action_space = Box(self._sim.action_low, self._sim.action_high, (a,), seed=seed)
        self.observation_space = Box(_np.broadcast_to(self._sim.observation_low, (self.num_envs, d)),
                                     _np.broadcast_to(self._sim.observation_high, (self.num_envs, d)))
        self.action_space = Box(_np.broadcast_to(self._sim.action_low, (self.num_envs, a)),
                                _np.broadcast_to(self._sim.action_high, (self.num_envs, a)), seed=seed)
        self.closed = False

    def reset(self, seed=None, options=None):
        """Starts an episode in every env -> (obs (num_envs x obs_dim), {}). With an integer seed every
        env starts episode 0 of that seed (as VecEnv(seed=seed) would); without, its next episode."""
        _check_options("VecEnv.reset", options)
        return self._sim.reset(seed), {}

    def step(self, actions):
        """One control period for every env: actions (num_envs x action_dim), each entry clipped to
        [-1, 1] -> (obs, reward, terminated, truncated, info). The GIL is released while the envs step."""
        obs, reward, terminated, truncated, final = self._sim.step(actions)
        return obs, reward, terminated, truncated, ({} if final is None else self._final_info(final))

    def _final_info(self, final):
        n = self.num_envs
        index = final["index"]
        mask = _np.zeros(n, dtype=bool)
        mask[index] = True
        final_obs = _np.empty(n, dtype=object)
        final_info = _np.empty(n, dtype=object)
        rows = final["observation"]
        for k, e in enumerate(index):
            final_obs[e] = rows[k]
            final_info[e] = {
                "episode": {"r": float(final["episode_return"][k]), "l": int(final["episode_length"][k])},
                "termination": final["termination"][k],
                "failure": final["failure"][k],
            }
        return {"final_observation": final_obs, "_final_observation": mask,
                "final_info": final_info, "_final_info": mask.copy()}

    def states(self):
        """The true states now (num_envs x 12) [m, rad, m/s, rad/s]."""
        return self._sim.states()

    def targets(self):
        """Each env's current target pose (num_envs x 6) [m, rad] (the current waypoint for
        task='waypoints')."""
        return self._sim.targets()

    def waypoint_index(self):
        return self._sim.waypoint_index()

    def episode_index(self):
        return self._sim.episode_index()

    def drawn_values(self):
        """Each env's drawn uncertain parameters (num_envs x P, in uncertain_parameters order)."""
        return self._sim.drawn_values()

    def __repr__(self):
        return (f"VecEnv(num_envs={self.num_envs}, task={self.task!r}, observation={self._sim.observation!r}, "
                f"action={self._sim.action!r})")


class Env(_Common):
    """One benchmark-ROV episode at a time, with Gymnasium's Env conventions (docs/learning.md):
    reset(seed=None, options=None) -> (obs, info); step(action) -> (obs, reward, terminated,
    truncated, info). No autoreset: after terminated or truncated, call reset() (which starts the
    next episode, the same one VecEnv(num_envs=1) would have started). The arguments are VecEnv's
    without num_envs. ``info`` is {} during an episode and, at its last step, {"episode": {"r", "l"},
    "termination", "failure"}."""

    metadata = {"render_modes": []}
    render_mode = None
    spec = None

    def __init__(self, task="setpoint", vehicle=None, uncertainty=None, seed=0, observation="state",
                 action="wrench", **kwargs):
        self._sim = _engine(1, False, dict(task=task, vehicle=vehicle, uncertainty=uncertainty, seed=seed,
                                           observation=observation, action=action, **kwargs))
        d, a = self._sim.observation_dim, self._sim.action_dim
        self.observation_space = Box(self._sim.observation_low, self._sim.observation_high, (d,))
        self.action_space = Box(self._sim.action_low, self._sim.action_high, (a,), seed=seed)
        self.closed = False

    def reset(self, seed=None, options=None):
        _check_options("Env.reset", options)
        return self._sim.reset(seed)[0], {}

    def step(self, action):
        a = _np.asarray(action, dtype=_np.float64)
        if a.shape != self.action_space.shape:
            raise _rovbench.InputError(f"Env.step: action: expected shape {self.action_space.shape}, got {a.shape}")
        obs, reward, terminated, truncated, final = self._sim.step(a.reshape(1, -1))
        info = {}
        if final is not None:
            info = {"episode": {"r": float(final["episode_return"][0]), "l": int(final["episode_length"][0])},
                    "termination": final["termination"][0], "failure": final["failure"][0]}
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def state(self):
        """The true state now (12) [m, rad, m/s, rad/s]."""
        return self._sim.states()[0]

    def target(self):
        """The current target pose (6) [m, rad]."""
        return self._sim.targets()[0]

    def __repr__(self):
        return f"Env(task={self.task!r}, observation={self._sim.observation!r}, action={self._sim.action!r})"
