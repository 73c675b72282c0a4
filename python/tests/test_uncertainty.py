"""predict_uncertainty and the shape Jacobian against Monte Carlo and finite differences in NumPy."""
import numpy as np
import pytest

import beamsense

LOAD = dict(Fy=-1e4, Fz=-1e4, Mt=1e3)


@pytest.fixture(scope="module")
def thesis_model(tmp_path_factory):
    """The example with the thesis's shear model (torsion only): the analytic Jacobian's solve."""
    from conftest import EXAMPLE

    text = EXAMPLE.read_text().replace("output_points: [0.91]", "output_points: [0.91]\n  shear_model: torsion-only")
    path = tmp_path_factory.mktemp("thesis") / "circular-beam.yaml"
    path.write_text(text)
    m = beamsense.Model.from_config(str(path))
    assert not m.shear_coupled
    return m


def test_predicted_std_matches_monte_carlo_of_the_batch(model):
    amplitude = 0.002  # small noise: the first-order prediction holds
    clean, _ = beamsense.simulate(model, load=LOAD)
    noisy, _ = beamsense.simulate(model, load=LOAD, noise=amplitude, frames=4000, seed=11)
    batch = model.reconstruct_batch(noisy)
    predicted = beamsense.predict_uncertainty(model, clean[0], beamsense.uniform_sigma(amplitude), relative=True)
    assert model.shear_coupled and not predicted["analytic"]  # the coupled solve: central differences
    for key in ("v", "w", "phi"):
        mc = batch[key].std(axis=0, ddof=1)
        np.testing.assert_allclose(predicted["std_" + key], mc, rtol=0.10, err_msg=key)
    cov = predicted["covariance"]
    p = model.n_points
    assert cov.shape == (3 * p, 3 * p)
    np.testing.assert_allclose(np.sqrt(np.diag(cov))[p:2 * p], predicted["std_w"], rtol=1e-12)


def test_per_channel_sigma_and_absolute_noise(thesis_model):
    model = thesis_model
    clean, _ = beamsense.simulate(model, load=LOAD)
    J = beamsense.shape_jacobian(model, clean[0])
    sigma = np.linspace(1e-7, 3e-7, model.n_channels)
    predicted = beamsense.predict_uncertainty(model, clean[0], sigma)
    np.testing.assert_allclose(predicted["std_v"], np.sqrt((J["v"] ** 2) @ sigma**2), rtol=1e-10)
    with pytest.raises(beamsense.InputError, match="sigma: 3 values"):
        beamsense.predict_uncertainty(model, clean[0], np.ones(3))


def test_jacobian_matches_central_differences_of_reconstruct(thesis_model, model):
    with pytest.raises(beamsense.InputError, match="torsion-only shear model"):
        beamsense.shape_jacobian(model, np.zeros(model.n_channels))
    model = thesis_model
    clean, _ = beamsense.simulate(model, load=LOAD)
    x = clean[0]
    J = beamsense.shape_jacobian(model, x)
    assert J["w"].shape == (model.n_points, model.n_channels)
    h = 1e-9
    for k in (0, 1, 4, 12, 24):
        dx = np.zeros_like(x)
        dx[k] = h
        plus, minus = model.reconstruct(x + dx), model.reconstruct(x - dx)
        for key in ("v", "w", "phi"):
            fd = (plus[key] - minus[key]) / (2 * h)
            np.testing.assert_allclose(J[key][:, k], fd, rtol=1e-4, atol=1e-6 * np.abs(J[key]).max())
    numeric = beamsense.numerical_shape_jacobian(model, x)
    np.testing.assert_allclose(numeric["w"], J["w"], rtol=1e-4, atol=1e-6 * np.abs(J["w"]).max())
    assert beamsense.uniform_sigma(0.03) == pytest.approx(0.03 / np.sqrt(3))
