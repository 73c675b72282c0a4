"""Mode sets against the closed-form shape functions of thesis eq. 3.1-3.5."""
import math

import numpy as np
import pytest

import beamsense

# Roots of cos k cosh k = -1 (standard tabulated values, e.g. Blevins, Formulas for natural frequency).
ROOTS = [1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349]


def bending(x, length, k, derivative):
    """Closed form of eq. 3.3-3.5 with n(l) = (-1)^(i+1) (the direct, unscaled formula)."""
    s = (math.cosh(k) + math.cos(k)) / (math.sinh(k) + math.sin(k))
    a = k / length
    z = a * x
    if derivative == 0:
        return 0.5 * (np.cosh(z) - np.cos(z) - s * (np.sinh(z) - np.sin(z)))
    if derivative == 1:
        return 0.5 * a * (np.sinh(z) + np.sin(z) - s * (np.cosh(z) - np.cos(z)))
    return 0.5 * a * a * (np.cosh(z) + np.cos(z) - s * (np.sinh(z) + np.sin(z)))


def test_cantilever_roots():
    for i, k in enumerate(ROOTS):
        assert beamsense.CantileverBendingModes.cantilever_root(i) == pytest.approx(k, rel=1e-10)
    modes = beamsense.CantileverBendingModes(0.91, 4)
    assert modes.eigenvalue(2) == pytest.approx(ROOTS[2], rel=1e-10)


@pytest.mark.parametrize("derivative", [0, 1, 2])
def test_bending_modes_match_closed_form(derivative):
    length = 0.91
    modes = beamsense.CantileverBendingModes(length, 4)
    xi = np.linspace(0.0, length, 23)
    table = modes.evaluate(xi, derivative)
    assert table.shape == (23, 4)
    for i, k in enumerate(ROOTS):
        np.testing.assert_allclose(table[:, i], bending(xi, length, k, derivative), rtol=1e-8, atol=1e-8 * (k / length) ** derivative)
    tip = modes.evaluate(length)
    assert tip.shape == (4,)
    np.testing.assert_allclose(tip, [1, -1, 1, -1], atol=1e-9)


def test_torsion_modes_match_closed_form():
    length = 2.0
    modes = beamsense.CantileverTorsionModes(length, 3)
    xi = np.linspace(0, length, 11)
    for i in range(3):
        c = (2 * (i + 1) - 1) * math.pi / (2 * length)
        np.testing.assert_allclose(modes.evaluate(xi, 0)[:, i], np.sin(c * xi), atol=1e-14)
        np.testing.assert_allclose(modes.evaluate(xi, 1)[:, i], c * np.cos(c * xi), atol=1e-13)
        np.testing.assert_allclose(modes.evaluate(xi, 2)[:, i], -c * c * np.sin(c * xi), atol=1e-12)
    assert len(modes) == modes.count == 3
    assert "torsion" in modes.describe()


def test_tabulated_modes_reproduce_a_cubic():
    xi = np.linspace(0.0, 1.0, 9)
    value = np.column_stack([xi**3, xi**2])  # a not-a-knot spline is exact for cubics
    modes = beamsense.TabulatedModes(xi, value, frequencies_hz=[3.0, 7.0], name="fe")
    x = np.array([0.13, 0.5, 0.77])
    np.testing.assert_allclose(modes.evaluate(x, 0), np.column_stack([x**3, x**2]), atol=1e-12)
    np.testing.assert_allclose(modes.evaluate(x, 1), np.column_stack([3 * x**2, 2 * x]), atol=1e-10)
    np.testing.assert_allclose(modes.evaluate(x, 2), np.column_stack([6 * x, 2 + 0 * x]), atol=1e-8)
    assert modes.frequencies_hz == [3.0, 7.0]
    with pytest.raises(beamsense.InputError):
        beamsense.TabulatedModes(xi[:3], value[:3])  # fewer than 4 points


def test_bad_derivative_and_xi():
    modes = beamsense.CantileverTorsionModes(1.0, 2)
    with pytest.raises(beamsense.InputError, match="derivative 3"):
        modes.evaluate(0.5, 3)
    with pytest.raises(beamsense.InputError, match="xi"):
        modes.evaluate("abc")


def test_model_modes_are_the_configs(model5):
    model = model5
    m = model.modes
    assert m.chordwise.count == m.flapwise.count == m.torsion.count == 5
    xi = model.points[: model.n_stations]
    np.testing.assert_allclose(model.Nv, np.column_stack([bending(xi, 0.91, beamsense.CantileverBendingModes.cantilever_root(i), 2) for i in range(5)]), rtol=1e-8)
