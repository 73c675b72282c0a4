"""`beamsense reconstruct` with HDF5 files (docs/file-formats.md "HDF5"), checked with h5py
(Debian python3-h5py), a reader and writer independent of beamsense's: inputs are written by
h5py, outputs read by it and compared with the CSV path of the same program."""
import csv
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import EXAMPLE, CLI, cli_error

h5py = pytest.importorskip("h5py")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in row] for row in rows[1:]])


@pytest.fixture(scope="module")
def strains(tmp_path_factory, cli):
    """2000 noisy frames of small load case 2 as CSV and as an HDF5 matrix (columns shuffled)."""
    d = tmp_path_factory.mktemp("hdf5")
    cli("simulate", "--config", EXAMPLE, "--load", "Fy=-10000,Fz=-10000,Mt=1000", "--frames", 2000, "--noise", 0.01,
        "--strains", d / "s.csv")
    header, data = read_csv(d / "s.csv")
    order = np.random.default_rng(7).permutation(len(header) - 1)
    with h5py.File(d / "in.h5", "w") as f:
        f["time"] = data[:, 0]
        s = f.create_dataset("strains", data=data[:, 1:][:, order], chunks=(128, len(order)))
        s.attrs["channels"] = np.array([header[1 + i] for i in order], dtype=h5py.string_dtype())
        s.attrs["units"] = "strain"
    return d, header, data


def test_hdf5_in_gives_the_csv_path_bytes_and_hdf5_out_holds_the_same_numbers(strains, cli):
    d, header, data = strains
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "s.csv", "--out", d / "ref.csv")
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "in.h5", "--out", d / "from_h5.csv")
    assert (d / "from_h5.csv").read_bytes() == (d / "ref.csv").read_bytes()
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "in.h5", "--out", d / "out.h5")
    cols, ref = read_csv(d / "ref.csv")
    with h5py.File(d / "out.h5", "r") as f:
        n, p = f["v"].shape
        assert (n, p) == (2000, 6)
        for q in ("v", "w", "phi"):
            np.testing.assert_array_equal(f[q][...].ravel(), ref[:, cols.index(q)])
        np.testing.assert_array_equal(np.repeat(f["time"][...], p), ref[:, cols.index("time")])
        np.testing.assert_array_equal(np.tile(f["xi"][...], n), ref[:, cols.index("xi")])
        assert (f["status"][...] == 0).all()
        assert f.attrs["format"] == "beamsense-shapes-1"
        assert f.attrs["config"] == EXAMPLE.read_text()
        assert f.attrs["frames"] == 2000 and f.attrs["flagged"] == 0
        assert f.attrs["kinematics"] == "small-slope" and f.attrs["faults"] == "off"
        assert f["phi"].attrs["units"] == "rad" and f["v"].attrs["units"] == "m"
        assert "u" not in f  # small-slope kinematics: no axial displacement
    # no clock in the file: a second run writes the same bytes (what the fleet engine relies on)
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "in.h5", "--out", d / "again.h5")
    assert (d / "again.h5").read_bytes() == (d / "out.h5").read_bytes()


def test_one_dataset_per_channel_in_microstrain_integers(strains, cli):
    d, header, data = strains
    with h5py.File(d / "per.h5", "w") as f:
        f["time"] = data[:, 0]
        for i, name in enumerate(header[1:]):
            s = f.create_dataset(name, data=np.round(data[:, 1 + i] * 1e6).astype(np.int32))
            s.attrs["units"] = "microstrain"
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "per.h5", "--out", d / "per.csv")
    rounded = np.round(data[:, 1:] * 1e6) * 1e-6
    with open(d / "rounded.csv", "w") as f:  # the same integer microstrain, through the CSV path
        f.write(",".join(header) + "\n")
        for t, row in zip(data[:, 0], rounded):
            f.write(",".join(repr(float(x)) for x in [t, *row]) + "\n")
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "rounded.csv", "--out", d / "rounded_out.csv")
    _, a = read_csv(d / "per.csv")
    _, b = read_csv(d / "rounded_out.csv")
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-18)


def test_failed_readings_faults_and_exact_kinematics_are_recorded(strains, cli):
    d, header, data = strains
    bad = data.copy()
    bad[10, 3] = np.nan
    with h5py.File(d / "bad.h5", "w") as f:
        f["time"] = bad[:, 0]
        s = f.create_dataset("strains", data=bad[:, 1:])
        s.attrs["channels"] = header[1:]  # h5py writes a list of str as variable-length strings
    r = cli("reconstruct", "--config", EXAMPLE, "--strains", d / "bad.h5", "--out", d / "bad_out.h5", check=False)
    assert r.returncode == 3, r.stderr
    assert f"{d / 'bad.h5'}:/strains:11: frame at time" in r.stderr
    with h5py.File(d / "bad_out.h5", "r") as f:
        # solved without the failed gauge (options.exclude_failed_channels), which is named
        assert (f["status"][...] == 0).all() and np.isfinite(f["w"][10]).all()
        assert f["bad_channel"][10] == 2 and (np.delete(f["bad_channel"][...], 10) == -1).all()
        assert list(f.attrs["channels"]) == header[1:] and f.attrs["channels"][2] == header[3]
        assert f["excluded"][10] == 1 and f.attrs["flagged"] == 1
    bad[20, 5] = 1e300  # beyond max_strain, and a second failure in its frame's station: not solved
    bad[20, 7] = np.nan
    with h5py.File(d / "bad2.h5", "w") as f:
        f["time"] = bad[:, 0]
        f["strains"] = bad[:, 1:]
        f["strains"].attrs["channels"] = header[1:]
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "bad2.h5", "--out", d / "bad2_out.h5", check=False)
    with h5py.File(d / "bad2_out.h5", "r") as f:
        assert f["status"][20] != 0 and np.isnan(f["w"][20]).all() and f.attrs["flagged"] == 2
    # the fault monitor leaves the failed gauge out; exact kinematics adds u
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "bad.h5", "--out", d / "mon.h5", "--faults",
        "--kinematics", "exact", check=False)
    cli("reconstruct", "--config", EXAMPLE, "--strains", d / "bad.h5", "--out", d / "mon.csv", "--faults",
        "--kinematics", "exact", check=False)
    cols, ref = read_csv(d / "mon.csv")
    with h5py.File(d / "mon.h5", "r") as f:
        p = f["xi"].shape[0]
        np.testing.assert_array_equal(f["u"][...].ravel(), ref[:, cols.index("u")])
        np.testing.assert_array_equal(np.repeat(f["excluded"][...], p), ref[:, cols.index("excluded")])
        assert f["excluded"][10] >= 1
        log = (d / "mon.faults.csv").read_text().splitlines()[1:]
        assert [e.decode() if isinstance(e, bytes) else e for e in f["fault_events"][...]] == log
        assert f.attrs["faults"].startswith("on")


def test_bad_input_is_named_and_an_existing_output_is_kept(strains, cli):
    d, header, data = strains
    with h5py.File(d / "short.h5", "w") as f:
        f["time"] = data[:, 0]
        s = f.create_dataset("strains", data=data[:, 1:-1])
        s.attrs["channels"] = header[1:-1]
    (d / "keep.h5").write_bytes(b"an earlier result")
    r = cli("reconstruct", "--config", EXAMPLE, "--strains", d / "short.h5", "--out", d / "keep.h5", check=False)
    message = cli_error(r)
    assert message.startswith(f"{d / 'short.h5'}:/strains: attribute `channels` lacks 1 channel of the config: ")
    assert (d / "keep.h5").read_bytes() == b"an earlier result"
    assert [x for x in os.listdir(d) if ".tmp" in x] == []
    r = cli("reconstruct", "--config", EXAMPLE, "--strains", d / "in.h5", "--out", d / "x.h5", "--microstrain",
            check=False)
    assert "`units`" in cli_error(r)


def max_rss_kb(args):
    """Peak resident memory [kB] of one run of the CLI (getrusage of the child)."""
    code = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:]); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss); sys.exit(r.returncode)")
    out = subprocess.run([sys.executable, "-c", code, CLI, *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return int(out.stdout.strip())


def test_memory_stays_flat_with_the_file_size(tmp_path, cli):
    """A 10x longer file (100 MB of strains in, 72 MB of shapes out) needs no more memory: both
    files are streamed in blocks of frames."""
    names = None
    rss = {}
    for frames in (50_000, 500_000):
        path = tmp_path / f"long{frames}.h5"
        if names is None:
            cli("simulate", "--config", EXAMPLE, "--load", "Fz=-1000", "--frames", 1, "--strains", tmp_path / "one.csv")
            header, one = read_csv(tmp_path / "one.csv")
            names = header[1:]
        rng = np.random.default_rng(frames)
        with h5py.File(path, "w") as f:
            f["time"] = np.arange(frames) * 1e-4
            s = f.create_dataset("strains", shape=(frames, len(names)), dtype="f8", chunks=(4096, len(names)))
            for start in range(0, frames, 50_000):
                block = one[0, 1:] * (1 + 0.01 * rng.standard_normal((min(50_000, frames - start), len(names))))
                s[start:start + len(block)] = block
            s.attrs["channels"] = names
        rss[frames] = max_rss_kb(["reconstruct", "--config", EXAMPLE, "--strains", path, "--out",
                                  tmp_path / f"out{frames}.h5"])
        with h5py.File(tmp_path / f"out{frames}.h5", "r") as f:
            assert f["w"].shape == (frames, 6) and np.isfinite(f["w"][-1]).all()
    assert rss[500_000] - rss[50_000] < 16 * 1024, rss


def test_python_reader_reads_time_chunks_and_refuses_bad_ranges(strains):
    import beamsense

    d, header, data = strains
    names = header[1:]
    t, v = beamsense.read_strain_h5(d / "in.h5", names, 1500, 300)
    np.testing.assert_array_equal(t, data[1500:1800, 0])
    np.testing.assert_array_equal(v, data[1500:1800, 1:])
    t, v = beamsense.read_strain_h5(d / "in.h5", names)
    assert v.shape == (2000, len(names))
    with pytest.raises(beamsense.InputError, match=r"in\.h5: frames 1900 \+ 200 are outside the file's 2000"):
        beamsense.read_strain_h5(d / "in.h5", names, 1900, 200)
    with pytest.raises(beamsense.InputError, match="lacks 1 channel of the config: nope"):
        beamsense.read_strain_h5(d / "in.h5", names + ["nope"])
    assert beamsense.is_hdf5_path("x.H5") and not beamsense.is_hdf5_path("x.csv")


def test_simulate_writes_hdf5_strains_that_h5py_and_reconstruct_read(tmp_path, cli):
    args = ["simulate", "--config", EXAMPLE, "--load", "Fy=-10000,Fz=-10000,Mt=1000", "--frames", 5000,
            "--noise", 0.01]
    cli(*args, "--strains", tmp_path / "s.csv")
    cli(*args, "--strains", tmp_path / "s.h5")
    header, data = read_csv(tmp_path / "s.csv")
    with h5py.File(tmp_path / "s.h5", "r") as f:
        assert list(f["strains"].attrs["channels"]) == header[1:]
        assert f["strains"].attrs["units"] == "strain" and f.attrs["format"] == "beamsense-strains-1"
        assert f["strains"].shape == (5000, len(header) - 1)
        np.testing.assert_array_equal(f["time"][...], data[:, 0])
        np.testing.assert_array_equal(f["strains"][...], data[:, 1:])
    cli("reconstruct", "--config", EXAMPLE, "--strains", tmp_path / "s.h5", "--out", tmp_path / "a.csv")
    cli("reconstruct", "--config", EXAMPLE, "--strains", tmp_path / "s.csv", "--out", tmp_path / "b.csv")
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    r = cli("simulate", "--config", EXAMPLE, "--load", "Fz=-1", "--strains", tmp_path / "no" / "s.h5", check=False)
    assert "directory" in cli_error(r) and "s.h5" in cli_error(r)
