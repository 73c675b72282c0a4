"""simulate: bit for bit the frames of `beamsense simulate`, truth against beam theory."""
import math
import re

import numpy as np
import pytest

import beamsense
from conftest import EXAMPLE

D, L, E, G = 0.0725, 0.91, 71.7e9, 26.9e9
I = math.pi * D**4 / 64
J = math.pi * D**4 / 32


def test_same_frames_and_truth_as_cli(tmp_path, cli, model):
    strains_csv, truth_csv = tmp_path / "s.csv", tmp_path / "t.csv"
    cli("simulate", "--config", EXAMPLE, "--load", "Fy=-10000,Fz=5000,Mt=1000", "--frames", 7, "--noise", 0.05,
        "--seed", 42, "--theory", "timoshenko", "--strains", strains_csv, "--truth", truth_csv, "--at", 0.7)
    strains, truth = beamsense.simulate(EXAMPLE, load=dict(Fy=-1e4, Fz=5e3, Mt=1e3), frames=7, noise=0.05, seed=42,
                                        theory="timoshenko", at=[0.7])
    times, expected = beamsense.read_strain_csv(strains_csv, model.channel_names)
    np.testing.assert_array_equal(times, np.arange(7))
    np.testing.assert_array_equal(strains, expected)  # the CSV round-trips doubles exactly
    t = beamsense.read_shape_csv(truth_csv)
    for key in ("xi", "v", "w", "phi"):
        np.testing.assert_array_equal(truth[key], t[key][:7])


def test_truth_is_euler_bernoulli_and_saint_venant():
    load = dict(Fy=-1e4, Fz=-2e4, Mt=1e3)
    _, truth = beamsense.simulate(beamsense.Config.load(EXAMPLE), load=load, at=[0.5])
    np.testing.assert_allclose(truth["xi"][-2:], [0.91, 0.5])
    x = truth["xi"]
    # Tip-loaded cantilever: v(x) = F x^2 (3L - x) / (6 E I); phi = Mt x / (G J).
    np.testing.assert_allclose(truth["v"], load["Fy"] * x**2 * (3 * L - x) / (6 * E * I), rtol=1e-9)
    np.testing.assert_allclose(truth["w"], load["Fz"] * x**2 * (3 * L - x) / (6 * E * I), rtol=1e-9)
    # J is the config's section analysis's: within 1e-5 of pi d^4/32 at its default mesh
    # (measured 1.2e-6; docs/section.md), the area moments are exact.
    np.testing.assert_allclose(truth["phi"], load["Mt"] * x / (G * J), rtol=1e-5)
    assert not np.allclose(truth["phi"], load["Mt"] * x / (G * J * 1.0001), rtol=1e-5)


def test_noise_amplitude_and_seed():
    clean, _ = beamsense.simulate(EXAMPLE, load=dict(Fz=-1e4), frames=1)
    noisy, _ = beamsense.simulate(EXAMPLE, load=dict(Fz=-1e4), frames=200, noise=0.05, seed=9)
    assert noisy.shape == (200, 25)
    with np.errstate(invalid="ignore"):  # shear channels are 0 without torque: 0/0
        ratio = noisy / clean[0]
    finite = np.isfinite(ratio)
    assert np.abs(ratio[finite] - 1).max() <= 0.05 + 1e-12
    assert np.abs(ratio[finite] - 1).max() > 0.04  # the whole band is used
    again, _ = beamsense.simulate(EXAMPLE, load=dict(Fz=-1e4), frames=200, noise=0.05, seed=9)
    np.testing.assert_array_equal(noisy, again)


def test_strains_of_the_cantilever_object():
    config = beamsense.Config.load(EXAMPLE)
    beam = beamsense.AnalyticalCantilever(config, dict(Fz=-1e4))
    strains = beam.strains(config.layout)
    sim, _ = beamsense.simulate(config, load=beamsense.TipLoad(Fz=-1e4))
    np.testing.assert_array_equal(strains, sim[0])
    # sg1 at the top (zeta = R) of station 1: eps = -w'' zeta, w'' = F (L - x) / (E I)
    w2 = -1e4 * (L - 0.045) / (E * I)
    assert strains[0] == pytest.approx(-w2 * D / 2, rel=1e-9)
    assert beam.truth(L)["w"] == pytest.approx(-1e4 * L**3 / (3 * E * I), rel=1e-9)


def test_errors():
    with pytest.raises(beamsense.InputError, match="load: unknown key 'Fx'; expected a dict with keys Fy, Fz"):
        beamsense.simulate(EXAMPLE, load=dict(Fx=1.0))
    with pytest.raises(beamsense.InputError, match="load: Fz is not a number"):
        beamsense.simulate(EXAMPLE, load=dict(Fz="big"))
    with pytest.raises(beamsense.InputError, match="theory: 'beam' is not one of euler-bernoulli|timoshenko"):
        beamsense.simulate(EXAMPLE, load={}, theory="beam")
    with pytest.raises(beamsense.InputError, match="frames: 0; expected at least 1"):
        beamsense.simulate(EXAMPLE, load={}, frames=0)
    with pytest.raises(beamsense.InputError, match="at: "):
        beamsense.simulate(EXAMPLE, load={}, at=[1.5])
    no_material = beamsense.Config.parse(re.sub(r"material:.*\n(  .*\n)+", "", EXAMPLE.read_text()))
    assert no_material.material is None
    with pytest.raises(beamsense.ConfigError, match="no material: simulate needs"):
        beamsense.simulate(no_material, load={})
