"""The C API from Python's ctypes, written against include/beamsense/beamsense.h only (the
prototypes below transcribe it; the status codes are read from the header itself).

On the default case (examples/circular-beam.yaml, the README's main job: the large load
case 2, and a noisy 20-frame variant) the shapes from beamsense_solve equal those of
`beamsense reconstruct` to 1e-12 relative, and so does the file of examples/c/reconstruct.c.

Environment (set by tests/capi/CMakeLists.txt): BEAMSENSE_C_LIBRARY (libbeamsense_c.so),
BEAMSENSE_CLI (build/bin/beamsense), BEAMSENSE_C_EXAMPLE (build/bin/reconstruct_c).
Run from the source tree: python3 -m pytest tests/capi/test_capi_ctypes.py
"""
import csv
import ctypes
import math
import os
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
HEADER = ROOT / "include" / "beamsense" / "beamsense.h"
CONFIG = ROOT / "examples" / "circular-beam.yaml"
REL = 1e-12


def header_constants():
    """BEAMSENSE_... = N from the header's enum."""
    text = HEADER.read_text()
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"\b(BEAMSENSE_[A-Z_]+) = (\d+)", text)}


C = header_constants()


class Summary(ctypes.Structure):
    _fields_ = [
        ("status", ctypes.c_int),
        ("bad_channel", ctypes.c_int),
        ("torsion_residual", ctypes.c_double),
        ("axial_residual", ctypes.c_double),
        ("curvature_residual", ctypes.c_double),
    ]


def load_library():
    path = os.environ.get("BEAMSENSE_C_LIBRARY")
    if not path:
        pytest.skip("BEAMSENSE_C_LIBRARY is not set (run through ctest)")
    lib = ctypes.CDLL(path)
    P, c_int, c_size, c_char_p, c_double = ctypes.c_void_p, ctypes.c_int, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_double
    dp = ctypes.POINTER(c_double)
    protos = {
        "beamsense_version": (c_char_p, []),
        "beamsense_version_number": (c_int, []),
        "beamsense_status_string": (c_char_p, [c_int]),
        "beamsense_model_create_from_file": (c_int, [c_char_p, ctypes.POINTER(P), c_char_p, c_size]),
        "beamsense_model_create_from_string": (c_int, [c_char_p, ctypes.POINTER(P), c_char_p, c_size]),
        "beamsense_model_destroy": (None, [P]),
        "beamsense_model_error": (c_size, [P, c_char_p, c_size]),
        "beamsense_model_channel_count": (c_int, [P, ctypes.POINTER(c_size)]),
        "beamsense_model_channel_name": (c_int, [P, c_size, c_char_p, c_size]),
        "beamsense_model_point_count": (c_int, [P, ctypes.POINTER(c_size)]),
        "beamsense_model_points": (c_int, [P, dp, c_size]),
        "beamsense_workspace_create": (c_int, [P, ctypes.POINTER(P)]),
        "beamsense_workspace_destroy": (None, [P]),
        "beamsense_workspace_error": (c_char_p, [P]),
        "beamsense_solve": (c_int, [P, P, dp, c_size, c_double, dp, dp, dp, c_size, ctypes.POINTER(Summary)]),
    }
    for name, (restype, argtypes) in protos.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = restype, argtypes
    return lib


class Beamsense:
    """A model and one workspace, with the shape arrays of one frame."""

    def __init__(self, lib, config):
        self.lib = lib
        self.model = ctypes.c_void_p()
        error = ctypes.create_string_buffer(1024)
        rc = lib.beamsense_model_create_from_file(str(config).encode(), ctypes.byref(self.model), error, len(error))
        assert rc == C["BEAMSENSE_OK"], error.value.decode()
        self.ws = ctypes.c_void_p()
        assert lib.beamsense_workspace_create(self.model, ctypes.byref(self.ws)) == C["BEAMSENSE_OK"]
        n = ctypes.c_size_t()
        assert lib.beamsense_model_channel_count(self.model, ctypes.byref(n)) == 0
        self.n_channels = n.value
        assert lib.beamsense_model_point_count(self.model, ctypes.byref(n)) == 0
        self.n_points = n.value
        name = ctypes.create_string_buffer(256)
        self.names = []
        for i in range(self.n_channels):
            assert lib.beamsense_model_channel_name(self.model, i, name, len(name)) == 0
            self.names.append(name.value.decode())
        xi = (ctypes.c_double * self.n_points)()
        assert lib.beamsense_model_points(self.model, xi, self.n_points) == 0
        self.xi = list(xi)
        self.frame = (ctypes.c_double * self.n_channels)()
        self.v = (ctypes.c_double * self.n_points)()
        self.w = (ctypes.c_double * self.n_points)()
        self.phi = (ctypes.c_double * self.n_points)()
        self.summary = Summary()

    def solve(self, values, time, count=None):
        for i, x in enumerate(values):
            self.frame[i] = x
        return self.lib.beamsense_solve(self.model, self.ws, self.frame, len(values) if count is None else count,
                                        time, self.v, self.w, self.phi, self.n_points, ctypes.byref(self.summary))

    def close(self):
        self.lib.beamsense_workspace_destroy(self.ws)
        self.lib.beamsense_model_destroy(self.model)


@pytest.fixture(scope="module")
def lib():
    return load_library()


@pytest.fixture
def beam(lib):
    b = Beamsense(lib, CONFIG)
    yield b
    b.close()


def run(*args):
    result = subprocess.run([str(a) for a in args], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, f"{args}: exit {result.returncode}\n{result.stdout}\n{result.stderr}"
    return result


def cli():
    path = os.environ.get("BEAMSENSE_CLI")
    if not path:
        pytest.skip("BEAMSENSE_CLI is not set (run through ctest)")
    return path


def read_strains(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def read_shape(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def close(a, b):
    return abs(a - b) <= REL * max(abs(a), abs(b)) or a == b


# (simulate options) the README's main job, and 20 frames with 1 % noise
CASES = {
    "large_load_case_2": [],
    "noisy_20_frames": ["--noise", "0.01", "--seed", "7", "--frames", "20"],
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_same_shapes_as_beamsense_reconstruct(lib, beam, tmp_path, case):
    strains, truth, shape = tmp_path / "strains.csv", tmp_path / "truth.csv", tmp_path / "shape.csv"
    run(cli(), "simulate", "--config", CONFIG, "--load", "Fy=150000,Fz=150000,Mt=-10000",
        "--strains", strains, "--truth", truth, *CASES[case])
    run(cli(), "reconstruct", "--config", CONFIG, "--strains", strains, "--out", shape)
    reference = read_shape(shape)
    rows = read_strains(strains)
    frames = len(rows)
    assert frames == (20 if case == "noisy_20_frames" else 1)
    assert len(reference) == frames * beam.n_points

    worst = 0.0
    for k, row in enumerate(rows):
        time = float(row["time"])
        rc = beam.solve([float(row[name]) for name in beam.names], time)
        assert rc == C["BEAMSENSE_OK"], lib.beamsense_workspace_error(beam.ws).decode()
        assert beam.summary.status == C["BEAMSENSE_OK"] and beam.summary.bad_channel == -1
        for p in range(beam.n_points):
            ref = reference[k * beam.n_points + p]
            assert ref["time"] == time and close(ref["xi"], beam.xi[p])
            for key, array in (("v", beam.v), ("w", beam.w), ("phi", beam.phi)):
                assert close(array[p], ref[key]), (case, k, p, key, array[p], ref[key])
                worst = max(worst, abs(array[p] - ref[key]) / abs(ref[key]))
    print(f"{case}: {frames} frames x {beam.n_points} points, largest relative difference {worst:.3g}")

    # the C example writes the same file (to 1e-12; it prints %.17g, the CLI the shortest text)
    example = os.environ.get("BEAMSENSE_C_EXAMPLE")
    if example:
        out = tmp_path / "shape_c.csv"
        run(example, strains, out, CONFIG)
        mine = read_shape(out)
        assert len(mine) == len(reference)
        for a, b in zip(mine, reference):
            assert a.keys() == b.keys()
            for key in a:
                assert close(a[key], b[key]), (key, a[key], b[key])


def test_canonical_channels_and_points(beam):
    assert beam.n_channels == 25 and beam.n_points == 6
    assert beam.names[:5] == ["s1_sg1_axial", "s1_sg1_shear", "s1_sg2_axial", "s1_sg2_shear", "s1_fo1_axial"]
    assert beam.names[-1] == "s5_fo1_axial"
    assert beam.xi == pytest.approx([0.045, 0.09, 0.135, 0.27, 0.54, 0.91], rel=1e-15)


def test_errors_have_codes_and_messages(lib, beam):
    model = ctypes.c_void_p(1)
    error = ctypes.create_string_buffer(512)
    rc = lib.beamsense_model_create_from_string(b"beam: {length: -1}\n", ctypes.byref(model), error, len(error))
    assert rc == C["BEAMSENSE_E_CONFIG"] and model.value is None
    assert error.value.decode().startswith("<string>:1: beam.length")

    rc = beam.solve([0.0] * (beam.n_channels - 1), 0.0)
    assert rc == C["BEAMSENSE_WRONG_SIZE"] and beam.summary.status == rc
    assert all(math.isnan(x) for x in beam.w)
    assert b"the frame has 24 values; the model has 25 channels" in lib.beamsense_workspace_error(beam.ws)

    values = [0.0] * beam.n_channels
    values[3] = float("nan")  # one failed reading: left out of the frame (issue 10)
    assert beam.solve(values, 0.0) == C["BEAMSENSE_CHANNEL_LEFT_OUT"]
    assert beam.summary.bad_channel == 3 and all(math.isfinite(x) for x in beam.w)
    assert b"channel 3 's1_sg2_shear' is NaN, Inf or beyond max_abs_strain; left out" in lib.beamsense_workspace_error(beam.ws)
    values[10] = float("inf")  # and another at another station: no plan, the frame is NaN
    assert beam.solve(values, 0.0) == C["BEAMSENSE_NON_FINITE_INPUT"]
    assert beam.summary.bad_channel == 3 and all(math.isnan(x) for x in beam.w)

    assert lib.beamsense_solve(None, beam.ws, beam.frame, beam.n_channels, 0.0, beam.v, beam.w, beam.phi,
                               beam.n_points, None) == C["BEAMSENSE_E_NULL_ARGUMENT"]
    assert lib.beamsense_status_string(C["BEAMSENSE_E_NULL_ARGUMENT"]) == b"a required argument is NULL"
    assert lib.beamsense_version().decode().count(".") == 2
