"""The eqbench module: the CLI's eye and equalizer from numpy, datasets, the harness's objective
(bit for bit what a trial computes), bad input as ValueError/TypeError, the GIL released."""
import json
import sqlite3
import sys
import threading

import numpy as np
import pytest

import eqbench
from conftest import run_cli

EYE_FIELDS = ["window_area_mv_ps", "mask_pass", "eye_height_mv", "eye_width_ps", "vref_mv", "center_ps", "center_mv",
              "n_columns", "run_start", "run_length", "center_column"]


def test_eye_is_the_clis_eye_field_by_field(tiny, tmp_path):
    window = tiny.window(2, 10000)
    run_cli("data", "window", tiny.path, "--unit", 2, "--offset", 10000, "--out", tmp_path / "w.npy")
    cli = json.loads(run_cli("eye", tmp_path / "w.npy", "--json").stdout)
    ours = eqbench.eye(window).to_dict()
    assert list(ours) == EYE_FIELDS
    for field in EYE_FIELDS:
        assert ours[field] == cli[field], field
    result = eqbench.eye(window)
    assert result.window_area_mv_ps == cli["window_area_mv_ps"] and result.mask_pass == cli["mask_pass"]


def test_eye_options_and_float64_input(tiny):
    window = np.array(tiny.window(1, 0))
    assert eqbench.eye(window.astype(np.float64)).to_dict() == eqbench.eye(window).to_dict()
    assert eqbench.eye(window, vref_mv=0.0).vref_mv == 0.0
    coarse = eqbench.eye(window, resolution_ps=2.0)
    assert coarse.n_columns == int(np.ceil(156.25 / 2.0))
    strided = np.repeat(window, 2)[::2]  # a non-contiguous view is read through a copy
    assert eqbench.eye(strided).window_area_mv_ps == eqbench.eye(window).window_area_mv_ps


def test_dataset_views_are_zero_copy_and_read_only(tiny):
    record = tiny.d_o(2)
    window = tiny.window(2, 10000)
    assert record.dtype == np.float32 and window.dtype == np.float32
    assert np.shares_memory(record, window) and window.shape == (10000,)
    assert np.array_equal(window, record[10000:20000])
    assert np.shares_memory(tiny.d_i(2), tiny.input_window(2, 10000))
    with pytest.raises(ValueError):
        window[0] = 1.0
    assert tiny.units == [1, 2] and len(tiny) == 2
    assert tiny.unit_info(2)["samples"] == 30000
    assert tiny.offsets(1).tolist() == [0, 10000, 20000]
    assert tiny.offsets(1, stride=5000, count=2).tolist() == [0, 5000]
    assert tiny.dt_ps == 10.0 and tiny.ui_ps == 156.25 and len(tiny.checksum) == 64
    reloaded = eqbench.Dataset(tiny.path)
    assert reloaded.checksum == tiny.checksum


def test_generate_is_the_clis_data_generate(tmp_path):
    ours = eqbench.generate(tmp_path / "py", units=1, shifted_units=1, samples_per_unit=20000, seed=4)
    run_cli("data", "generate", "--out", tmp_path / "cli", "--units", 1, "--shifted-units", 1, "--samples-per-unit",
            20000, "--seed", 4)
    cli = eqbench.Dataset(tmp_path / "cli")
    assert ours.checksum == cli.checksum
    assert [ours.unit_info(u)["corner"] for u in ours.units] == ["nominal", "shifted"]
    for unit in ours.units:
        assert np.array_equal(ours.d_o(unit), cli.d_o(unit)) and np.array_equal(ours.d_i(unit), cli.d_i(unit))


def test_segment_windows_cut_the_record_as_segments_do(tiny):
    # 30,000 samples: training 0..15,000, validation 15,000..22,500, scored 22,500..30,000 (one window of 7,500).
    training = tiny.segment_windows(1, "training", train=0.5, validation=0.25, count=3, length=5000)
    assert training.dtype == np.int64 and training.tolist() == [0, 5000, 10000]  # evenly spaced, the last ending at 15,000
    assert tiny.segment_windows(1, "validation", train=0.5, validation=0.25, count=2, length=5000).tolist() == [
        15000, 17500]
    assert tiny.segment_windows(1, "scored", train=0.5, validation=0.25, count=0, length=5000, stride=1000).tolist() == [
        22500, 23500, 24500]
    for segment, count, message in [("training", 20000, "fewer than the 20000"), ("validation", 0, "at least 1"),
                                    ("tail", 1, "unknown segment")]:
        with pytest.raises(ValueError, match=message):
            tiny.segment_windows(1, segment, train=0.5, validation=0.25, count=count, length=5000)
    with pytest.raises(ValueError, match="leaves no samples"):
        tiny.segment_windows(1, "training", train=0.7, validation=0.3, count=1)


def test_labels_are_the_raw_eyes_mask_verdicts(tiny):
    labels = tiny.labels(1, stride=10000)
    assert labels["offsets"].tolist() == [0, 10000, 20000]
    for k, offset in enumerate(labels["offsets"]):
        eye = eqbench.eye(tiny.window(1, int(offset)))
        assert labels["valid"][k] == eye.mask_pass
        assert labels["raw_area_mv_ps"][k] == np.float32(eye.window_area_mv_ps)


def test_equalize_writes_into_out_and_matches_the_cli(tiny, tmp_path):
    window = tiny.window(2, 0)
    params = np.array([0.6, 0.45, 0.5, 0.52])
    equalized = eqbench.equalize(window, "dfe4", params)
    assert equalized.dtype == np.float32 and equalized.shape == window.shape
    out = np.empty_like(window)
    assert eqbench.equalize(window, "dfe4", params, out=out) is out
    assert np.array_equal(out, equalized)
    run_cli("data", "window", tiny.path, "--unit", 2, "--offset", 0, "--out", tmp_path / "w.npy")
    run_cli("equalize", tmp_path / "w.npy", "--eq", "dfe4", "--params", ",".join(map(str, params)), "--out",
            tmp_path / "e.npy")
    assert np.array_equal(np.load(tmp_path / "e.npy"), equalized)
    assert np.array_equal(eqbench.equalize(window, "dfe4", np.full(4, 0.5)), window)  # centre: no equalization
    paper = eqbench.equalize(window, "dfe4", params, mode="paper")
    assert not np.array_equal(paper, equalized)
    assert eqbench.param_names("ctle-dfe4")[4:] == ["t1", "t2", "t3", "t4"]
    assert eqbench.improvement_percent(200.0, 300.0) == 50.0
    assert eqbench.improvement_percent(eqbench.MIN_RAW_AREA_MV_PS / 2, 300.0) is None


def test_objective_counts_with_the_budget_rule(tiny):
    objective = tiny.objective(2, 0, "dfe4", budget=5)
    assert (objective.dim, objective.budget, objective.evaluations, objective.remaining) == (4, 5, 0, 5)
    points = np.random.default_rng(1).uniform(size=(8, 4))
    values = objective(points)
    assert values.shape == (5,)  # the first remaining() points
    assert objective.budget_spent and objective.remaining == 0 and objective.evaluations == 5
    assert objective(points).shape == (0,)
    assert objective.evaluations == 5
    one = tiny.objective(2, 0, "dfe4")
    assert one(points[0]).shape == (1,)
    values_one, sd = one(points[:3], uncertainty=True)
    assert values_one.shape == (3,) and np.all(np.isnan(sd)) and not one.has_uncertainty
    assert np.array_equal(values_one, values[:3])  # a value depends on the point alone
    assert one(np.full(4, 0.5))[0] == eqbench.eye(tiny.window(2, 0)).window_area_mv_ps
    assert one(points[:2].astype(np.float32)).shape == (2,)


def test_the_objective_and_the_eye_give_what_the_harness_stored_bit_for_bit(tiny, tmp_path):
    experiment = tmp_path / "bits.toml"
    experiment.write_text(f"""name = "bits"
master_seed = 5
repetitions = 1
equalizers = ["dfe4", "ctle-dfe4"]
budget = 30
baseline = "Random"
[dataset]
path = "{tiny.path}"
[windows]
length = 10000
stride = 10000
count = 0
[[split]]
label = "s"
train_units = [1]
test_units = [1, 2]
[[method]]
plugin = "random"
label = "Random"
""")
    run_cli("run", experiment, "--out", tmp_path / "run")
    db = sqlite3.connect(tmp_path / "run" / "results.db")
    rows = db.execute("SELECT t.equalizer, w.unit, w.offset, w.params, w.raw_area_mv_ps, w.equalized_area_mv_ps "
                      "FROM window_result w JOIN trial t USING (run_id) WHERE t.status = 'ok'").fetchall()
    assert len(rows) == 2 * 6
    for eq, unit, offset, blob, raw_area, equalized_area in rows:
        params = np.frombuffer(blob, "<f8")
        window = tiny.window(unit, offset)
        assert eqbench.eye(window).window_area_mv_ps == raw_area
        assert tiny.objective(unit, offset, eq)(params)[0] == equalized_area
        assert eqbench.eye(eqbench.equalize(window, eq, params)).window_area_mv_ps == equalized_area


def test_window_features_are_twenty_two_numbers_of_the_window(tiny):
    window = tiny.window(1, 0)
    features = eqbench.window_features(window)
    assert features.shape == (22,) and features.dtype == np.float32
    assert features[0] == pytest.approx(float(np.mean(window)), abs=1e-6)
    assert features[1] == pytest.approx(float(np.std(window)), rel=1e-4)
    assert np.array_equal(eqbench.window_features(np.full(1000, 0.2, np.float32))[1:], np.zeros(21, np.float32))


@pytest.mark.parametrize("call, error, message", [
    (lambda d: eqbench.eye([0.1] * 1000), TypeError, "numpy array"),
    (lambda d: eqbench.eye(np.ones(1000, dtype=np.int64)), TypeError, "float32 or float64, not int64"),
    (lambda d: eqbench.eye(np.ones((100, 100), np.float32)), ValueError, "1-D"),
    (lambda d: eqbench.eye(np.zeros(10, np.float32)), ValueError, "two UIs"),
    (lambda d: eqbench.eye(np.full(1000, np.nan, np.float32)), ValueError, "finite"),
    (lambda d: eqbench.eye(d.window(1, 0), resolution_ps=-1.0), ValueError, "resolution"),
    (lambda d: eqbench.equalize(d.window(1, 0), "dfe5", np.full(4, 0.5)), ValueError, "dfe5"),
    (lambda d: eqbench.equalize(d.window(1, 0), "dfe4", np.full(3, 0.5)), ValueError, "shape"),
    (lambda d: eqbench.equalize(d.window(1, 0), "dfe4", np.full(4, 1.5)), ValueError, "[0, 1]"),
    (lambda d: eqbench.equalize(d.window(1, 0), "dfe4", np.full(4, 0.5), mode="lit"), ValueError, "mode"),
    (lambda d: eqbench.equalize(d.window(1, 0), "dfe4", np.full(4, 0.5), out=np.zeros(5, np.float32)), ValueError,
     "out has 5"),
    (lambda d: eqbench.equalize(d.window(1, 0), "dfe4", np.full(4, 0.5), out=np.zeros(10000)), TypeError, "float32"),
    (lambda d: d.window(3, 0), ValueError, "unit 3"),
    (lambda d: d.window(1, 25000), ValueError, "25000"),
    (lambda d: d.objective(1, 0, "dfe4")(np.full((2, 3), 0.5)), ValueError, "shape (n, 4)"),
    (lambda d: d.objective(1, 0, "dfe4")(np.full((2, 4), 2.0)), ValueError, "outside [0, 1]"),
    (lambda d: d.objective(1, 0, "dfe4")(np.full((2, 4), np.nan)), ValueError, "outside [0, 1]"),
    (lambda d: d.objective(1, 0, "dfe4")("0.5"), TypeError, "numpy array"),
    (lambda d: d.objective(1, 0, "dfe4", budget=0), ValueError, "budget"),
    (lambda d: d.offsets(1, stride=0), ValueError, "stride"),
    (lambda d: eqbench.Dataset("/nonexistent/eqbench-data"), ValueError, "/nonexistent/eqbench-data"),
    (lambda d: eqbench.generate("/nonexistent/x", units=0), ValueError, "units"),
])
def test_bad_input_is_a_value_or_type_error_naming_it(tiny, call, error, message):
    with pytest.raises(error) as raised:
        call(tiny)
    assert message in str(raised.value)
    assert "\n" not in str(raised.value)


def test_the_gil_is_released_while_cpp_works(tiny):
    # A long switch interval: a thread holding the GIL keeps it for the whole C++ call, so the
    # main thread can only count while the other is inside it if the call released the GIL.
    previous = sys.getswitchinterval()
    sys.setswitchinterval(0.5)
    objective = tiny.objective(2, 0, "ctle-dfe4")
    points = np.random.default_rng(2).uniform(size=(3000, 8))  # tens of milliseconds of C++
    state = {"inside": False, "done": False}
    seen = 0

    def evaluate():
        state["inside"] = True
        objective(points)
        state["done"] = True

    worker = threading.Thread(target=evaluate)
    worker.start()
    while not state["done"]:
        if state["inside"]:
            seen += 1  # this thread runs while the other is inside the C++ call
    worker.join()
    sys.setswitchinterval(previous)
    assert objective.evaluations == 3000
    assert seen > 1000
