"""Model construction, its matrices (checked with NumPy) and single-frame reconstruction."""
import math

import numpy as np
import pytest

import beamsense
from conftest import EXAMPLE

LOAD = dict(Fy=-1e4, Fz=-1e4, Mt=1e3)  # the thesis's small load case


def test_points_and_counts(model):
    np.testing.assert_allclose(model.points, [0.045, 0.090, 0.135, 0.270, 0.540, 0.91])
    assert (model.n_stations, model.n_points, model.n_channels) == (5, 6, 25)
    assert (model.n_chordwise, model.n_flapwise, model.n_torsion) == (5, 5, 3)  # torsion: 1 static + 2 modes
    at = beamsense.Model.from_config(EXAMPLE, at=[0.7, 0.8])
    np.testing.assert_allclose(at.points[-2:], [0.7, 0.8])
    with pytest.raises(beamsense.InputError):
        beamsense.Model.from_config(EXAMPLE, at=[2.0])  # beyond the 0.91 m beam


def test_torsion_matrix_is_g_times_mode_slope(model5):
    model = model5  # the numpy formulas below are of 5 cantilever modes in every direction
    # Rows: the shear channels in canonical order, two rosettes per station; circle: g = R.
    radius = 0.0725 / 2
    names = model.channel_names
    assert [names[c] for c in model.shear_channel[:2]] == ["s1_sg1_shear", "s1_sg2_shear"]
    stations = model.points[:5]
    expected = np.empty((10, 5))
    for row in range(10):
        xi = stations[row // 2]
        for i in range(5):
            c = (2 * i + 1) * math.pi / (2 * 0.91)
            expected[row, i] = radius * c * math.cos(c * xi)
    np.testing.assert_allclose(model.At, expected, rtol=1e-10, atol=1e-12)


def test_pseudo_inverses_and_conditioning_match_numpy(model5):
    model = model5  # the numpy formulas below are of 5 cantilever modes in every direction
    np.testing.assert_allclose(model.At_pinv, np.linalg.pinv(model.At), rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(model.Nv_pinv, np.linalg.pinv(model.Nv), rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(model.Nw_pinv, np.linalg.pinv(model.Nw), rtol=1e-8, atol=1e-12)
    assert len(model.D) == len(model.D_pinv) == 5
    for D, D_pinv in zip(model.D, model.D_pinv):
        assert D.shape == (3, 3) and D_pinv.shape == (3, 3)
        np.testing.assert_allclose(D[:, 0], 1.0)
        np.testing.assert_allclose(D_pinv, np.linalg.pinv(D), rtol=1e-10, atol=1e-10)
    c = model.conditioning
    assert c.chordwise == pytest.approx(np.linalg.cond(model.Nv), rel=1e-8)
    assert c.torsion == pytest.approx(np.linalg.cond(model.At), rel=1e-8)
    assert c.station[0] == pytest.approx(np.linalg.cond(model.D[0]), rel=1e-8)
    assert c.chordwise_rank == 5 and c.torsion_rank == 5
    np.testing.assert_allclose(model.radius2[0], (0.0725 / 2) ** 2, rtol=1e-12)


def test_matrices_are_read_only_views(model):
    a, b = model.At, model.At
    assert a.ctypes.data == b.ctypes.data  # the same memory each time: no copy
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0


def test_reconstruct_steps_match_numpy_of_the_matrices(model):
    strains, _ = beamsense.simulate(model, load=LOAD, noise=0.05, seed=3)
    frame = strains[0]
    shape = model.reconstruct(frame, time=2.5)
    assert shape["ok"] and shape["status"] == "ok" and shape["time"] == 2.5
    # eq. 2.20 on the readings less their transverse-shear part: q = A_t^+ (gamma - gamma_V)
    gamma = frame[model.shear_channel]
    assert model.shear_coupled
    np.testing.assert_allclose(shape["q"], model.At_pinv @ (gamma - shape["gamma_shear"]), rtol=1e-12, atol=1e-14)
    # gamma_V from the model's matrices, in numpy (docs/method.md "Transverse shear"): the (one)
    # pass used the bending fit before it, so this fit's gamma_V differs by the pass's change
    s = np.array(model.shear_row_station)
    kv, kw = model.Nv[s] @ shape["r_v"], model.Nw[s] @ shape["r_w"]
    dv, dw = (model.Qv @ shape["kappa_v"])[s], (model.Qw @ shape["kappa_w"])[s]
    b = model.theta_station[s] + shape["phi_station"][s]
    om = model.dtheta_station[s] + shape["dphi_station"][s]
    c, sn = np.cos(b), np.sin(b)
    a = np.stack([c * kv + sn * kw, -sn * kv + c * kw], axis=1)
    d = np.stack([c * dv + sn * dw, -sn * dv + c * dw], axis=1)
    gv = (model.shear_p * d).sum(axis=1) + om * (model.shear_q * a).sum(axis=1)
    # one pass (the default): its change is the whole correction, from zero
    assert shape["coupling_change"] == pytest.approx(np.abs(shape["gamma_shear"]).max(), rel=1e-12)
    np.testing.assert_allclose(shape["gamma_shear"], gv, rtol=0, atol=0.05 * np.abs(gv).max())
    assert np.abs(gv).max() > 0.1 * np.abs(gamma).max()  # the correction matters in this case
    # eq. 2.16: r = N^+ kappa, then small-slope v = n_v r_v at the points
    np.testing.assert_allclose(shape["r_v"], model.Nv_pinv @ shape["kappa_v"], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(shape["v"], model.out_v @ shape["r_v"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(shape["w"], model.out_w @ shape["r_w"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(shape["phi"], model.out_phi @ shape["q"], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(shape["u"], 0.0)
    np.testing.assert_allclose(shape["xi"], model.points)


def test_reconstruct_close_to_the_analytical_truth(model):
    strains, truth = beamsense.simulate(model, load=LOAD)
    shape = model.reconstruct(strains[0])
    stations = slice(0, model.n_stations)
    # phi: the rosettes also read the shear forces' strain, removed with the shear force of a
    # 3-mode fit of the curvatures (options.shear_force_modes): 0.6 % left here
    for key, rtol in (("v", 5e-3), ("w", 5e-3), ("phi", 1e-2)):
        np.testing.assert_allclose(shape[key][stations], truth[key][stations], rtol=rtol, err_msg=key)
    # The tip (0.91 m) lies beyond the last station (0.54 m): bending extrapolates well, the
    # torsion modes less so (the thesis's figures show the same), so phi is not checked there.
    for key in ("v", "w"):
        assert shape[key][-1] == pytest.approx(truth[key][-1], rel=0.01), key


def test_non_finite_reading_is_flagged(model):
    frame = np.full(model.n_channels, 1e-5)
    frame[7] = np.nan  # one failed reading: left out of the frame (issue 10)
    shape = model.reconstruct(frame)
    assert shape["ok"] and shape["excluded"] == 1
    assert shape["bad_channel"] == 7 and shape["bad_channel_name"] == model.channel_names[7]
    assert np.isfinite(shape["v"]).all()
    frame[0] = np.inf  # two at different stations: no precomputed plan
    shape = model.reconstruct(frame)
    assert not shape["ok"]
    assert shape["status"] == "a reading is NaN or Inf: frame not reconstructed"
    assert shape["bad_channel"] == 0 and shape["bad_channel_name"] == model.channel_names[0]
    assert np.isnan(shape["v"]).all()


def test_wrong_frame_size_raises(model):
    with pytest.raises(beamsense.InputError, match="frame: 3 channels per frame; the model has 25"):
        model.reconstruct(np.zeros(3))
    with pytest.raises(beamsense.InputError, match="2-D array; expected one frame"):
        model.reconstruct(np.zeros((2, 25)))


def test_exact_kinematics_and_bad_name():
    exact = beamsense.Model.from_config(EXAMPLE, kinematics="exact")
    assert exact.options.kinematics == "exact"
    F, L, EI = -1e4, 0.91, 71.7e9 * math.pi * 0.0725**4 / 64
    strains, truth = beamsense.simulate(exact, load=dict(Fz=F))
    shape = exact.reconstruct(strains[0])
    assert shape["w"][-1] == pytest.approx(truth["w"][-1], rel=0.01)  # small load: as small-slope
    # Inextensible axis: u(L) = -1/2 int_0^L w'^2 dx with w' = F x (2L - x) / (2 E I) (first order)
    u_tip = -0.5 * (F / (2 * EI)) ** 2 * 8 / 15 * L**5
    assert shape["u"][-1] == pytest.approx(u_tip, rel=0.03)
    with pytest.raises(beamsense.InputError, match="kinematics: 'bogus' is not one of small-slope|exact"):
        beamsense.Model.from_config(EXAMPLE, kinematics="bogus")


def test_build_from_parts_equals_config_model(model):
    config = beamsense.Config.load(EXAMPLE)
    parts = beamsense.Model.build(config.beam, config.layout, config.make_modes(), config.options)
    np.testing.assert_array_equal(parts.Nv, model.Nv)
    np.testing.assert_array_equal(parts.At_pinv, model.At_pinv)
    assert parts.config is None
    with pytest.raises(beamsense.InputError, match="built from parts"):
        beamsense.simulate(parts, load=LOAD)


def test_implausible_reading_is_flagged_and_max_strain_comes_from_the_config():
    # Pins: a finite 1e308 overflowed the solve into NaN "ok" shapes; the config's
    # options.max_strain (ModelOptions.max_abs_strain, default 1) flags the frame.
    from test_config import EXAMPLE_DICT

    model = beamsense.Model.from_dict(EXAMPLE_DICT)
    assert model.config.options.max_abs_strain == 1.0
    frame = np.full(model.n_channels, 1e-5)
    frame[3] = 1e308
    frame[12] = -1e308  # two stations: the frame cannot leave both out (one would be, issue 10)
    shape = model.reconstruct(frame)
    assert not shape["ok"] and shape["bad_channel"] == 3
    assert shape["status"] == "a reading is beyond the plausible strain (max_abs_strain): frame not reconstructed"
    assert np.isnan(shape["v"]).all()
    strict = dict(EXAMPLE_DICT, options=dict(EXAMPLE_DICT["options"], max_strain=1e-6))
    strict_model = beamsense.Model.from_dict(strict)
    assert strict_model.config.options.max_abs_strain == 1e-6
    assert not strict_model.reconstruct(np.full(model.n_channels, 1e-5))["ok"]
