#!/usr/bin/python3
"""Figures of `beamsense study` and `beamsense report` from the CSV files they write.

Usage: plot_study.py OUT_DIR KIND=CSV [KIND=CSV ...]
KIND is one of faults, modes, stations, sensors, noise, linearity, case (one reconstruction against
its reference, as figs. 5.2-5.25 of the thesis). Each figure is written as
OUT_DIR/<csv stem>_<name>.png and announced on stdout as "png <path>". When matplotlib or
numpy is missing the script prints "skip <reason>" and exits 0, so that the calling command
can say that the figures were skipped and why.

Run with Debian's /usr/bin/python3 (packages python3-matplotlib, python3-numpy).
"""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as error:  # the command keeps its CSV and tables
    print(f"skip python module missing ({error}); install Debian python3-matplotlib and python3-numpy")
    sys.exit(0)

QUANTITIES = [("v", "chordwise v"), ("w", "flapwise w"), ("phi", "twist phi")]
SCALE = {"v": (1e3, "mm"), "w": (1e3, "mm"), "phi": (1e3, "mrad")}
plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8})


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def col(rows, name):
    return np.array([num(r[name]) for r in rows])


def groups(rows, key):
    """Rows grouped by the value of column `key`, in order of first appearance."""
    out = {}
    for r in rows:
        out.setdefault(r[key], []).append(r)
    return out


def stations(rows):
    return [r for r in rows if r["point"].startswith("s")]


def log_if_positive(ax, values):
    finite = [v for v in values if v == v and v > 0]
    if finite:
        ax.set_yscale("log")


def save(fig, out_dir, stem, name):
    path = os.path.join(out_dir, f"{stem}_{name}.png")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"png {path}")


def labels(ax, xlabel, ylabel, title):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)


def panels(title):
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    fig.suptitle(title, fontsize=11)
    return fig, axes


def plot_errors_by(rows, key, label, out_dir, stem, title):
    """Relative error at the stations vs xi, one line per value of `key` (modes, stations)."""
    fig, axes = panels(title)
    for ax, (q, name) in zip(axes, QUANTITIES):
        values = []
        for value, grp in groups(rows, key).items():
            st = stations(grp)
            err = col(st, f"err_{q} [%]")
            values += list(err)
            under = any(r.get("status") == "underdetermined" for r in st)
            ax.plot(col(st, "xi [m]"), err, "--" if under else "-", marker="o", ms=4,
                    label=label(value) + (" (underdetermined)" if under else ""))
        log_if_positive(ax, values)
        labels(ax, "span position xi [m]", f"relative error of {q} [%]", name)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "error")


def plot_modes(rows, out_dir, stem):
    # `study modes` writes the config's torsion set first (column torsion_static), then the other
    # choice of the static torsion shape; the thesis's figure is of the first.
    families = groups(rows, "torsion_static") if rows and "torsion_static" in rows[0] else {"0": rows}
    first = next(iter(families.values()), [])
    plot_errors_by(first, "modes", lambda m: f"{int(float(m))} mode{'' if float(m) == 1 else 's'}", out_dir, stem,
                   "Reconstruction error at the stations vs number of modes (thesis figs. 5.37-5.47)")
    if "tip_growth_phi" in (rows[0] if rows else {}):
        plot_tip(families, out_dir, stem)


def plot_tip(families, out_dir, stem):
    """Error at the tip (the last point) and tip growth vs the number of modes, per torsion set."""
    fig, axes = panels("At the tip vs number of modes: error (solid) and tip growth of a reading error (dashed)")
    for ax, (q, name) in zip(axes, QUANTITIES):
        twin = ax.twinx()
        values, growths = [], []
        for statics, grp in families.items():
            tip = [r for r in grp if not r["point"].startswith("s")]
            tip = [r for r in tip if abs(num(r["xi [m]"]) - max(num(t["xi [m]"]) for t in tip)) < 1e-12]
            ok = [r for r in tip if r.get("status") == "ok"]
            n = int(float(statics))
            label = "vibration modes only" if n == 0 else f"{n} static shape{'s' if n > 1 else ''} + modes (torsion)"
            line, = ax.plot(col(ok, "modes"), col(ok, f"err_{q} [%]"), "-", marker="o", ms=4, label=label)
            twin.plot(col(ok, "modes"), col(ok, f"tip_growth_{q}"), "--", marker="s", ms=3, color=line.get_color())
            values += list(col(ok, f"err_{q} [%]"))
            growths += list(col(ok, f"tip_growth_{q}"))
        log_if_positive(ax, values)
        log_if_positive(twin, growths)
        twin.set_ylabel("tip growth (dashed)")
        twin.grid(False)
        labels(ax, "number of modes (underdetermined rows left out)", f"error of {q} at the tip [%]", name)
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "tip")


def plot_stations(rows, out_dir, stem):
    plot_errors_by(rows, "row", lambda r: r, out_dir, stem,
                   "Reconstruction error with stations dropped (thesis sec. 5.5.2); a dropped station has no point")


def plot_sensors(rows, out_dir, stem):
    fig, axes = panels("RMS error over the noise seeds: sensors per station (thesis figs. 5.49-5.51)")
    layouts = groups(rows, "layout")
    width = 0.8 / max(len(layouts), 1)
    for ax, (q, name) in zip(axes, QUANTITIES):
        for i, (layout, grp) in enumerate(layouts.items()):
            st = stations(grp)
            x = np.arange(len(st)) + (i - (len(layouts) - 1) / 2) * width
            ax.bar(x, col(st, f"rms_err_{q} [%]"), width, label=layout)
            ax.set_xticks(np.arange(len(st)), [f"{r['point']}\n{num(r['xi [m]']):g} m" for r in st])
        labels(ax, "station", f"RMS relative error of {q} [%]", name)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "rms")


def plot_noise(rows, out_dir, stem):
    levels = groups(rows, "amplitude")
    fig, axes = panels("Standard deviation of the reconstruction: Monte Carlo (markers) vs predicted (lines)")
    for ax, (q, name) in zip(axes, QUANTITIES):
        factor, unit = SCALE[q]
        values = []
        for i, (a, grp) in enumerate(levels.items()):
            colour = f"C{i}"
            x = col(grp, "xi [m]")
            pred = col(grp, f"predicted_std_{q} [{'rad' if q == 'phi' else 'm'}]") * factor
            mc = col(grp, f"mc_std_{q} [{'rad' if q == 'phi' else 'm'}]") * factor
            values += list(pred) + list(mc)
            ax.plot(x, pred, "-", color=colour, label=f"predicted, a = {num(a):g}")
            ax.plot(x, mc, "o", color=colour, ms=5, mfc="none", label=f"Monte Carlo, a = {num(a):g}")
        log_if_positive(ax, values)
        labels(ax, "span position xi [m]", f"standard deviation of {q} [{unit}]", name)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "std")

    fig, axes = panels("Relative error at the outermost point vs noise amplitude (over the seeds)")
    last = rows[-1]["point"]
    for ax, (q, name) in zip(axes, QUANTITIES):
        tip = [r for r in rows if r["point"] == last]
        a = col(tip, "amplitude")
        for stat, style in (("mean", "o-"), ("p95", "s--"), ("max", "^:")):
            ax.plot(a, col(tip, f"{stat}_err_{q} [%]"), style, label=stat)
        ax.set_xscale("log")
        log_if_positive(ax, list(col(tip, f"max_err_{q} [%]")))
        ax.set_xlabel("noise amplitude a (fraction of the reading)" if rows[0]["kind"] == "relative"
                      else "noise amplitude a [strain]")
        ax.set_ylabel(f"relative error of {q} at {last} [%]")
        ax.set_title(name)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "levels")


def plot_linearity(rows, out_dir, stem):
    fig, axes = panels("Tip displacement and twist as the load grows (thesis figs. 5.32-5.36), log-log")
    m = col(rows, "magnitude")
    for ax, (q, name) in zip(axes, QUANTITIES):
        factor, unit = SCALE[q]
        u = "rad" if q == "phi" else "m"
        ref = np.abs(col(rows, f"{q}_ref [{u}]")) * factor
        ax.plot(m, ref, "-", color="k", label="reference (linear analytical)")
        ax.plot(m, np.abs(col(rows, f"{q}_linear [{u}]")) * factor, "o", mfc="none", ms=7,
                label="from analytical strains")
        ax.plot(m, np.abs(col(rows, f"{q}_nonlinear [{u}]")) * factor, "x", ms=7, label="from eq. 2.1 strains")
        ax.set_xscale("log")
        if np.any(ref > 0):
            ax.set_yscale("log")
        labels(ax, "load magnitude [N, N m]", f"|{q}| at the tip [{unit}]", name)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "linearity")


def plot_case(rows, out_dir, stem):
    title = rows[0].get("case", stem)
    fig, axes = panels(f"{title}: reconstructed vs reference shape")
    for ax, (q, name) in zip(axes, QUANTITIES):
        factor, unit = SCALE[q]
        u = "rad" if q == "phi" else "m"
        x = np.concatenate([[0.0], col(rows, "xi [m]")])
        ref = np.concatenate([[0.0], col(rows, f"{q}_ref [{u}]")]) * factor
        order = np.argsort(x)
        ax.plot(x[order], ref[order], "-", color="k", label="reference (analytical)")
        ax.plot(col(rows, "xi [m]"), col(rows, f"{q} [{u}]") * factor, "o", mfc="none", ms=7, label="reconstructed")
        labels(ax, "span position xi [m]", f"{q} [{unit}]", name)
    axes[0].legend(loc="best")
    save(fig, out_dir, stem, "shape")

    fig, axes = panels(f"{title}: relative difference at each point")
    for ax, (q, name) in zip(axes, QUANTITIES):
        ticks = [f"{r['point']}\n{num(r['xi [m]']):g}" for r in rows]
        err = col(rows, f"err_{q} [%]")
        colours = ["C1" if r["point"].startswith("s") else "0.6" for r in rows]
        ax.bar(np.arange(len(rows)), np.nan_to_num(err), color=colours)
        ax.set_xticks(np.arange(len(rows)), ticks)
        labels(ax, "point (xi [m])", f"|{q} - {q}_ref| / |{q}_ref| [%]", name)
    fig.text(0.5, 0.005, "orange: stations; grey: output points beyond the stations (extrapolated by the modes)",
             ha="center", fontsize=8)
    save(fig, out_dir, stem, "difference")


def plot_faults(rows, out_dir, stem):
    """study faults: per channel, whether a fault is detectable/isolable and the predicted shape
    error growth once it is lost; and the growth of every pair as a matrix."""
    single = [r for r in rows if "+" not in r["lost"]]
    names = [r["lost"] for r in single]
    growth = col(single, "error_growth")
    colours = ["C2" if r["isolable"] == "yes" else ("C1" if r["detectable"] == "yes" else "C3") for r in single]
    pairs = [r for r in rows if "+" in r["lost"]]
    fig, axes = plt.subplots(1, 2 if pairs else 1, figsize=(13 if pairs else 8, 5.2), squeeze=False)
    ax = axes[0][0]
    ax.bar(np.arange(len(single)), growth, color=colours)
    ax.set_xticks(np.arange(len(single)), names, rotation=90, fontsize=7)
    ax.axhline(2.0, color="k", lw=0.8, ls="--")
    labels(ax, "channel lost", "predicted shape std, lost / all channels",
           "One channel lost: green isolable, orange detectable only, red undetectable")
    if pairs:
        index = {n: i for i, n in enumerate(names)}
        grid = np.full((len(names), len(names)), np.nan)
        for r in pairs:
            a, b = r["lost"].split("+")
            grid[index[a], index[b]] = grid[index[b], index[a]] = num(r["error_growth"])
        ax2 = axes[0][1]
        image = ax2.imshow(np.log10(grid), cmap="viridis", origin="lower")
        ax2.set_xticks(np.arange(len(names)), names, rotation=90, fontsize=6)
        ax2.set_yticks(np.arange(len(names)), names, fontsize=6)
        ax2.set_title("Two channels lost: log10 of the shape std growth")
        fig.colorbar(image, ax=ax2, shrink=0.8)
    save(fig, out_dir, stem, "faults")


PLOTS = {"faults": plot_faults, "modes": plot_modes, "stations": plot_stations, "sensors": plot_sensors, "noise": plot_noise,
         "linearity": plot_linearity, "case": plot_case}


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out_dir = argv[1]
    for spec in argv[2:]:
        kind, _, path = spec.partition("=")
        if kind not in PLOTS or not path:
            print(f"plot_study.py: '{spec}': expected KIND=CSV with KIND in {', '.join(PLOTS)}", file=sys.stderr)
            return 2
        rows = read(path)
        if not rows:
            print(f"plot_study.py: {path}: no rows to plot", file=sys.stderr)
            continue
        PLOTS[kind](rows, out_dir, os.path.splitext(os.path.basename(path))[0])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
