"""Cross-section analysis (SectionAnalysis, the shapes, the mesher) against closed forms written
here, independently of the C++ code: Saint-Venant torsion of the circle, tube, square (series)
and ellipse, the parabolic flexural shear of a slender rectangle, energy shear coefficients;
then the mesh arrays, the vectorised fields and the errors."""
import gc
import math

import numpy as np
import pytest

import beamsense


def rel(value, reference):
    return abs(value - reference) / abs(reference)


def saint_venant_rectangle_J(b, t, terms=200):
    """J of a b x t rectangle (b >= t), Timoshenko & Goodier sec. 109:
    J = b t^3 / 3 [1 - 192 t / (pi^5 b) sum_{n odd} tanh(n pi b / (2 t)) / n^5]."""
    b, t = max(b, t), min(b, t)
    s = sum(math.tanh(n * math.pi * b / (2 * t)) / n**5 for n in range(1, 2 * terms, 2))
    return b * t**3 / 3 * (1 - 192 * t / (math.pi**5 * b) * s)


def ellipse(a, b, n=400):
    th = 2 * np.pi * np.arange(n) / n
    return np.column_stack([a * np.cos(th), b * np.sin(th)])


# ---- torsion ------------------------------------------------------------------------------------


def test_circle_torsion_constant_and_geometry():
    d = 0.0725
    s = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=d))
    assert rel(s.torsion_constant(), math.pi * d**4 / 32) < 5e-3
    assert rel(s.area(), math.pi * d**2 / 4) < 1e-4
    np.testing.assert_allclose(s.centroid(), [0.0, 0.0], atol=1e-12)
    I = s.second_moments_centroid()
    assert I.shape == (2, 2)
    assert rel(I[0, 0], math.pi * d**4 / 64) < 1e-4 and rel(I[1, 1], math.pi * d**4 / 64) < 1e-4
    assert abs(I[0, 1]) < 1e-9 * d**4


def test_thin_tube_torsion_constant():
    D, t = 0.1, 0.0025
    d = D - 2 * t
    s = beamsense.SectionAnalysis(beamsense.HollowCircleShape(outer_diameter=D, inner_diameter=d), mesh_size=t / 2)
    assert rel(s.torsion_constant(), math.pi * (D**4 - d**4) / 32) < 5e-3
    assert rel(s.area(), math.pi * (D**2 - d**2) / 4) < 1e-4


def test_square_torsion_constant_against_the_saint_venant_series():
    a = 0.02
    assert saint_venant_rectangle_J(a, a) / a**4 == pytest.approx(0.140577, abs=1e-6)  # the series itself
    s = beamsense.SectionAnalysis(beamsense.RectangleShape(width=a, thickness=a))  # default mesh a/8
    assert rel(s.torsion_constant(), 0.140577 * a**4) < 5e-3


def test_rectangle_torsion_constant_and_properties_record():
    b, t = 0.05, 0.01
    s = beamsense.SectionAnalysis(beamsense.RectangleShape(width=b, thickness=t), mesh_size=t / 8)
    assert rel(s.torsion_constant(), saint_venant_rectangle_J(b, t)) < 5e-3
    p = s.properties()
    assert isinstance(p, beamsense.SectionProperties)
    assert p.area == pytest.approx(b * t, rel=1e-12)
    assert p.second_moment_eta == pytest.approx(t * b**3 / 12, rel=1e-10)
    assert p.second_moment_zeta == pytest.approx(b * t**3 / 12, rel=1e-10)
    assert p.torsion_constant == s.torsion_constant()
    assert p.shear_coefficient_eta == s.shear_coefficients()[0]


def test_g_at_the_surface_of_a_circle_is_the_radius():
    d = 0.05
    R = d / 2
    s = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=d), poisson_ratio=0.3)
    for angle in (0.0, 0.4, 1.3, 2.5, 4.0, 5.8):
        eta, zeta = R * math.cos(angle), R * math.sin(angle)
        c = s.surface_coefficients(eta, zeta, -math.sin(angle), math.cos(angle), shear_modulus=26.9e9)
        assert isinstance(c, beamsense.SurfaceCoefficients)
        assert c.g == pytest.approx(R, rel=1e-6)
        assert c.eta_centroid == pytest.approx(eta, abs=1e-12)
        assert c.zeta_centroid == pytest.approx(zeta, abs=1e-12)
        # the clockwise tangent: the opposite sign; the tangent is normalised
        assert s.surface_coefficients(eta, zeta, 3 * math.sin(angle), -3 * math.cos(angle), 26.9e9).g == pytest.approx(
            -R, rel=1e-6)
    # a sensor point of the beam model (CircleSection.at_angle: counter-clockwise tangent)
    point = beamsense.CircleSection(d).at_angle(0.7)
    assert s.surface_coefficients(point, shear_modulus=26.9e9).g == pytest.approx(R, rel=1e-6)


def test_ellipse_polygon_warping_and_torsion_constant():
    # Saint-Venant: J = pi a^3 b^3 / (a^2 + b^2), w = -(a^2 - b^2)/(a^2 + b^2) eta zeta.
    a, b = 0.04, 0.02
    s = beamsense.SectionAnalysis(beamsense.PolygonShape(outer=ellipse(a, b)), mesh_size=b / 10)
    assert rel(s.torsion_constant(), math.pi * a**3 * b**3 / (a**2 + b**2)) < 5e-3
    k = (a**2 - b**2) / (a**2 + b**2)
    eta = np.array([0.5 * a, -0.3 * a, 0.1 * a])
    zeta = np.array([0.4 * b, 0.5 * b, -0.7 * b])
    f = s.fields(eta, zeta)
    np.testing.assert_allclose(f["warping"], -k * eta * zeta, atol=2e-3 * a * b)
    # gamma = grad w + (-zeta, eta) with grad w = (-k zeta, -k eta)
    np.testing.assert_allclose(f["torsion_shear_strain"][:, 0], -(1 + k) * zeta, atol=2e-3 * a)
    np.testing.assert_allclose(f["torsion_shear_strain"][:, 1], (1 - k) * eta, atol=2e-3 * a)
    # Gamma = int w^2 dA = k^2 int eta^2 zeta^2 dA = k^2 pi a^3 b^3 / 24
    assert rel(s.warping_constant(), k**2 * math.pi * a**3 * b**3 / 24) < 5e-3


# ---- shear centre -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "shape",
    [
        beamsense.CircleShape(diameter=0.05),
        beamsense.HollowCircleShape(outer_diameter=0.1, inner_diameter=0.06),
        beamsense.RectangleShape(width=0.06, thickness=0.02),
        beamsense.BoxShape(width=0.1, height=0.06, side_wall=0.004, flange_wall=0.003),
    ],
    ids=repr,
)
def test_shear_centre_of_a_doubly_symmetric_section_is_at_the_origin(shape):
    s = beamsense.SectionAnalysis(shape, poisson_ratio=0.3)
    size = math.sqrt(s.area())
    np.testing.assert_allclose(s.shear_centre(), [0.0, 0.0], atol=1e-9 * size)
    np.testing.assert_allclose(s.flexural_centre(), [0.0, 0.0], atol=1e-9 * size)
    np.testing.assert_allclose(s.centroid(), [0.0, 0.0], atol=1e-12 * size)


def test_shear_centre_of_a_symmetric_airfoil_is_on_the_chord():
    s = beamsense.SectionAnalysis(beamsense.NacaShape(code="0012", chord=0.5, elastic_axis=0.25))
    assert abs(s.shear_centre()[1]) < 1e-9 * 0.5
    assert abs(s.centroid()[1]) < 1e-12


def test_shear_centre_of_an_i_beam_polygon_is_at_the_origin():
    # Doubly symmetric polygon (Delaunay mesh, not itself symmetric): at the origin to 1e-3 of the size.
    h, b, tw, tf = 0.1, 0.06, 0.006, 0.008
    outer = [(-b / 2, -h / 2), (b / 2, -h / 2), (b / 2, -h / 2 + tf), (tw / 2, -h / 2 + tf), (tw / 2, h / 2 - tf),
             (b / 2, h / 2 - tf), (b / 2, h / 2), (-b / 2, h / 2), (-b / 2, h / 2 - tf), (-tw / 2, h / 2 - tf),
             (-tw / 2, -h / 2 + tf), (-b / 2, -h / 2 + tf)]
    s = beamsense.SectionAnalysis(beamsense.PolygonShape(outer=outer), mesh_size=tw / 3)
    assert rel(s.area(), 2 * b * tf + (h - 2 * tf) * tw) < 1e-9
    np.testing.assert_allclose(s.shear_centre(), [0.0, 0.0], atol=1e-3 * h)


# ---- flexure ------------------------------------------------------------------------------------


def test_flexural_shear_at_the_neutral_axis_of_a_slender_rectangle():
    # Narrow rectangle, width b along eta, depth d along zeta, unit V along +zeta, nu = 0:
    # tau_xi_zeta = 3 V / (2 A) at zeta = 0, 0 at zeta = +-d/2 (the parabola of beam theory).
    b, d, G = 0.01, 0.05, 26.9e9
    A = b * d
    s = beamsense.SectionAnalysis(beamsense.RectangleShape(width=b, thickness=d), poisson_ratio=0.0, mesh_size=b / 8)
    tau = s.shear_stress(0.0, 0.0, along_zeta=True)
    assert tau.shape == (2,)
    assert rel(tau[1], 1.5 / A) < 2e-2
    assert abs(tau[0]) < 1e-3 * 1.5 / A
    assert abs(s.shear_stress(0.0, d / 2, along_zeta=True)[1]) < 1e-2 * 1.5 / A
    # the parabola across the depth, through fields
    zeta = np.linspace(-0.45 * d, 0.45 * d, 9)
    f = s.fields(0.0, zeta)
    np.testing.assert_allclose(f["shear_stress_zeta"][:, 1], 1.5 / A * (1 - (2 * zeta / d) ** 2), atol=2e-2 * 1.5 / A)
    # on the side surface, along the tangent +zeta: h_zeta = tau / G
    c = s.surface_coefficients(b / 2, 0.0, 0.0, 1.0, shear_modulus=G)
    assert rel(c.h_zeta * G, 1.5 / A) < 2e-2
    # the unit force's resultant is 1 N: the integral of tau_zeta over the depth of the parabola
    assert np.trapz(1.5 / A * (1 - (2 * np.linspace(-d / 2, d / 2, 201) / d) ** 2), dx=d / 200) * b == pytest.approx(1.0, rel=1e-4)


def test_shear_coefficients_of_a_rectangle_and_a_circle_at_nu_zero():
    r = beamsense.SectionAnalysis(beamsense.RectangleShape(width=0.02, thickness=0.05), poisson_ratio=0.0,
                                  mesh_size=0.0025)
    k = r.shear_coefficients()
    assert k.shape == (2,)
    assert rel(k[0], 5 / 6) < 5e-3 and rel(k[1], 5 / 6) < 5e-3
    c = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=0.05), poisson_ratio=0.0)
    assert rel(c.shear_coefficients()[0], 6 / 7) < 5e-3
    F = c.shear_compliance()
    assert F.shape == (2, 2) and abs(F[0, 1]) < 1e-9 * F[0, 0]
    # k = (F^-1)_00 / A by definition
    assert c.shear_coefficients()[0] == pytest.approx(np.linalg.inv(F)[0, 0] / c.area(), rel=1e-12)


def test_principal_axes_of_a_turned_rectangle():
    W, T, a = 0.06, 0.02, 0.5
    corners = np.array([(-W / 2, -T / 2), (W / 2, -T / 2), (W / 2, T / 2), (-W / 2, T / 2)])
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    s = beamsense.SectionAnalysis(beamsense.PolygonShape(outer=corners @ rot.T + [0.01, 0.0]), mesh_size=T / 6)
    p = s.principal_axes()
    assert p.angle == pytest.approx(a, abs=1e-10)
    assert p.moment_1 == pytest.approx(T * W**3 / 12, rel=1e-10)
    assert p.moment_2 == pytest.approx(W * T**3 / 12, rel=1e-10)
    c = s.surface_coefficients(0.01 + W / 2 * math.cos(a), W / 2 * math.sin(a), -math.sin(a), math.cos(a), 1.0)
    assert c.principal_1 == pytest.approx(W / 2, abs=1e-12)
    assert c.principal_2 == pytest.approx(0.0, abs=1e-12)


# ---- the sections of the beam model ---------------------------------------------------------------


def test_existing_sections_are_analysed():
    d = 0.0725
    circle = beamsense.CircleSection(d)
    assert isinstance(beamsense.shape_of(circle), beamsense.CircleShape)
    assert beamsense.shape_of(circle).diameter == d
    for s in (beamsense.SectionAnalysis(circle), beamsense.analyse_section(circle, poisson_ratio=0.0)):
        assert rel(s.torsion_constant(), math.pi * d**4 / 32) < 5e-3
    assert beamsense.analyse_section(circle, poisson_ratio=0.0).poisson_ratio == 0.0
    rect = beamsense.RectangleSection(0.05, 0.01)
    shape = beamsense.shape_of(rect)
    assert isinstance(shape, beamsense.RectangleShape) and (shape.width, shape.thickness) == (0.05, 0.01)
    options = beamsense.SectionAnalysisOptions(poisson_ratio=0.3, mesh=beamsense.MeshOptions(size=0.01 / 8))
    assert rel(beamsense.analyse_section(rect, options).torsion_constant(), saint_venant_rectangle_J(0.05, 0.01)) < 5e-3
    naca = beamsense.NacaSection("0012", 0.5, 0.3)
    shape = beamsense.shape_of(naca)
    assert isinstance(shape, beamsense.NacaShape)
    assert (shape.code, shape.chord, shape.elastic_axis) == ("0012", 0.5, 0.3)
    assert rel(beamsense.SectionAnalysis(naca).area(), naca.properties(0.3).area) < 1e-3


def test_options_and_keywords():
    shape = beamsense.RectangleShape(width=0.04, thickness=0.02)
    options = beamsense.SectionAnalysisOptions(poisson_ratio=0.25, mesh=beamsense.MeshOptions(size=0.005, min_layers=3))
    s = beamsense.SectionAnalysis(shape, options)
    assert s.poisson_ratio == 0.25
    n = s.mesh.n_elements
    # keywords override the options' fields
    s2 = beamsense.SectionAnalysis(shape, options, poisson_ratio=0.1, mesh_size=0.0025)
    assert s2.poisson_ratio == 0.1 and s2.mesh.n_elements > n
    assert beamsense.mesh_section(shape, beamsense.MeshOptions(size=0.005)).n_elements == n
    assert beamsense.mesh_section(shape, size=0.0025).n_elements == s2.mesh.n_elements
    assert beamsense.default_mesh_size(shape) == pytest.approx(0.02 / 16)
    assert "RectangleShape(width=0.04, thickness=0.02)" == repr(shape)


# ---- mesh arrays --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "shape",
    [
        beamsense.CircleShape(diameter=0.05),
        beamsense.HollowCircleShape(outer_diameter=0.1, inner_diameter=0.08),
        beamsense.RectangleShape(width=0.05, thickness=0.01),
        beamsense.BoxShape(width=0.1, height=0.06, side_wall=0.004, flange_wall=0.004),
        beamsense.NacaShape(code="2412", chord=0.3),
        beamsense.PolygonShape(outer=[(0, 0), (0.04, 0), (0.04, 0.03), (0, 0.03)],
                               holes=[[(0.01, 0.01), (0.02, 0.01), (0.02, 0.02), (0.01, 0.02)]]),
    ],
    ids=lambda s: type(s).__name__,
)
def test_mesh_arrays_have_consistent_shapes_and_indices(shape):
    mesh = beamsense.mesh_section(shape)
    nodes, elements, edges = mesh.nodes, mesh.elements, mesh.boundary_edges
    assert nodes.dtype == np.float64 and nodes.ndim == 2 and nodes.shape[1] == 2
    assert elements.ndim == 2 and elements.shape[1] == 6 and np.issubdtype(elements.dtype, np.integer)
    assert edges.ndim == 2 and edges.shape[1] == 3 and np.issubdtype(edges.dtype, np.integer)
    assert (mesh.n_nodes, mesh.n_elements) == (nodes.shape[0], elements.shape[0])
    assert elements.shape[0] > 0 and edges.shape[0] > 0
    for index in (elements, edges):
        assert index.min() >= 0 and index.max() < nodes.shape[0]
    assert np.array_equal(np.unique(elements), np.arange(nodes.shape[0])), "every node belongs to an element"
    assert all(len(set(row)) == 6 for row in elements.tolist()), "six distinct nodes per element"
    # corners counter-clockwise: positive area of every corner triangle
    p0, p1, p2 = (nodes[elements[:, k]] for k in range(3))
    cross = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    assert (cross > 0).all()
    # mid-side nodes between the quarter points of their edges (the limit of a regular element;
    # the airfoil's cosine-spaced nose comes close to it), at the middle for straight sides
    straight = isinstance(shape, (beamsense.RectangleShape, beamsense.BoxShape, beamsense.PolygonShape))
    for mid, (i, j) in zip((3, 4, 5), ((0, 1), (1, 2), (2, 0))):
        half = np.linalg.norm(nodes[elements[:, j]] - nodes[elements[:, i]], axis=1) / 2
        off = np.linalg.norm(nodes[elements[:, mid]] - (nodes[elements[:, i]] + nodes[elements[:, j]]) / 2, axis=1)
        assert (off < 0.5 * half).all()
        if straight:
            assert (off < 1e-12 * half.max()).all()
    # the boundary edges' mid-side node is one of the element's, and the corners are distinct
    assert (edges[:, 0] != edges[:, 1]).all()
    # the 4-triangle split covers the corner triangles' area, counter-clockwise too
    tri = mesh.linear_triangles()
    assert tri.shape == (4 * elements.shape[0], 3)
    q0, q1, q2 = (nodes[tri[:, k]] for k in range(3))
    sub = 0.5 * ((q1[:, 0] - q0[:, 0]) * (q2[:, 1] - q0[:, 1]) - (q1[:, 1] - q0[:, 1]) * (q2[:, 0] - q0[:, 0]))
    assert (sub > 0).all()
    assert sub.sum() == pytest.approx(mesh.area(), rel=2e-2)
    assert 0 < mesh.min_quality() <= 1
    # read-only views
    with pytest.raises(ValueError):
        nodes[0, 0] = 1.0
    with pytest.raises(ValueError):
        elements[0, 0] = 0


def test_rectangle_mesh_area_and_outline():
    W, T = 0.05, 0.01
    mesh = beamsense.mesh_section(beamsense.RectangleShape(width=W, thickness=T), size=T / 4)
    assert mesh.area() == pytest.approx(W * T, rel=1e-12)
    nodes = mesh.nodes
    assert nodes[:, 0].min() == pytest.approx(-W / 2) and nodes[:, 0].max() == pytest.approx(W / 2)
    assert nodes[:, 1].min() == pytest.approx(-T / 2) and nodes[:, 1].max() == pytest.approx(T / 2)
    # boundary edges: their corners on the outline, total length the perimeter
    edges = mesh.boundary_edges
    on_outline = (np.isclose(np.abs(nodes[edges[:, :2], 0]), W / 2) | np.isclose(np.abs(nodes[edges[:, :2], 1]), T / 2))
    assert on_outline.all()
    length = np.linalg.norm(nodes[edges[:, 1]] - nodes[edges[:, 0]], axis=1).sum()
    assert length == pytest.approx(2 * (W + T), rel=1e-12)


def test_mesh_views_keep_the_analysis_alive():
    s = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=0.05))
    expected = np.array(s.mesh.nodes)
    nodes, elements = s.mesh.nodes, s.mesh.elements
    del s
    gc.collect()
    np.testing.assert_array_equal(nodes, expected)
    assert elements.max() == expected.shape[0] - 1


def test_an_own_mesh_is_analysed():
    shape = beamsense.RectangleShape(width=0.03, thickness=0.01)
    s = beamsense.SectionAnalysis(shape, poisson_ratio=0.0)
    mesh = beamsense.SectionMesh(nodes=s.mesh.nodes, elements=s.mesh.elements.astype(np.int64))
    again = beamsense.SectionAnalysis(mesh, poisson_ratio=0.0)
    assert again.torsion_constant() == pytest.approx(s.torsion_constant(), rel=1e-12)
    assert again.mesh.boundary_edges.shape == (0, 3)
    bad = np.array(s.mesh.elements)
    bad[0, 0] = s.mesh.n_nodes
    with pytest.raises(beamsense.InputError, match="SectionMesh elements: row 0 node"):
        beamsense.SectionMesh(s.mesh.nodes, bad)
    clockwise = np.array(s.mesh.elements)[:, [0, 2, 1, 5, 4, 3]]
    with pytest.raises(beamsense.InputError, match="non-positive Jacobian"):
        beamsense.SectionAnalysis(beamsense.SectionMesh(s.mesh.nodes, clockwise))
    with pytest.raises(beamsense.InputError, match="mesh options"):
        beamsense.SectionAnalysis(mesh, mesh_size=0.001)
    with pytest.raises(beamsense.InputError, match=r"SectionMesh elements: shape \(3, 5\)"):
        beamsense.SectionMesh(s.mesh.nodes, np.zeros((3, 5), dtype=int))


# ---- fields -------------------------------------------------------------------------------------


def test_fields_broadcast_and_match_the_point_calls():
    s = beamsense.SectionAnalysis(beamsense.RectangleShape(width=0.04, thickness=0.02), poisson_ratio=0.3)
    eta, zeta = np.meshgrid(np.linspace(-0.019, 0.019, 7), np.linspace(-0.009, 0.009, 5))
    f = s.fields(eta, zeta)
    assert f["warping"].shape == (5, 7) and f["inside"].all()
    for key in ("torsion_shear_strain", "shear_stress_eta", "shear_stress_zeta"):
        assert f[key].shape == (5, 7, 2)
    for i, j in ((0, 0), (2, 3), (4, 6), (1, 5)):
        y, z = eta[i, j], zeta[i, j]
        assert f["warping"][i, j] == s.warping(y, z)
        np.testing.assert_array_equal(f["torsion_shear_strain"][i, j], s.torsion_shear_strain(y, z))
        np.testing.assert_array_equal(f["shear_stress_eta"][i, j], s.shear_stress(y, z, along_zeta=False))
        np.testing.assert_array_equal(f["shear_stress_zeta"][i, j], s.shear_stress(y, z, along_zeta=True))
    # broadcasting a row against a column gives the same grid; a scalar gives 0-d arrays
    g = s.fields(eta[0], zeta[:, :1])
    np.testing.assert_array_equal(g["warping"], f["warping"])
    assert s.fields(0.01, 0.005)["warping"].shape == ()
    # at the mesh nodes (for tricontourf)
    nodes = s.mesh.nodes
    assert s.fields(nodes[:, 0], nodes[:, 1])["warping"].shape == (s.mesh.n_nodes,)


def test_fields_of_a_circle_are_the_rigid_rotation():
    # Solid circle: no warping, gamma = (-zeta, eta) per unit twist rate.
    R = 0.025
    s = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=2 * R))
    r, th = np.meshgrid(np.linspace(0, 0.99 * R, 6), np.linspace(0, 2 * np.pi, 13))
    eta, zeta = r * np.cos(th), r * np.sin(th)
    f = s.fields(eta, zeta)
    np.testing.assert_allclose(f["warping"], 0.0, atol=1e-9 * R**2)
    np.testing.assert_allclose(f["torsion_shear_strain"][..., 0], -zeta, atol=1e-9 * R)
    np.testing.assert_allclose(f["torsion_shear_strain"][..., 1], eta, atol=1e-9 * R)


def test_fields_outside_the_section():
    s = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=0.1))
    eta = np.array([0.0, 0.2, 0.01, np.nan])
    zeta = np.zeros(4)
    with pytest.raises(beamsense.InputError, match=r"fields: point 1: section point \(0.2, 0\) m is not in the section"):
        s.fields(eta, zeta)
    f = s.fields(eta, zeta, outside="nan")
    assert f["inside"].tolist() == [True, False, True, False]
    assert np.isnan(f["warping"][[1, 3]]).all() and np.isfinite(f["warping"][[0, 2]]).all()
    assert np.isnan(f["shear_stress_zeta"][1]).all() and np.isfinite(f["shear_stress_zeta"][2]).all()
    with pytest.raises(beamsense.InputError, match="outside = 'skip': expected 'raise' or 'nan'"):
        s.fields(eta, zeta, outside="skip")
    with pytest.raises(ValueError):  # NumPy: shapes that do not broadcast
        s.fields(np.zeros(3), np.zeros(4))


# ---- bad input ----------------------------------------------------------------------------------


def test_negative_diameter_is_an_input_error_naming_it():
    shape = beamsense.CircleShape(diameter=-0.05)  # plain data: checked when meshed
    with pytest.raises(beamsense.InputError, match=r"circle diameter = -0.05: expected a finite value > 0"):
        beamsense.SectionAnalysis(shape)
    with pytest.raises(beamsense.InputError, match="circle diameter"):
        beamsense.mesh_section(shape)
    with pytest.raises(beamsense.InputError, match="diameter"):
        beamsense.CircleSection(-0.05)  # the beam model's section refuses at construction
    with pytest.raises(beamsense.InputError, match="hollow circle inner diameter = 0.1"):
        beamsense.SectionAnalysis(beamsense.HollowCircleShape(outer_diameter=0.1, inner_diameter=0.1))
    with pytest.raises(beamsense.InputError, match="rectangle thickness"):
        beamsense.SectionAnalysis(beamsense.RectangleShape(width=0.1, thickness=0.0))
    with pytest.raises(beamsense.InputError, match="2 side_wall < width"):
        beamsense.SectionAnalysis(beamsense.BoxShape(width=0.1, height=0.1, side_wall=0.06, flange_wall=0.01))
    with pytest.raises(beamsense.InputError, match="12x4"):
        beamsense.SectionAnalysis(beamsense.NacaShape(code="12x4", chord=1.0))


def test_self_intersecting_polygon_is_an_input_error_naming_the_edges():
    bowtie = beamsense.PolygonShape(outer=[(0, 0), (2, 0), (0, 1), (1, 1)])  # edges 1-2 and 3-0 cross
    with pytest.raises(beamsense.InputError, match=r"polygon outer boundary: edges \d-\d and \d-\d intersect"):
        beamsense.validate_polygon(bowtie)
    with pytest.raises(beamsense.InputError, match="intersect: expected a simple"):
        beamsense.SectionAnalysis(bowtie)
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with pytest.raises(beamsense.InputError, match="hole 0: vertex 0 .* is outside the outer boundary"):
        beamsense.SectionAnalysis(beamsense.PolygonShape(square, holes=[[(2, 2), (3, 2), (3, 3)]]))
    with pytest.raises(beamsense.InputError, match="expected at least 3"):
        beamsense.SectionAnalysis(beamsense.PolygonShape(outer=[(0, 0), (1, 0)]))
    with pytest.raises(beamsense.InputError, match=r"PolygonShape outer: shape \(4, 3\): expected an \(n x 2\) array"):
        beamsense.PolygonShape(outer=np.zeros((4, 3)))
    with pytest.raises(beamsense.InputError, match="PolygonShape hole 1: shape"):
        beamsense.PolygonShape(square, holes=[[(0.2, 0.2), (0.4, 0.2), (0.3, 0.4)], [1, 2, 3]])


def test_point_outside_the_section_is_an_input_error_naming_the_point():
    s = beamsense.SectionAnalysis(beamsense.CircleShape(diameter=0.1))
    for call in (lambda: s.warping(0.2, 0.0), lambda: s.torsion_shear_strain(0.2, 0.0),
                 lambda: s.shear_stress(0.2, 0.0), lambda: s.surface_coefficients(0.2, 0.0, 0.0, 1.0, 1e9)):
        with pytest.raises(beamsense.InputError, match=r"section point \(0.2, 0\) m is not in the section"):
            call()
    with pytest.raises(beamsense.InputError, match="non-zero direction"):
        s.surface_coefficients(0.05, 0.0, 0.0, 0.0, 1e9)
    with pytest.raises(beamsense.InputError, match="shear modulus = 0"):
        s.surface_coefficients(0.05, 0.0, 0.0, 1.0, 0.0)


def test_bad_options_and_arguments():
    circle = beamsense.CircleShape(diameter=0.1)
    with pytest.raises(beamsense.InputError, match=r"Poisson ratio = 0.5: expected a value in \(-1, 0.5\)"):
        beamsense.SectionAnalysis(circle, poisson_ratio=0.5)
    with pytest.raises(beamsense.InputError, match="mesh size = -1"):
        beamsense.SectionAnalysis(circle, mesh_size=-1.0)
    with pytest.raises(beamsense.InputError, match="mesh min_layers = 0"):
        beamsense.mesh_section(circle, min_layers=0)
    # outline_points matters only for sections without an exact shape (none is bound yet)
    assert isinstance(beamsense.shape_of(beamsense.CircleSection(0.1), outline_points=2), beamsense.CircleShape)
    with pytest.raises(TypeError, match="SectionAnalysis: shape: expected a CircleShape"):
        beamsense.SectionAnalysis("circle")


# ---- the beam model's sections with analysed coefficients ----------------------------------

def test_analysed_polygon_square_against_saint_venant():
    square = beamsense.PolygonSection([(0.01, -0.01), (0.01, 0.01), (-0.01, 0.01), (-0.01, -0.01)])
    with pytest.raises(beamsense.InputError, match="no closed-form torsion constant"):
        square.properties(0.3)
    analysed = beamsense.AnalysedSection(square, poisson_ratio=0.3, mesh_size=0.001)
    assert analysed.type == "polygon" and analysed.geometry.area == pytest.approx(4e-4, rel=1e-15)
    assert rel(analysed.properties(0.3).torsion_constant, saint_venant_rectangle_J(0.02, 0.02)) < 5e-3
    # g at the middle of a side against the rectangle's series (an independent closed form).
    series = beamsense.RectangleSection(0.02, 0.02)
    g = analysed.torsion_coefficient(0.01, 0.0, 0.0, 1.0)
    assert rel(g, series.torsion_coefficient(0.01, 0.0, 0.0, 1.0)) < 1e-2


def test_hollow_circle_walls_and_its_analysis():
    tube = beamsense.HollowCircleSection(0.1, 0.08)
    outer, inner = tube.at_angle(0.3), tube.at_angle(0.3, "inner")
    assert outer.g == pytest.approx(0.05, rel=1e-12) and inner.g == pytest.approx(-0.04, rel=1e-12)
    J = math.pi * (0.1**4 - 0.08**4) / 32
    assert tube.properties(0.3).torsion_constant == pytest.approx(J, rel=1e-14)
    analysed = beamsense.AnalysedSection(tube)
    assert rel(analysed.properties(0.3).torsion_constant, J) < 1e-4
    p = analysed.at_arc(0.0)  # the outer wall, g from the analysis
    assert p.g == pytest.approx(0.05, rel=1e-6)
    with pytest.raises(beamsense.InputError, match="inner diameter"):
        beamsense.HollowCircleSection(0.1, 0.1)


def test_box_closed_form_is_bredt():
    box = beamsense.BoxSection(0.1, 0.06, 0.001, 0.001)
    a, b = 0.099, 0.059
    J = 4 * (a * b) ** 2 / (2 * a / 0.001 + 2 * b / 0.001)
    assert box.properties(0.3).torsion_constant == pytest.approx(J, rel=1e-14)
    assert box.on_side("top").g == pytest.approx(J / (2 * a * b * 0.001), rel=1e-14)


def test_shape_of_maps_every_section_of_geometry_to_its_exact_shape():
    tube = beamsense.shape_of(beamsense.HollowCircleSection(0.1, 0.08))
    assert isinstance(tube, beamsense.HollowCircleShape)
    assert (tube.outer_diameter, tube.inner_diameter) == (0.1, 0.08)
    box = beamsense.shape_of(beamsense.BoxSection(0.1, 0.06, 0.002, 0.001))
    assert isinstance(box, beamsense.BoxShape)
    assert (box.width, box.height, box.side_wall, box.flange_wall) == (0.1, 0.06, 0.002, 0.001)
    corners = [(0.01, -0.01), (0.01, 0.01), (-0.01, 0.01), (-0.01, -0.01)]
    polygon = beamsense.shape_of(beamsense.PolygonSection(corners))
    assert isinstance(polygon, beamsense.PolygonShape)  # its own vertices, not an outline of 400
    assert len(polygon.outer) == 4


def test_classical_shear_coefficients_ignore_poisson():
    wide = beamsense.SectionAnalysis(beamsense.RectangleShape(width=0.1, thickness=0.01), poisson_ratio=0.3,
                                     mesh_size=0.00125)
    assert wide.shear_coefficients()[1] < 0.3  # the anticlastic stresses of nu > 0
    assert rel(wide.classical_shear_coefficients()[1], 5 / 6) < 5e-3
