"""rovbench.VecEnv and rovbench.Env (docs/learning.md): spaces, shapes, determinism, same-step
autoreset, agreement of Env with VecEnv(1), errors, the GIL, and the examples' short runs."""

import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import rovbench as rb


def actions(n, dim, k, amplitude=0.6):
    """Smooth, different per env and per step; some entries past +-1 (the env clips them)."""
    e = np.arange(n)[:, None]
    j = np.arange(dim)[None, :]
    return amplitude * np.sin(0.003 * k * (j + 1) + 0.7 * e + j) + 0.6 * (j == e % dim)


def run(env, steps, start=0):
    out = []
    for k in range(start, start + steps):
        out.append(env.step(actions(env.num_envs, env.single_action_space.shape[0], k)))
    return out


# ---- Spaces and shapes ----------------------------------------------------------------------------


def test_spaces_have_the_documented_shapes_bounds_and_dtype():
    env = rb.VecEnv(8)
    assert env.num_envs == 8
    assert env.single_observation_space.shape == (12,)
    assert env.single_action_space.shape == (6,)
    assert env.observation_space.shape == (8, 12)
    assert env.action_space.shape == (8, 6)
    for space in (env.single_observation_space, env.single_action_space, env.observation_space, env.action_space):
        assert space.dtype == np.float64
    assert np.all(env.single_observation_space.low == -np.inf) and np.all(env.single_observation_space.high == np.inf)
    assert np.all(env.single_action_space.low == -1.0) and np.all(env.single_action_space.high == 1.0)
    assert rb.VecEnv(2, task="waypoints", observation="error").single_observation_space.shape == (13,)
    assert rb.VecEnv(2, task="setpoint", observation="error").single_observation_space.shape == (12,)
    assert rb.VecEnv(2, action="thrusters").single_action_space.shape == (6,)
    # The wrench an action of 1 asks for: positive per DOF, what the pseudo-inverse delivers.
    assert env.wrench_scale.shape == (6,) and np.all(env.wrench_scale > 1.0)
    assert env.dt == 0.01 and env.max_episode_steps == 6000
    assert env.instruction_set in ("avx512f", "avx2", "sse2")


def test_box_samples_within_bounds_reproducibly_and_checks_membership():
    box = rb.Box(-1.0, 1.0, (4, 3), seed=3)
    a = box.sample()
    assert a.shape == (4, 3) and a.dtype == np.float64 and box.contains(a) and a in box
    box.seed(3)
    np.testing.assert_array_equal(box.sample(), a)
    assert not np.array_equal(box.sample(), a)
    assert not box.contains(np.full((4, 3), 1.5))
    assert not box.contains(np.zeros((3, 4)))
    assert box.contains(np.zeros((4, 3)).tolist())
    unbounded = rb.Box(-np.inf, np.inf, (1000,), seed=1)
    s = unbounded.sample()
    assert np.all(np.isfinite(s)) and 0.8 < s.std() < 1.2  # normal where unbounded, as Gymnasium's
    half = rb.Box(np.zeros(500), np.inf, seed=2).sample()
    assert np.all(half >= 0.0)
    assert rb.Box(-1, 1, (2,)) == rb.Box(-1.0, 1.0, (2,)) and rb.Box(-1, 1, (2,)) != rb.Box(-1, 2, (2,))


def test_reset_and_step_return_gymnasium_shapes():
    env = rb.VecEnv(5)
    obs, info = env.reset(seed=0)
    assert obs.shape == (5, 12) and obs.dtype == np.float64 and info == {}
    np.testing.assert_array_equal(obs, np.zeros((5, 12)))  # the book's task: rest at the origin
    obs2, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert obs2.shape == (5, 12) and reward.shape == (5,) and reward.dtype == np.float64
    assert terminated.shape == (5,) and terminated.dtype == bool and truncated.dtype == bool
    assert info == {}
    assert np.all(reward < 0.0)  # 2.83 m from the target: a cost
    # Each step hands out fresh arrays: keeping one (a rollout buffer) is safe.
    kept = obs2.copy()
    env.step(np.zeros((5, 6)))
    np.testing.assert_array_equal(obs2, kept)
    after = env.step(np.zeros((5, 6)))[0]
    np.testing.assert_array_equal(after, env.states())  # the state observation is the true state
    np.testing.assert_array_equal(env.targets(), np.tile([2.0, 2.0, 0, 0, 0, 0], (5, 1)))


# ---- Determinism --------------------------------------------------------------------------------


def test_the_same_seed_gives_the_same_episodes_bit_for_bit():
    kw = dict(task="station-keeping", uncertainty="default", observation="noisy_state", max_episode_steps=40)
    a, b = rb.VecEnv(6, seed=4, **kw), rb.VecEnv(6, seed=4, **kw)
    oa, _ = a.reset()
    ob, _ = b.reset()
    np.testing.assert_array_equal(oa, ob)
    for (xa, ra, *_), (xb, rb_, *_) in zip(run(a, 100), run(b, 100)):
        np.testing.assert_array_equal(xa, xb)
        np.testing.assert_array_equal(ra, rb_)
    oc, _ = rb.VecEnv(6, seed=5, **kw).reset()
    assert not np.array_equal(oc, oa)
    # reset(seed=s) starts over as a new VecEnv(seed=s) would; reset() goes on to the next episodes.
    np.testing.assert_array_equal(a.reset(seed=5)[0], oc)
    np.testing.assert_array_equal(a.episode_index(), np.zeros(6))
    a.reset()
    np.testing.assert_array_equal(a.episode_index(), np.ones(6))
    # Every env draws its own vehicle.
    drawn = a.drawn_values()
    assert drawn.shape == (6, len(a.uncertain_parameters)) and len(a.uncertain_parameters) == 13
    assert len(np.unique(drawn[:, 0])) == 6


def test_an_envs_episodes_do_not_depend_on_num_envs():
    kw = dict(task="station-keeping", uncertainty="default", observation="noisy_state", max_episode_steps=30, seed=9)
    small, large = rb.VecEnv(3, **kw), rb.VecEnv(13, **kw)
    os_, _ = small.reset()
    ol, _ = large.reset()
    for k in range(70):  # through two autoresets
        np.testing.assert_array_equal(os_[2], ol[2])
        a_s, a_l = actions(3, 6, k), actions(13, 6, k)
        a_l[2] = a_s[2]
        os_, rs, *_ = small.step(a_s)
        ol, rl, *_ = large.step(a_l)
        assert rs[2] == rl[2]


# ---- Autoreset, Env ------------------------------------------------------------------------------


def test_same_step_autoreset_puts_the_final_observation_in_info():
    env = rb.VecEnv(4, task="station-keeping", max_episode_steps=5, seed=2)
    env.reset()
    returns = np.zeros(4)
    for k in range(5):
        obs, reward, terminated, truncated, info = env.step(actions(4, 6, k))
        returns += reward
        if k < 4:
            assert info == {} and not truncated.any()
    assert truncated.all() and not terminated.any()
    assert set(info) == {"final_observation", "_final_observation", "final_info", "_final_info"}
    assert info["_final_observation"].all() and info["_final_info"].all()
    assert info["final_observation"].dtype == object and info["final_observation"][1].shape == (12,)
    for e in range(4):
        fi = info["final_info"][e]
        assert fi["episode"]["l"] == 5 and fi["termination"] == "" and fi["failure"] == ""
        assert fi["episode"]["r"] == pytest.approx(returns[e], rel=1e-12)
        # The final observation is where the episode ended, not the new start.
        assert not np.array_equal(info["final_observation"][e], obs[e])
    np.testing.assert_array_equal(env.episode_index(), np.ones(4))
    # The new episode starts at rest at a random offset from the pose.
    assert np.all(obs[:, 6:] == 0.0) and np.all(np.abs(obs[:, :2]) <= 1.0) and np.all(np.abs(obs[:, :2]).max() > 0.05)


def test_env_agrees_with_a_vecenv_of_one_and_does_not_autoreset():
    # A tilt limit the actions reach: episodes end by termination and by truncation.
    kw = dict(task="setpoint", tilt_limit_rad=0.15, max_episode_steps=300, seed=3)
    vec = rb.VecEnv(1, **kw)
    one = rb.Env(**kw)
    assert one.observation_space == vec.single_observation_space and one.action_space == vec.single_action_space
    ov, _ = vec.reset()
    oe, info = one.reset()
    assert oe.shape == (12,) and info == {}
    np.testing.assert_array_equal(ov[0], oe)
    ends = 0
    k = 0
    while ends < 3:
        a = np.zeros((1, 6))
        a[0, 3] = 1.0 if (k // 150) % 2 == 0 else 0.3  # a full roll moment half the time
        ov, rv, tv, uv, iv = vec.step(a)
        oe, re, te, ue, ie = one.step(a[0])
        assert isinstance(re, float) and isinstance(te, bool) and isinstance(ue, bool)
        assert re == rv[0] and te == tv[0] and ue == uv[0]
        if te or ue:
            ends += 1
            np.testing.assert_array_equal(oe, iv["final_observation"][0])
            assert ie["episode"] == iv["final_info"][0]["episode"]
            assert ie["termination"] == iv["final_info"][0]["termination"]
            with pytest.raises(rb.InputError, match="episode has ended; call Reset"):
                one.step(a[0])
            oe, _ = one.reset()
        np.testing.assert_array_equal(oe, ov[0])
        k += 1
    assert k < 2000


def test_termination_names_its_reason():
    env = rb.VecEnv(2, distance_limit_m=2.0)  # the book's target is 2.83 m away
    env.reset()
    _, reward, terminated, _, info = env.step(np.zeros((2, 6)))
    assert terminated.all() and np.all(reward < -999.0)  # the default penalty is 1000
    assert info["final_info"][0]["termination"] == "distance"


# ---- Observations, actions ----------------------------------------------------------------------


def test_noisy_observations_have_the_requested_deviation():
    std = np.array([0.1, 0.2, 0.05, 0.01, 0.02, 0.03, 0.1, 0.1, 0.1, 0.0, 0.0, 0.05])
    env = rb.VecEnv(4096, observation="noisy_state", noise_std=std, seed=1)
    obs, _ = env.reset()
    noise = obs - env.states()
    assert np.all(noise[:, std == 0.0] == 0.0)
    # 4096 draws: the sample deviation is within 5 % of the true one (its relative error is ~1.1 %).
    np.testing.assert_allclose(noise[:, std > 0].std(axis=0), std[std > 0], rtol=0.05)


def test_error_observation_is_the_body_frame_error():
    env = rb.VecEnv(3, task="setpoint", observation="error", seed=1)
    env.reset()
    for k in range(300):
        obs, *_ = env.step(actions(3, 6, k))
    x, t = env.states(), env.targets()
    for e in range(3):
        phi, theta, psi = x[e, 3:6]
        cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
        R = np.array([[cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                      [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                      [-st, ct * sf, ct * cf]])
        np.testing.assert_allclose(obs[e, :3], R.T @ (t[e, :3] - x[e, :3]), atol=1e-12)
        np.testing.assert_allclose(obs[e, 3:6], (t[e, 3:] - x[e, 3:6] + np.pi) % (2 * np.pi) - np.pi, atol=1e-12)
        np.testing.assert_array_equal(obs[e, 6:], x[e, 6:])


# ---- Errors ------------------------------------------------------------------------------------


def test_bad_actions_and_arguments_are_named(repo):
    env = rb.VecEnv(4)
    env.reset()
    a = np.zeros((4, 6))
    a[2, 4] = np.nan
    with pytest.raises(rb.InputError, match=r"actions\[2\]\[4\] is not finite \(nan\): env 2, wrench M \(pitch\)"):
        env.step(a)
    with pytest.raises(rb.InputError, match=r"actions: expected shape \(4, 6\)"):
        env.step(np.zeros((4, 5)))
    with pytest.raises(rb.InputError, match="options"):
        env.reset(options={"x": 1})
    with pytest.raises(rb.InputError, match="reset: seed"):
        env.reset(seed=-1)
    with pytest.raises(rb.InputError, match=r"Env.step: action: expected shape \(6,\)"):
        rb.Env().step(np.zeros(5))
    with pytest.raises(rb.InputError, match="task: 'hover': expected station-keeping, setpoint or waypoints"):
        rb.VecEnv(2, task="hover")
    with pytest.raises(rb.InputError, match="observation: 'pixels'"):
        rb.VecEnv(2, observation="pixels")
    with pytest.raises(rb.InputError, match="num_envs"):
        rb.VecEnv(0)
    with pytest.raises(rb.InputError, match=r"reward: unknown key 'speed'"):
        rb.VecEnv(2, reward={"speed": 1.0})
    with pytest.raises(rb.InputError, match=r"reward.velocity\[1\]: must be finite and >= 0"):
        rb.VecEnv(2, reward={"velocity": [1, -1, 1, 1, 1, 1]})
    with pytest.raises(rb.InputError, match="tilt_limit_rad"):
        rb.VecEnv(2, tilt_limit_rad=3.0)
    with pytest.raises(rb.InputError, match="current_ned_m_s"):
        rb.VecEnv(2, current_ned_m_s=[0.1, 0.2])
    with pytest.raises(rb.InputError, match="no_such_file.yaml"):
        rb.VecEnv(2, uncertainty="no_such_file.yaml")
    with pytest.raises(rb.InputError, match=r"waypoints\[1\]"):
        rb.VecEnv(2, task="waypoints", waypoints=[[1, 0, 0, 0, 0, 0], {"depth": 1}])
    # Files are taken as the montecarlo command takes them.
    env = rb.VecEnv(2, vehicle=str(repo / "vehicles" / "chin2020_benchmark.yaml"),
                    uncertainty=repo / "examples" / "montecarlo" / "uncertainty.yaml")
    env.reset()
    assert env.drawn_values().shape[1] == len(env.uncertain_parameters) > 0


# ---- Threads ------------------------------------------------------------------------------------


def test_the_gil_is_released_while_the_envs_step():
    # 65536 envs: a step takes ~10 ms. The worker thread records each step's interval; this thread
    # records when it runs. Held GIL: this thread never runs inside a step (the C++ code never
    # yields it); released: it runs through most of them. 1 ms margins at either end of a step cover
    # the conversions made with the GIL held.
    env = rb.VecEnv(65536)
    env.reset()
    a = np.zeros((65536, 6))
    intervals = []

    def work():
        for _ in range(15):
            t0 = time.perf_counter()
            env.step(a)
            intervals.append((t0, time.perf_counter()))

    th = threading.Thread(target=work)
    ticks = []
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
    th.join()
    ticks = np.array(ticks)
    inside = sum(np.any((ticks > t0 + 1e-3) & (ticks < t1 - 1e-3)) for t0, t1 in intervals if t1 - t0 > 3e-3)
    long_steps = sum(t1 - t0 > 3e-3 for t0, t1 in intervals)
    assert long_steps >= 10, "the steps are too short to tell"
    assert inside >= 0.6 * long_steps, f"this thread ran inside {inside} of {long_steps} steps"


def test_two_threads_step_two_vecenvs_as_one_thread_does():
    kw = dict(task="station-keeping", uncertainty="default", max_episode_steps=50, seed=6)
    serial = [o for o, *_ in run(_reset(rb.VecEnv(256, **kw)), 120)]
    out = {}

    def work(name):
        env = _reset(rb.VecEnv(256, **kw))
        out[name] = [o for o, *_ in run(env, 120)]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=60)
    for name in range(2):
        assert len(out[name]) == 120
        for got, want in zip(out[name], serial):
            np.testing.assert_array_equal(got, want)


def _reset(env):
    env.reset()
    return env


# ---- Examples ----------------------------------------------------------------------------------


def _example(repo, tmp_path, name):
    out = tmp_path / f"{name}.json"
    r = subprocess.run([sys.executable, str(repo / "examples" / "learning" / f"{name}.py"), "--quick",
                        "--json", str(out)], capture_output=True, text=True, timeout=240, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text())


def test_cem_tuning_beats_the_default_pid_p_gains(repo, tmp_path):
    result = _example(repo, tmp_path, "cem_pid_tuning")
    for condition in ("still", "current"):
        cost = result["cost"][condition]
        # The default gains are in the first population and the best so far is kept: the tuned cost is
        # never above the default; it must be clearly below in both conditions.
        assert cost["tuned"] < 0.9 * cost["default"], (condition, cost)
    assert result["history"][-1] <= result["history"][0]


def test_es_learns_to_hold_station(repo, tmp_path):
    result = _example(repo, tmp_path, "es_station_keeping")
    # The zero policy drifts with the current; the learnt one holds the pose.
    assert result["return_learnt"] > 0.1 * result["return_initial"], result
    assert result["hold_error_initial_m"] > 1.0
    assert result["hold_error_learnt_m_max"] < 0.3, result
