"""EqualizerEnv: a dataset's windows as a Gymnasium-style environment of one-step episodes.

An episode is one raw window, as the harness defines a learning method's task: reset() draws a
window of the training units and returns its state (what a learning plugin observes: the 22
window features, or the latent state of a model); step(action) equalizes the window with the
normalized parameters in [0, 1]^d, scores it with the true eye and ends the episode
(terminated=True, truncated=False). The reward is the equalized window's area in mV.ps
(reward="area", what the harness's objective returns) or its improvement over the raw window in
percent (reward="improvement": 100 (A_eq - A_raw) / max(A_raw, MIN_RAW_AREA_MV_PS), defined for
every window; info["improvement_percent"] is the tables' figure, None below the floor).

The class subclasses gymnasium.Env when gymnasium can be imported (its spaces are then
gymnasium.spaces.Box) and works the same without it (Debian 12 has no gymnasium package): the
spaces are then eqbench.Box, with the same low, high, shape, dtype, sample() and contains().
"""

import numpy as np

from eqbench import _core

try:  # pragma: no cover - depends on what is installed
    import gymnasium
    from gymnasium.spaces import Box as _GymnasiumBox
except ImportError:  # pragma: no cover
    gymnasium = None
    _GymnasiumBox = None


class Box:
    """A box [low, high]^shape of float32 values, as gymnasium.spaces.Box (without gymnasium)."""

    def __init__(self, low, high, shape, dtype=np.float32, seed=None):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        """A uniform point of the box (normal draws along an unbounded axis)."""
        bounded = np.isfinite(self.low) & np.isfinite(self.high)
        draw = np.where(bounded, self._rng.uniform(np.where(bounded, self.low, 0), np.where(bounded, self.high, 1)),
                        self._rng.normal(size=self.shape))
        return draw.astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def _box(low, high, shape):
    if _GymnasiumBox is not None:
        return _GymnasiumBox(low=low, high=high, shape=shape, dtype=np.float32)
    return Box(low, high, shape)


# The mask seed of a window's latent state: a function of the window's place alone.
def _mask_seed(seed, unit, offset):
    return (((seed * 1_000_003) + unit) * 1_000_000_007 + offset) % (1 << 64)


class EqualizerEnv(gymnasium.Env if gymnasium is not None else object):
    """One-step episodes over the windows of `units` of `dataset` (an eqbench.Dataset or a path).

    eq: "dfe4" (4 parameters) or "ctle-dfe4" (8). state: "features" (eqbench.window_features, 22
    values) or "latent" (the [mean, spread] state of `model`, an eqbench.LatentModel or a model
    file). reward: "area" or "improvement" (module docstring). Windows have `length` samples and
    start on a grid of `stride` samples over the whole record, or, with `offsets` (a dict: unit ->
    window offsets), only at those offsets: Dataset.segment_windows(u, "training", ...) gives the
    training windows a learning method of an experiment with [segments] fits on.
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, dataset, units, eq="dfe4", state="features", *, model=None, reward="area", length=10000,
                 stride=1000, offsets=None, mask_seed=0):
        self.dataset = dataset if isinstance(dataset, _core.Dataset) else _core.Dataset(dataset)
        self.units = [int(u) for u in units]
        if not self.units:
            raise ValueError("units: at least one unit")
        for unit in self.units:
            if unit not in self.dataset.units:
                raise ValueError(f"units: the dataset has no unit {unit} (units {self.dataset.units})")
        self.eq = eq
        self.dim = len(_core.param_names(eq))
        if reward not in ("area", "improvement"):
            raise ValueError(f"reward: unknown reward '{reward}' (area, improvement)")
        self.reward_kind = reward
        self.length, self.stride = int(length), int(stride)
        if offsets is None:
            self._offsets = {u: np.asarray(self.dataset.offsets(u, length=self.length, stride=self.stride))
                             for u in self.units}
        else:
            self._offsets = {}
            for unit in self.units:
                if unit not in offsets:
                    raise ValueError(f"offsets: no offsets of unit {unit}")
                self._offsets[unit] = np.asarray(offsets[unit], dtype=np.int64).reshape(-1)
                if self._offsets[unit].size == 0:
                    raise ValueError(f"offsets: no offsets of unit {unit}")
                for offset in self._offsets[unit]:
                    self.dataset.window(unit, int(offset), self.length)  # ValueError when it does not fit
        if state == "features":
            self._model = None
            state_size = 22
        elif state == "latent":
            if model is None:
                raise ValueError("state 'latent' needs a model (an eqbench.LatentModel or a model file)")
            self._model = model if isinstance(model, _core.LatentModel) else _core.LatentModel(
                model, window_length=self.length, dataset=self.dataset)
            state_size = self._model.state_size
        else:
            raise ValueError(f"state: unknown state '{state}' (features, latent)")
        self.state_kind = state
        self.mask_seed = int(mask_seed)
        self.observation_space = _box(-np.inf, np.inf, (state_size,))
        self.action_space = _box(0.0, 1.0, (self.dim,))
        self._rng = np.random.default_rng()
        self._window = None

    def reset(self, *, seed=None, options=None):
        """Draws a window (a unit uniformly, then an offset uniformly on its grid), or takes the one
        of options={"unit": u, "offset": k}; returns (state, info)."""
        if gymnasium is not None:
            super().reset(seed=seed)
            self._rng = self.np_random
        elif seed is not None:
            self._rng = np.random.default_rng(seed)
        if options and ("unit" in options or "offset" in options):
            unit, offset = int(options["unit"]), int(options["offset"])
        else:
            unit = self.units[int(self._rng.integers(len(self.units)))]
            offsets = self._offsets[unit]
            offset = int(offsets[int(self._rng.integers(len(offsets)))])
        self._unit, self._offset = unit, offset
        self._window = self.dataset.window(unit, offset, self.length)
        self._raw = _core.eye(self._window, dt_ps=self.dataset.dt_ps, ui_ps=self.dataset.ui_ps)
        return self._state(), {"unit": unit, "offset": offset, "raw_area_mv_ps": self._raw.window_area_mv_ps,
                               "raw_mask_pass": self._raw.mask_pass}

    def step(self, action):
        """Equalizes the window with `action` (normalized parameters in [0, 1]^d; ValueError outside,
        as the harness refuses such an answer) and ends the episode: (state, reward, True, False, info)."""
        if self._window is None:
            raise RuntimeError("call reset() first: an episode is one window and one step")
        params = np.asarray(action, dtype=np.float64).reshape(-1)
        if params.shape != (self.dim,):
            raise ValueError(f"the action has {params.size} values, {self.eq} takes {self.dim}")
        if not np.all((params >= 0.0) & (params <= 1.0)):
            raise ValueError(f"the action {params.tolist()} is outside [0, 1]^{self.dim} (clip it in the agent)")
        equalized = _core.equalize(self._window, self.eq, params, dt_ps=self.dataset.dt_ps, ui_ps=self.dataset.ui_ps)
        result = _core.eye(equalized, dt_ps=self.dataset.dt_ps, ui_ps=self.dataset.ui_ps)
        raw_area, area = self._raw.window_area_mv_ps, result.window_area_mv_ps
        info = result.to_dict()
        info.update(unit=self._unit, offset=self._offset, params=params, raw_area_mv_ps=raw_area,
                    improvement_percent=_core.improvement_percent(raw_area, area))
        if self.reward_kind == "area":
            reward = area
        else:
            reward = 100.0 * (area - raw_area) / max(raw_area, _core.MIN_RAW_AREA_MV_PS)
        state = self._state()
        self._window = None
        return state, float(reward), True, False, info

    def _state(self):
        if self._model is None:
            return _core.window_features(self._window, dt_ps=self.dataset.dt_ps, ui_ps=self.dataset.ui_ps)
        return self._model.state(self._window, mask_seed=_mask_seed(self.mask_seed, self._unit, self._offset))

    def render(self):
        return None

    def close(self):
        self._window = None
