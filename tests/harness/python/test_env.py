"""EqualizerEnv: one-step episodes over a dataset's windows, Gymnasium's conventions without
gymnasium, the reward the harness's objective would give; and the PyTorch example at tiny scale."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import eqbench
from conftest import SOURCE_DIR, run_cli

try:
    import gymnasium
except ImportError:
    gymnasium = None


def test_an_episode_is_one_window_and_one_step(tiny):
    env = eqbench.EqualizerEnv(tiny, units=[1, 2], eq="dfe4", stride=5000)
    assert env.observation_space.shape == (22,) and env.action_space.shape == (4,)
    assert np.all(env.action_space.low == 0.0) and np.all(env.action_space.high == 1.0)
    state, info = env.reset(seed=7)
    assert state.shape == (22,) and state.dtype == np.float32
    assert info["unit"] in (1, 2) and info["offset"] % 5000 == 0
    assert np.array_equal(state, eqbench.window_features(tiny.window(info["unit"], info["offset"])))
    action = env.action_space.sample()
    assert env.action_space.contains(action)
    next_state, reward, terminated, truncated, step_info = env.step(action)
    assert terminated and not truncated
    assert np.array_equal(next_state, state)
    objective = tiny.objective(info["unit"], info["offset"], "dfe4")
    assert reward == objective(np.asarray(action, np.float64))[0] == step_info["window_area_mv_ps"]
    assert step_info["raw_area_mv_ps"] == info["raw_area_mv_ps"]
    assert step_info["improvement_percent"] == eqbench.improvement_percent(info["raw_area_mv_ps"], reward)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(action)


def test_seeds_draw_the_same_windows_and_options_pick_one(tiny):
    def windows(seed):
        env = eqbench.EqualizerEnv(tiny, units=[1, 2])
        first = env.reset(seed=seed)[1]
        return [(first["unit"], first["offset"])] + [tuple(env.reset()[1][k] for k in ("unit", "offset"))
                                                     for _ in range(10)]
    assert windows(3) == windows(3)
    assert windows(3) != windows(4)
    env = eqbench.EqualizerEnv(tiny, units=[1])
    _, info = env.reset(options={"unit": 2, "offset": 20000})  # any window: held-out units are scored so
    assert (info["unit"], info["offset"]) == (2, 20000)


def test_offsets_restrict_the_windows_to_a_segment(tiny):
    pool = {u: tiny.segment_windows(u, "training", train=0.5, validation=0.25, count=2, length=5000) for u in (1, 2)}
    env = eqbench.EqualizerEnv(tiny, units=[1, 2], length=5000, offsets=pool)
    drawn = {(info["unit"], info["offset"]) for info in (env.reset(seed=s)[1] for s in range(40))}
    assert drawn == {(u, int(o)) for u in (1, 2) for o in pool[u]}
    with pytest.raises(ValueError, match="no offsets of unit 2"):
        eqbench.EqualizerEnv(tiny, units=[1, 2], offsets={1: [0]})
    with pytest.raises(ValueError, match="29000"):
        eqbench.EqualizerEnv(tiny, units=[1], offsets={1: [29000]})


def test_the_improvement_reward_is_defined_below_the_floor(tiny):
    env = eqbench.EqualizerEnv(tiny, units=[2], eq="ctle-dfe4", reward="improvement")
    assert env.action_space.shape == (8,)
    _, info = env.reset(options={"unit": 2, "offset": 0})
    _, reward, _, _, step_info = env.step(np.full(8, 0.5, np.float32))
    raw = info["raw_area_mv_ps"]
    assert reward == pytest.approx(100 * (step_info["window_area_mv_ps"] - raw) / max(raw, eqbench.MIN_RAW_AREA_MV_PS))


@pytest.fixture(scope="module")
def tiny_model(tiny, tmp_path_factory):
    """A small ib encoder trained for one epoch on units 1-2 (its quality does not matter here)."""
    model = tmp_path_factory.mktemp("model") / "tiny.model"
    run_cli("encoder", "train", "--data", tiny.path, "--out", model, "--units", "1,2", "--windows-per-unit", 16,
            "--epochs", 1, "--hidden", 32, "--latent-dim", 3)
    return model


def test_the_latent_state_is_the_clis_and_the_environment_observes_it(tiny, tiny_model, tmp_path):
    model = eqbench.LatentModel(tiny_model, mc_samples=10, dataset=tiny)
    assert (model.state_size, model.window_length) == (6, 10000)
    run_cli("data", "window", tiny.path, "--unit", 2, "--offset", 10000, "--out", tmp_path / "w.npy")
    cli = json.loads(run_cli("latent", tmp_path / "w.npy", "--model", tiny_model, "--json", "--mc-samples", 10,
                             "--seed", 5).stdout)
    state = model.state(tiny.window(2, 10000), mask_seed=5)
    assert state.dtype == np.float32
    assert state.tolist() == [np.float32(v) for v in cli["latent_mean"] + cli["latent_spread"]]
    assert not np.array_equal(model.state(tiny.window(2, 10000), mask_seed=6), state)  # other masks

    env = eqbench.EqualizerEnv(tiny, units=[1, 2], state="latent", model=model, mask_seed=3)
    assert env.observation_space.shape == (6,)
    observed, info = env.reset(options={"unit": 2, "offset": 10000})
    again, _ = env.reset(options={"unit": 2, "offset": 10000})
    assert np.array_equal(observed, again)  # a window's masks depend on its place and mask_seed alone
    other, _ = eqbench.EqualizerEnv(tiny, units=[2], state="latent", model=tiny_model, mask_seed=4).reset(
        options={"unit": 2, "offset": 10000})
    assert observed.shape == other.shape == (6,) and not np.array_equal(observed, other)
    for bad, message in [(lambda: eqbench.LatentModel(tmp_path / "w.npy"), "not an eqbench latent model"),
                         (lambda: eqbench.LatentModel(tiny_model, window_length=5000), "not 5000"),
                         (lambda: model.state(np.zeros(5000, np.float32)), "10000 samples"),
                         (lambda: eqbench.LatentModel(tiny_model, mc_samples=1), "at least 2")]:
        with pytest.raises(ValueError, match=message):
            bad()


@pytest.mark.parametrize("make, message", [
    (lambda d: eqbench.EqualizerEnv(d, units=[]), "at least one unit"),
    (lambda d: eqbench.EqualizerEnv(d, units=[9]), "no unit 9"),
    (lambda d: eqbench.EqualizerEnv(d, units=[1], eq="dfe5"), "dfe5"),
    (lambda d: eqbench.EqualizerEnv(d, units=[1], reward="loss"), "reward"),
    (lambda d: eqbench.EqualizerEnv(d, units=[1], state="pixels"), "state"),
    (lambda d: eqbench.EqualizerEnv(d, units=[1], state="latent"), "needs a model"),
])
def test_bad_settings_are_refused(tiny, make, message):
    with pytest.raises(ValueError, match=message):
        make(tiny)


def test_actions_outside_the_box_are_refused(tiny):
    env = eqbench.EqualizerEnv(tiny, units=[1])
    env.reset(seed=1)
    for action, message in [(np.full(4, 1.01), "outside"), (np.full(3, 0.5), "4"), (np.full(4, np.nan), "outside")]:
        with pytest.raises(ValueError, match=message):
            env.step(action)


def test_gymnasium_conventions_with_or_without_gymnasium(tiny):
    env = eqbench.EqualizerEnv(tiny, units=[1])
    if gymnasium is None:
        assert type(env).__mro__[1] is object
        assert isinstance(env.action_space, eqbench.Box)
    else:
        assert isinstance(env, gymnasium.Env)
        assert isinstance(env.action_space, gymnasium.spaces.Box)
    assert env.metadata == {"render_modes": []} and env.render() is None
    box = eqbench.Box(-np.inf, np.inf, (3,), seed=1)
    assert box.sample().shape == (3,) and box.contains(np.zeros(3, np.float32)) and not box.contains(np.zeros(2))


def test_the_pytorch_example_trains_on_units_1_to_6_and_scores_7_and_8(eight_units, tmp_path):
    out = tmp_path / "scores.json"
    script = os.path.join(SOURCE_DIR, "docs", "examples", "python", "train_policy.py")
    result = subprocess.run([sys.executable, script, "--data", str(eight_units.path), "--epochs", "3", "--batch", "8",
                             "--test-stride", "10000", "--out", str(out)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    scores = json.loads(out.read_text())
    assert scores["train_units"] == [1, 2, 3, 4, 5, 6] and scores["test_units"] == [7, 8]
    assert scores["episodes"] == 24
    assert 0 < scores["held_out"]["windows"] <= 6 and 0 < scores["in_sample"]["windows"] <= 18
    for split in ("held_out", "in_sample"):
        assert np.isfinite(scores[split]["mean_pct"]) and scores[split]["worst10_pct"] <= scores[split]["mean_pct"]
