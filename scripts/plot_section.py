#!/usr/bin/python3
"""The figure of `beamsense section --figure FILE.png` from the CSV files the command wrote.

Usage: plot_section.py FIGURE.png DATA_DIR TITLE
DATA_DIR holds (SI units, section frame, origin on the elastic axis):
  nodes.csv     eta,zeta,warping,tau_eta,tau_zeta   per mesh node: the warping function w [m^2]
                about the shear centre and the shear stress [Pa/N] of V_zeta = 1 N
  elements.csv  n0..n5,eta,zeta,tau_eta,tau_zeta    6-node triangles (corners, then mid-side
                nodes of edges 0-1, 1-2, 2-0), their centre and its shear stress
  boundary.csv  n0,n1,n2                            boundary edges (corner, corner, mid-side)
  sensors.csv   id,eta,zeta,t_eta,t_zeta            the sensor pattern
  centres.csv   name,eta,zeta                       elastic axis, centroid, shear and flexural centre
Two panels: (a) the mesh coloured by w with the sensors and centres; (b) |tau| of V_zeta = 1 N
with arrows. The PNG is written to a temporary file beside FIGURE and renamed (never half
written); "png FIGURE" is printed. When matplotlib or numpy is missing the script prints
"skip <reason>" and exits 0, so that the command says the figure was skipped and why.

Run with Debian's /usr/bin/python3 (packages python3-matplotlib, python3-numpy). A separate
script rather than a kind of plot_study.py: that one maps KIND=CSV to OUT_DIR/<stem>_<name>.png
for tables of study results; this figure is one named file drawn from a mesh (five CSV files).
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.tri as mtri
    import numpy as np
    from matplotlib.collections import LineCollection
    from mpl_toolkits.axes_grid1 import make_axes_locatable
except ImportError as error:  # the command keeps its tables and CSV
    print(f"skip python module missing ({error}); install Debian python3-matplotlib and python3-numpy")
    sys.exit(0)

MM = 1e3  # axes in mm


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def floats(rows, *names):
    return [np.array([float(r[n]) for r in rows]) for n in names]


def sub_triangles(elements):
    """Each 6-node triangle as four linear ones through its mid-side nodes (smooth colour)."""
    tris = []
    for e in elements:
        n = [int(e[f"n{k}"]) for k in range(6)]
        tris += [[n[0], n[3], n[5]], [n[3], n[1], n[4]], [n[5], n[4], n[2]], [n[3], n[4], n[5]]]
    return np.array(tris)


def edge_lines(elements, y, z):
    """The element edges as polylines corner - mid-side - corner (curved edges stay curved)."""
    seen, lines = set(), []
    for e in elements:
        n = [int(e[f"n{k}"]) for k in range(6)]
        for a, m, b in ((n[0], n[3], n[1]), (n[1], n[4], n[2]), (n[2], n[5], n[0])):
            key = (min(a, b), max(a, b), m)
            if key in seen:
                continue
            seen.add(key)
            lines.append([(y[a], z[a]), (y[m], z[m]), (y[b], z[b])])
    return lines


def boundary_lines(boundary, y, z):
    return [[(y[int(b["n0"])], z[int(b["n0"])]), (y[int(b["n2"])], z[int(b["n2"])]),
             (y[int(b["n1"])], z[int(b["n1"])])] for b in boundary]


def pick_arrows(ey, ez, span, count=22):
    """At most one element centre per cell of a grid of `count` cells across the larger extent."""
    cell = span / count
    chosen = {}
    for i, (a, b) in enumerate(zip(ey, ez)):
        key = (int(np.floor(a / cell)), int(np.floor(b / cell)))
        cy, cz = (key[0] + 0.5) * cell, (key[1] + 0.5) * cell
        d = (a - cy) ** 2 + (b - cz) ** 2
        if key not in chosen or d < chosen[key][0]:
            chosen[key] = (d, i)
    return np.array(sorted(i for _, i in chosen.values()), dtype=int)


def colour_bar(fig, ax, mappable, label, extend="neither"):
    """A colour bar as tall as the (equal-aspect) axes beside it."""
    ax.set_aspect("equal")
    bar = fig.colorbar(mappable, cax=make_axes_locatable(ax).append_axes("right", size="4%", pad=0.08),
                       extend=extend)
    bar.set_label(label)
    bar.formatter.set_powerlimits((-2, 3))
    return bar


def main():
    if len(sys.argv) != 4:
        print("usage: plot_section.py FIGURE.png DATA_DIR TITLE", file=sys.stderr)
        return 2
    figure, data, title = sys.argv[1:4]
    nodes = read(os.path.join(data, "nodes.csv"))
    elements = read(os.path.join(data, "elements.csv"))
    boundary = read(os.path.join(data, "boundary.csv"))
    sensors = read(os.path.join(data, "sensors.csv"))
    centres = read(os.path.join(data, "centres.csv"))

    y, z, w, ty, tz = floats(nodes, "eta", "zeta", "warping", "tau_eta", "tau_zeta")
    ey, ez, ety, etz = floats(elements, "eta", "zeta", "tau_eta", "tau_zeta")
    tri = mtri.Triangulation(y * MM, z * MM, sub_triangles(elements))
    span = max(np.ptp(y), np.ptp(z))
    edges = [[(a * MM, b * MM) for a, b in line] for line in edge_lines(elements, y, z)]
    outline = [[(a * MM, b * MM) for a, b in line] for line in boundary_lines(boundary, y, z)]

    # Limits: the mesh and every marked point (a channel's shear centre lies outside it).
    cy, cz = floats(centres, "eta", "zeta")
    sy, sz, sty, stz = floats(sensors, "eta", "zeta", "t_eta", "t_zeta") if sensors else [np.array([])] * 4
    all_y, all_z = np.concatenate([y, cy, sy]), np.concatenate([z, cz, sz])
    pad = 0.12 * span
    ylim = (np.min(all_y) - pad, np.max(all_y) + pad)
    zlim = (np.min(all_z) - pad, np.max(all_z) + pad)
    # 12 in wide (page width at 150 dpi); as high as the section's aspect needs, at most 5 in.
    aspect = (zlim[1] - zlim[0]) / (ylim[1] - ylim[0])
    height = float(np.clip(4.4 * aspect + 1.7, 3.0, 5.0))

    plt.rcParams.update({"font.size": 9, "legend.fontsize": 8})
    fig, (ax_w, ax_t) = plt.subplots(1, 2, figsize=(12, height))

    # (a) warping function
    wmax = float(np.max(np.abs(w))) if len(w) else 0.0
    no_warping = wmax <= 1e-9 * span * span  # circles and tubes: round-off only
    limit = wmax if not no_warping else 1e-3 * span * span
    shading = ax_w.tripcolor(tri, np.zeros_like(w) if no_warping else w, shading="gouraud", cmap="RdBu_r",
                             vmin=-limit, vmax=limit)
    colour_bar(fig, ax_w, shading, "w [m$^2$]")
    ax_w.add_collection(LineCollection(edges, colors="k", linewidths=0.25, alpha=0.45))
    ax_w.add_collection(LineCollection(outline, colors="k", linewidths=0.9))
    markers = {"elastic axis (origin)": ("+", "k", 110), "centroid": ("o", "tab:green", 60),
               "shear centre": ("x", "tab:red", 70), "flexural centre": ("^", "tab:purple", 50)}
    for c in centres:
        m, colour, size = markers.get(c["name"], ("s", "k", 30))
        point = ([float(c["eta"]) * MM], [float(c["zeta"]) * MM])
        if m in "+x":  # line markers take the colour, no face
            ax_w.scatter(*point, marker=m, s=size, zorder=5, c=colour, linewidths=1.4, label=c["name"])
        else:
            ax_w.scatter(*point, marker=m, s=size, zorder=5, facecolors="none", edgecolors=colour, linewidths=1.4,
                         label=c["name"])
    if sensors:
        ax_w.scatter(sy * MM, sz * MM, marker="s", s=36, c="gold", edgecolors="k", linewidths=0.8, zorder=6,
                     label="sensors")
        for s, a, b, ta, tb in zip(sensors, sy, sz, sty, stz):
            # Outward normal of a counter-clockwise tangent: (t_zeta, -t_eta).
            off = 0.07 * span
            ax_w.annotate(s["id"], (a * MM, b * MM), xytext=((a + off * tb) * MM, (b - off * ta) * MM),
                          ha="center", va="center", fontsize=9, zorder=7,
                          arrowprops=dict(arrowstyle="-", lw=0.5, color="0.3"))
    if no_warping:
        ax_w.text(0.02, 0.03, "w = 0 to round-off (no warping)", transform=ax_w.transAxes, va="bottom", fontsize=8,
                  bbox=dict(facecolor="w", edgecolor="0.6", alpha=0.9))
    ax_w.set_title(f"(a) warping w per unit twist rate, about the shear centre\n(mesh: {len(elements)} elements)")
    fig.legend(*ax_w.get_legend_handles_labels(), loc="lower center", ncol=5, frameon=False)

    # (b) shear stress of V_zeta = 1 N
    mag = np.hypot(ty, tz)
    # Colour up to the 99.5th percentile of the nodes: a stress peak at a sharp nose, tail or
    # re-entrant corner would leave the rest of the section one colour (the bar shows "extend").
    top = float(np.percentile(mag, 99.5)) if len(mag) else 1.0
    clipped = len(mag) and float(np.max(mag)) > 1.001 * top
    shading = ax_t.tripcolor(tri, mag, shading="gouraud", cmap="viridis", vmin=0.0, vmax=top)
    colour_bar(fig, ax_t, shading, "|tau| [Pa/N]", extend="max" if clipped else "neither")
    ax_t.add_collection(LineCollection(outline, colors="k", linewidths=0.9))
    cell = span / 16
    pick = pick_arrows(ey, ez, span, count=16)
    if len(pick):
        # Arrows of one length (0.7 of a grid cell) give the direction; the colour gives |tau|.
        # Points of (near) zero stress get none.
        u, v = ety[pick], etz[pick]
        length = np.hypot(u, v)
        keep = length > 1e-3 * max(float(np.max(length)), 1e-300)
        factor = 0.7 * cell / np.maximum(length, 1e-300)
        ax_t.quiver(ey[pick][keep] * MM, ez[pick][keep] * MM, (u * factor)[keep] * MM, (v * factor)[keep] * MM,
                    angles="xy", scale_units="xy", scale=1.0, color="w", edgecolor="k", linewidth=0.4,
                    pivot="middle", width=0.004, zorder=4)
    ax_t.set_title("(b) shear stress of V_zeta = 1 N (flapwise)\nthrough the flexural centre: |tau| and direction")

    for ax in (ax_w, ax_t):
        ax.set_aspect("equal")
        ax.set_xlim(ylim[0] * MM, ylim[1] * MM)
        ax.set_ylim(zlim[0] * MM, zlim[1] * MM)
        ax.set_xlabel("eta [mm] (chordwise)")
        ax.set_ylabel("zeta [mm] (flapwise)")
    fig.suptitle(f"cross-section: {title}")
    fig.tight_layout(rect=(0, 0.35 / height, 1, 1 - 0.25 / height))  # legend below, title above
    fig.subplots_adjust(wspace=0.35)  # room for the colour bar of (a) and its label
    folder, name = os.path.split(os.path.abspath(figure))
    temporary = os.path.join(folder, f".{name}.tmp.{os.getpid()}.png")
    try:
        fig.savefig(temporary, dpi=150)
        os.replace(temporary, figure)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
    plt.close(fig)
    print(f"png {figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
