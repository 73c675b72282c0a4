"""The fault monitor and the fault study from Python (docs/faults.md)."""
import numpy as np
import pytest

import beamsense
from conftest import EXAMPLE, EXAMPLE_5


@pytest.fixture(scope="module")
def redundant(tmp_path_factory):
    """The 5-sensor circular beam with 3 modes per direction on its 5 stations."""
    text = EXAMPLE_5.read_text().replace("count: 5", "count: 3")
    path = tmp_path_factory.mktemp("faults") / "circular-3-modes.yaml"
    path.write_text(text)
    return beamsense.Model.from_config(path)


LOAD = dict(Fy=60.0, Fz=150.0, Mt=40.0)


def test_a_bias_is_isolated_and_named(redundant):
    strains, _ = beamsense.simulate(redundant, LOAD, noise=0.01, noise_sigma=2e-6, frames=400, seed=3)
    clean, _ = beamsense.simulate(redundant, LOAD)
    sigma = np.sqrt((0.01 ** 2 / 3) * clean[0] ** 2 + 2e-6 ** 2)
    monitor = beamsense.FaultMonitor(redundant, sigma=list(sigma))
    c = redundant.channel_names.index("s3_sg1_axial")
    events = []
    for f, frame in enumerate(strains):
        if f >= 200:
            frame = frame.copy()
            frame[c] += 6 * sigma[c]
        out = monitor.process(frame, float(f))
        events += out["events"]
        assert out["ok"]
    isolated = [e for e in events if e["event"] == "isolated"]
    assert isolated and isolated[0]["channel_name"] == "s3_sg1_axial"
    assert 200 <= isolated[0]["time"] <= 250
    assert monitor.excluded == [c]
    assert out["excluded"] == 1


def test_unknown_option_is_refused(redundant):
    with pytest.raises(beamsense.InputError, match="unknown option 'sigma_axal'"):
        beamsense.FaultMonitor(redundant, sigma_axal=1e-6)


def test_study_says_the_thesis_layout_has_no_redundancy_at_a_station():
    model = beamsense.Model.from_config(EXAMPLE)
    study = beamsense.study.faults(model, dict(Fy=150e3, Fz=150e3, Mt=-10e3), pairs=False)
    axial = [r for r in study["rows"] if study["names"][r["lost"][0]].endswith("_axial")]
    assert axial and not any(r["detectable"] for r in axial)
    assert any("Add an axial sensor" in line for line in study["advice"])
