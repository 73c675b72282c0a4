"""reconstruct_batch: the CLI's shapes on 100000 frames, zero-copy input, GIL released."""
import threading
import time

import numpy as np
import pytest

import beamsense
from conftest import EXAMPLE

FIELDS = ("v", "w", "phi")


def test_100000_frames_match_cli_reconstruct(tmp_path, cli, model):
    strains_csv, shapes_csv = tmp_path / "strains.csv", tmp_path / "shapes.csv"
    cli("simulate", "--config", EXAMPLE, "--load", "Fy=-10000,Fz=-10000,Mt=1000", "--frames", 100000, "--noise", 0.05,
        "--strains", strains_csv)
    cli("reconstruct", "--config", EXAMPLE, "--strains", strains_csv, "--out", shapes_csv)
    times, values = beamsense.read_strain_csv(strains_csv, model.channel_names)
    assert values.shape == (100000, 25) and values.flags.c_contiguous
    copies = beamsense._input_copies()
    result = model.reconstruct_batch(values, times)
    assert beamsense._input_copies() == copies
    assert result["n_flagged"] == 0
    cli_shapes = beamsense.read_shape_csv(shapes_csv)
    n, p = 100000, model.n_points
    np.testing.assert_array_equal(cli_shapes["time"].reshape(n, p)[:, 0], result["time"])
    np.testing.assert_array_equal(cli_shapes["xi"].reshape(n, p)[0], model.points)
    for key in FIELDS:
        expected = cli_shapes[key].reshape(n, p)
        assert result[key].shape == (n, p)
        np.testing.assert_allclose(result[key], expected, rtol=1e-12, atol=0)
    # the noise makes every frame different: the comparison is not of one frame repeated
    assert np.unique(result["w"][:, -1]).size > 99000


def test_batch_equals_frame_by_frame(model):
    strains, _ = beamsense.simulate(model, load=dict(Fy=-1e4, Fz=-1e4, Mt=1e3), noise=0.05, frames=20, seed=5)
    batch = model.reconstruct_batch(strains, times=np.arange(20) * 0.5)
    for i in range(20):
        single = model.reconstruct(strains[i], time=0.5 * i)
        for key in ("v", "w", "phi", "dv", "dw", "u"):
            np.testing.assert_array_equal(batch[key][i], single[key])
        assert batch["torsion_residual"][i] == single["torsion_residual"]
        assert batch["curvature_residual"][i] == single["curvature_residual"]
    np.testing.assert_array_equal(batch["time"], np.arange(20) * 0.5)
    np.testing.assert_array_equal(batch["status"], 0)
    np.testing.assert_array_equal(batch["bad_channel"], -1)


def test_default_times_are_frame_indices_and_nan_rows_flagged(model):
    frames = np.full((5, model.n_channels), 1e-5)
    frames[2, 3] = np.inf  # one channel: left out (its precomputed plan), the frame is solved
    names = model.channel_names
    frames[4, names.index("s1_sg1_axial")] = np.nan  # two channels of different stations: no plan
    frames[4, names.index("s3_fo1_axial")] = np.nan
    out = model.reconstruct_batch(frames)
    np.testing.assert_array_equal(out["time"], [0, 1, 2, 3, 4])
    assert out["status"].dtype == np.int8
    assert list(out["status"]) == [0, 0, 0, 0, int(beamsense.SolveStatus.non_finite_input)]
    assert list(out["bad_channel"]) == [-1, -1, 3, -1, names.index("s1_sg1_axial")]
    assert list(out["excluded"][:4]) == [0, 0, 1, 0]
    assert out["n_flagged"] == 2
    assert np.isfinite(out["v"][:4]).all() and np.isnan(out["v"][4]).all()
    empty = model.reconstruct_batch(np.empty((0, model.n_channels)))
    assert empty["v"].shape == (0, model.n_points)


def test_bad_shapes_raise(model):
    with pytest.raises(beamsense.InputError, match="frames: 24 channels per frame; the model has 25"):
        model.reconstruct_batch(np.zeros((3, 24)))
    with pytest.raises(beamsense.InputError, match="1-D array; expected 2-D"):
        model.reconstruct_batch(np.zeros(25))
    with pytest.raises(beamsense.InputError, match="times: expected a 1-D array of 3 times"):
        model.reconstruct_batch(np.zeros((3, 25)), times=[0.0, 1.0])
    with pytest.raises(beamsense.InputError, match="frames: expected an array of numbers"):
        model.reconstruct_batch([["a"] * 25])


def test_c_contiguous_float64_is_not_copied_others_are(model):
    strains, _ = beamsense.simulate(model, load=dict(Fz=-1e4), noise=0.01, frames=8)
    reference = model.reconstruct_batch(strains)
    before = beamsense._input_copies()
    model.reconstruct_batch(strains)  # C-contiguous float64: read in place
    model.reconstruct_batch(strains[2:5])  # a row slice is still C-contiguous
    assert beamsense._input_copies() == before
    for converted in (np.asfortranarray(strains), strains.astype(np.float32), strains.tolist(), strains[::2]):
        count = beamsense._input_copies()
        out = model.reconstruct_batch(converted)
        assert beamsense._input_copies() == count + 1
        assert out["v"].shape[0] == len(converted)
    np.testing.assert_array_equal(model.reconstruct_batch(np.asfortranarray(strains))["w"], reference["w"])
    count = beamsense._input_copies()
    model.reconstruct(strains[0])  # a row of a C array: contiguous, no copy
    assert beamsense._input_copies() == count


def test_batch_releases_the_gil(model):
    """While a batch runs in a worker thread, the main thread keeps executing Python.

    With the GIL held for the whole call, the main thread would see one gap as long as the call;
    released, its longest gap stays far below the call's duration (robust to a loaded machine:
    we only require the longest gap to be under half the call)."""
    strains, _ = beamsense.simulate(model, load=dict(Fy=-1e4, Fz=-1e4, Mt=1e3), noise=0.05, frames=20000)
    frames = np.tile(strains, (10, 1))  # 200000 frames: a few hundred ms of C++ work
    span = {}

    def worker():
        span["start"] = time.perf_counter()
        model.reconstruct_batch(frames)
        span["end"] = time.perf_counter()

    thread = threading.Thread(target=worker)
    ticks = []
    thread.start()
    while thread.is_alive():
        ticks.append(time.perf_counter())
    thread.join()
    duration = span["end"] - span["start"]
    inside = [t for t in ticks if span["start"] <= t <= span["end"]]
    assert duration > 0.05, duration
    edges = [span["start"], *inside, span["end"]]
    longest_gap = max(b - a for a, b in zip(edges, edges[1:]))
    assert longest_gap < 0.5 * duration, (longest_gap, duration, len(inside))
    assert len(inside) > 100


def test_two_batches_in_threads_give_the_same_answers(model):
    strains, _ = beamsense.simulate(model, load=dict(Fy=-1e4, Fz=-1e4, Mt=1e3), noise=0.05, frames=5000)
    expected = model.reconstruct_batch(strains)
    results = [None, None]

    def run(k):
        results[k] = model.reconstruct_batch(strains)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        for key in FIELDS:
            np.testing.assert_array_equal(r[key], expected[key])
