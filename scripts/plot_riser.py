#!/usr/bin/env python3
"""Figures of a riser run (matchstick, issue 6), in the manner of Cai et al. 2016.

usage: plot_riser.py DIR

Reads DIR/orientation.csv, DIR/exit_time.csv, DIR/gas.pvd (+ .vtr), DIR/particles.pvd (+ .vtp)
and, for a sweep, DIR/sweep_orientation.csv and DIR/sweep_regime.csv; writes PNGs into DIR/figures/:

  nutation_overall.png     Fig. 7: folded nutation distribution, all and moving up
  nutation_heights.png     Fig. 9 (the text's numbering): by height A1..A6
  nutation_regions.png     Fig. 10: by radial region R1..R5
  nutation_wall_plane.png  the experiment's filtered views (wall_plane, front_view), isotropic 1/6
  exit_time_ratio.png      Fig. 8: mean time to the exit by radial region / near-wall region
  gas_midplane.png         Fig. 4: mid-plane gas velocity vectors over the void fraction
  particles_snapshots.png  Fig. 5: particles in the riser at several instants
  sweep_orientation.png    Fig. 11 / Fig. 12 for a --sweep run
  regime_map.png           for a sweep: pressure drop / bed weight, bed height, hold-up and
                           exits per second against the swept value (DIR/sweep_regime.csv)

Needs python3 and matplotlib (Debian: python3-matplotlib) and numpy. The simulation never
depends on this script.
"""
import base64
import csv
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ISOTROPIC = [math.cos(math.radians(a)) - math.cos(math.radians(a + 15)) for a in range(0, 90, 15)]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def bins_of(rows, group):
    r = [x for x in rows if x["group"] == group]
    lo = [float(x["theta_lo_deg"]) for x in r]
    fr = [float(x["fraction"]) for x in r]
    return lo, fr


def bar_groups(ax, rows, groups, title, iso=True):
    width = 15.0 / (len(groups) + 1)
    for k, g in enumerate(groups):
        lo, fr = bins_of(rows, g)
        if not lo:
            continue
        ax.bar([l + (k + 0.5) * width for l in lo], fr, width=width, label=g, align="edge")
    if iso:
        ax.step([0, 15, 30, 45, 60, 75, 90], ISOTROPIC + [ISOTROPIC[-1]], where="post",
                color="k", ls="--", lw=1, label="isotropic")
    ax.set_xticks(range(0, 91, 15))
    ax.set_xlabel("folded nutation angle θ [deg]")
    ax.set_ylabel("fraction")
    ax.set_title(title)
    ax.legend(fontsize=8)


def decode_array(el, header_bytes=8):
    raw = base64.b64decode("".join(el.text.split()))
    n = struct.unpack("<Q", raw[:header_bytes])[0]
    dt = {"Float64": "<f8", "Int64": "<i8", "Float32": "<f4", "Int32": "<i4"}[el.get("type")]
    a = np.frombuffer(raw[header_bytes:header_bytes + n], dtype=dt)
    c = int(el.get("NumberOfComponents", "1"))
    return a.reshape(-1, c) if c > 1 else a


def pvd_files(path):
    root = ET.parse(path).getroot()
    base = os.path.dirname(path)
    return [(float(d.get("timestep")), os.path.join(base, d.get("file")))
            for d in root.iter("DataSet")]


def read_vtr(path):
    root = ET.parse(path).getroot()
    arrays = {}
    for el in root.iter("DataArray"):
        arrays[el.get("Name")] = decode_array(el)
    return arrays


def read_vtp(path):
    root = ET.parse(path).getroot()
    arrays = {}
    for el in root.find(".//PointData").iter("DataArray"):
        arrays[el.get("Name")] = decode_array(el)
    arrays["points"] = decode_array(root.find(".//Points/DataArray"))
    return arrays


def fig_orientation(d, out):
    rows = read_csv(os.path.join(d, "orientation.csv"))
    fig, ax = plt.subplots(figsize=(6, 4))
    bar_groups(ax, rows, ["all", "up"], "Nutation angle distribution (cf. Fig. 7)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nutation_overall.png"), dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4))
    bar_groups(ax, rows, [f"A{i}" for i in range(1, 7)], "By height A1–A6 (cf. Fig. 9)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nutation_heights.png"), dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4))
    bar_groups(ax, rows, [f"R{i}" for i in range(1, 6)],
               "By radial region R1 (centre) – R5 (wall) (cf. Fig. 10)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nutation_regions.png"), dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    bar_groups(ax, rows, ["wall_plane", "front_view"],
               "Wall-plane and front views (projection ≥ 90 % L)", iso=False)
    ax.axhline(1 / 6, color="k", ls="--", lw=1, label="isotropic (1/6)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nutation_wall_plane.png"), dpi=120)
    plt.close(fig)


def fig_exit(d, out):
    rows = [r for r in read_csv(os.path.join(d, "exit_time.csv")) if r["region"].startswith("R")]
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ratio = [float(r["ratio"]) if r["ratio"] not in ("", "nan") else float("nan") for r in rows]
    shown = [0.0 if math.isnan(v) else v for v in ratio]
    ax.bar([r["region"] for r in rows], shown, color="tab:orange")
    for k, r in enumerate(rows):
        ax.text(k, shown[k], f"n={r['count']}", ha="center",
                va="bottom", fontsize=8)
    ax.axhline(1.0, color="k", lw=0.8)
    if all(math.isnan(v) for v in ratio):
        ax.set_ylim(0, 2)
        ax.text(0.5, 0.6, "no cylinder has reached the exit\n(or none from the near-wall region)",
                ha="center", transform=ax.transAxes)
    ax.set_ylabel("mean time to exit / near-wall (R5)")
    ax.set_xlabel("radial region (R1 centre … R5 wall)")
    ax.set_title("Exit-time ratio (cf. Fig. 8)")
    fig.savefig(os.path.join(out, "exit_time_ratio.png"), dpi=120)
    plt.close(fig)


def fig_gas(d, out):
    files = pvd_files(os.path.join(d, "gas.pvd"))
    if not files:
        return
    t, f = files[-1]
    a = read_vtr(f)
    x, y, z = a["x"], a["y"], a["z"]
    nx, ny, nz = len(x) - 1, len(y) - 1, len(z) - 1
    j = ny // 2
    vel = a["velocity"].reshape(nz, ny, nx, 3)[:, j, :, :]
    phi = a["phi_g"].reshape(nz, ny, nx)[:, j, :]
    xc, zc = 0.5 * (x[1:] + x[:-1]), 0.5 * (z[1:] + z[:-1])
    fig, ax = plt.subplots(figsize=(4.5, 9), constrained_layout=True)
    m = ax.pcolormesh(x, z, phi, cmap="viridis", shading="flat")
    fig.colorbar(m, ax=ax, label="void fraction φg")
    X, Z = np.meshgrid(xc, zc)
    ax.quiver(X, Z, vel[:, :, 0], vel[:, :, 2], color="w", scale_units="xy", angles="xy",
              scale=60, width=0.012, headwidth=3)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"Gas, mid-plane y = {0.5 * (y[j] + y[j + 1]):.2f} m, t = {t:.2f} s (cf. Fig. 4)",
                 fontsize=8)
    fig.savefig(os.path.join(out, "gas_midplane.png"), dpi=120)
    plt.close(fig)


def fig_particles(d, out):
    path = os.path.join(d, "particles.pvd")
    if not os.path.exists(path):
        return
    files = pvd_files(path)
    if not files:
        return
    pick = sorted(set(np.linspace(0, len(files) - 1, min(6, len(files))).round().astype(int)))
    fig, axes = plt.subplots(1, len(pick), figsize=(2.0 * len(pick) + 1, 8), squeeze=False)
    zmax = 3.0
    for ax, k in zip(axes[0], pick):
        t, f = files[k]
        a = read_vtp(f)
        p = a["points"]
        if len(p) == 0:
            ax.set_title(f"t = {t:.2f} s\n(empty)", fontsize=8)
            continue
        axis = a["axis"]
        L = a["length"]
        th = a["nutation_deg"]
        segs = np.stack([p[:, [0, 2]] - 0.5 * L[:, None] * axis[:, [0, 2]],
                         p[:, [0, 2]] + 0.5 * L[:, None] * axis[:, [0, 2]]], axis=1)
        from matplotlib.collections import LineCollection
        lc = LineCollection(segs, array=th, cmap="coolwarm", linewidths=0.8)
        lc.set_clim(0, 90)
        ax.add_collection(lc)
        zmax = max(zmax, float(p[:, 2].max()))
        ax.set_xlim(0, 0.5)
        ax.set_ylim(0, 3.0)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:.2f} s\nN = {len(p)}", fontsize=8)
        ax.set_xticks([0, 0.25, 0.5])
    fig.colorbar(lc, ax=axes[0].tolist(), label="folded nutation θ [deg]")
    fig.suptitle("Cylinders in the riser, side view x–z (cf. Fig. 5)")
    fig.savefig(os.path.join(out, "particles_snapshots.png"), dpi=120)
    plt.close(fig)


def fig_sweep(d, out):
    path = os.path.join(d, "sweep_orientation.csv")
    rows = read_csv(path)
    values = []
    for r in rows:
        if r["value"] not in values:
            values.append(r["value"])
    key = open(os.path.join(d, "sweep_key.txt")).read().strip() if os.path.exists(
        os.path.join(d, "sweep_key.txt")) else "value"
    fig, ax = plt.subplots(figsize=(7, 4))
    width = 15.0 / (len(values) + 1)
    for k, v in enumerate(values):
        r = [x for x in rows if x["value"] == v]
        ax.bar([float(x["theta_lo_deg"]) + (k + 0.5) * width for x in r],
               [float(x["fraction"]) for x in r], width=width, align="edge", label=f"{key}={v}")
    ax.set_xticks(range(0, 91, 15))
    ax.set_xlabel("folded nutation angle θ [deg]")
    ax.set_ylabel("fraction (moving up)")
    ax.set_title("Sweep (cf. Fig. 11 slenderness / Fig. 12 inlet velocity)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep_orientation.png"), dpi=120)
    plt.close(fig)


def fig_regime(d, out):
    rows = read_csv(os.path.join(d, "sweep_regime.csv"))
    key = open(os.path.join(d, "sweep_key.txt")).read().strip() if os.path.exists(
        os.path.join(d, "sweep_key.txt")) else "value"
    x = [float(r["value"]) for r in rows]
    fig, axs = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True)
    ax = axs[0][0]
    ax.plot(x, [float(r["pressure_drop_Pa"]) for r in rows], "o-",
            label="pressure drop (mean over the statistics instants)")
    ax.plot(x, [float(r["bed_weight_Pa"]) for r in rows], "k--", label="bed weight / area")
    ax.set_ylabel("Pa")
    ax.legend(fontsize=8)
    ax.set_title("pressure drop")
    ax = axs[0][1]
    ax.plot(x, [float(r["bed_height_m"]) for r in rows], "o-", label="bed height (z90, mean)")
    ax.plot(x, [float(r["packed_height_m"]) for r in rows], "k--", label="packed height")
    ax.set_yscale("log")
    ax.set_ylabel("m")
    ax.legend(fontsize=8)
    ax.set_title("bed height")
    ax = axs[1][0]
    ax.plot(x, [float(r["solids_holdup"]) for r in rows], "o-")
    ax.set_ylabel("solids hold-up")
    ax.set_xlabel(key)
    ax = axs[1][1]
    ax.plot(x, [float(r["exits_per_s"]) for r in rows], "o-")
    ax.set_ylabel("exits per second")
    ax.set_xlabel(key)
    fig.suptitle("Regime map")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "regime_map.png"), dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    out = os.path.join(d, "figures")
    os.makedirs(out, exist_ok=True)
    made = []
    steps = [("orientation.csv", fig_orientation), ("exit_time.csv", fig_exit),
             ("gas.pvd", fig_gas), ("particles.pvd", fig_particles),
             ("sweep_orientation.csv", fig_sweep), ("sweep_regime.csv", fig_regime)]
    for need, fn in steps:
        if os.path.exists(os.path.join(d, need)):
            try:
                fn(d, out)
                made.append(fn.__name__)
            except Exception as e:  # a figure that fails must not hide the others
                print(f"plot_riser.py: {fn.__name__} failed: {e}", file=sys.stderr)
    if os.path.exists(os.path.join(d, "sweep_orientation.csv")):
        # each case of a sweep gets its own figures too
        for sub in sorted(os.listdir(d)):
            if "=" in sub and os.path.isdir(os.path.join(d, sub)):
                sub_out = os.path.join(d, sub, "figures")
                os.makedirs(sub_out, exist_ok=True)
                for need, fn in steps[:4]:
                    if os.path.exists(os.path.join(d, sub, need)):
                        try:
                            fn(os.path.join(d, sub), sub_out)
                        except Exception as e:
                            print(f"plot_riser.py: {sub}: {fn.__name__} failed: {e}",
                                  file=sys.stderr)
    print(f"figures in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
