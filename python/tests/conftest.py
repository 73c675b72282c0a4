"""Shared fixtures of the beamsense Python tests (run by ctest as `python_tests`).

Environment (set by python/CMakeLists.txt): PYTHONPATH=<build>/python,
BEAMSENSE_SOURCE_DIR=<repo>, BEAMSENSE_CLI=<build>/bin/beamsense.
"""
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("BEAMSENSE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("BEAMSENSE_CLI", "")
EXAMPLE = SOURCE_DIR / "examples" / "circular-beam.yaml"
EXAMPLE_5 = SOURCE_DIR / "examples" / "circular-beam-5-sensors.yaml"


@pytest.fixture(scope="session")
def cli():
    """Runs `beamsense ARGS...`; returns the CompletedProcess (text)."""
    if not CLI:
        pytest.skip("BEAMSENSE_CLI is not set to the built beamsense executable")
    assert os.path.exists(CLI), f"BEAMSENSE_CLI={CLI} does not exist: build the beamsense_cli target"

    def run(*args, check=True):
        result = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"beamsense {' '.join(map(str, args))} failed ({result.returncode}):\n{result.stderr}")
        return result

    return run


def cli_error(result):
    """The message of `beamsense: error: <message>` on the CLI's stderr."""
    assert result.returncode == 2, result.stderr
    prefix = "beamsense: error: "
    line = [line for line in result.stderr.splitlines() if line.startswith(prefix)]
    assert line, result.stderr
    return line[0][len(prefix):]


@pytest.fixture(scope="session")
def example_five_torsion_modes(tmp_path_factory):
    """The example with 5 analytic torsion modes in place of its static shape + 2 modes: the
    n-modes-everywhere model that the tests' numpy formulas of the cantilever modes describe."""
    text = EXAMPLE.read_text()
    shipped = "torsion: {source: analytic, count: 2, static: 1}"
    assert shipped in text, "the example's torsion entry changed: update this fixture"
    path = tmp_path_factory.mktemp("config") / "circular-beam-5-torsion-modes.yaml"
    path.write_text(text.replace(shipped, "torsion: {source: analytic, count: 5}"))
    return path


@pytest.fixture(scope="session")
def model():
    """The shipped example's model as it is (its torsion: a static shape + 2 modes)."""
    import beamsense

    return beamsense.Model.from_config(EXAMPLE)


@pytest.fixture(scope="session")
def model5(example_five_torsion_modes):
    """The example with 5 modes in every direction (fixture example_five_torsion_modes)."""
    import beamsense

    return beamsense.Model.from_config(example_five_torsion_modes)
