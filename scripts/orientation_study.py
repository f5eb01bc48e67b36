#!/usr/bin/env python3
"""The orientation study of issue 14: its run list and its report (matchstick).

usage: orientation_study.py plan
       orientation_study.py report DIR [--report FILE] [--batches B] [--quick]

plan    prints the study's runs, one a line: NAME <TAB> riser options (scripts/study runs them
        into DIR/NAME/ with the common options --end-time 5 --stats-from 2 ...).
report  reads DIR/NAME/{summary.json, orientation.csv, orientation_series.csv, exit_time.csv}
        and writes FILE (default docs/orientation-study.md of this tree) with its figures in
        figures/study_*.png next to it. FILE is written under a temporary name and renamed.
        A run that is missing or unreadable is listed as missing. Exits non-zero only when the
        report cannot be made (DIR absent, FILE not writable, a bug).

Statistical errors (the report's "How the errors are computed" says the same):
  - every orientation statistic is a function of pooled counts; the instants of the statistics
    window are split into B contiguous batches (B = 6, at least 3 instants each), the statistic
    is evaluated on each batch's pooled counts (ratio estimators) and SE = sd(batch values)/sqrt(B);
  - tau_int of a group's per-instant fraction by Geyer's initial positive sequence, n_eff =
    n_instants dt / (2 tau_int), a warning where a batch is not longer than 2 tau_int;
  - exit-time ratios by the delta method from count, mean and std (exits independent);
  - across runs (RT, U trends) the runs are independent: weighted least squares, w = 1/SE^2.
Without orientation_series.csv the pooled fractions of orientation.csv are used with no errors.

Needs python3 with numpy and matplotlib (Debian: python3-matplotlib), as scripts/plot_riser.py.
"""
import csv
import json
import math
import os
import sys

import numpy as np

# ---------------------------------------------------------------------------------------------
# The study's runs

BINS = 6
BIN_DEG = 15.0
ISO_THETA = [math.cos(math.radians(a)) - math.cos(math.radians(a + BIN_DEG))
             for a in range(0, 90, 15)]  # 0.034, 0.100, 0.159, 0.207, 0.241, 0.259
ISO_FRONT = [1.0 / 6.0] * BINS
ISO = {"up": ISO_THETA, "front_view": ISO_FRONT, "down": ISO_THETA}
METRIC_LABEL = {"up": "up (folded 3-D θ, u_z > 0)",
                "front_view": "front_view (in-plane angle, photographs' filter)"}

PHYSICS = [  # key, label, riser options
    ("paper", "paper", "--model paper"),
    ("S0", "S = 0", "--model sound --pitching-torque-scale 0"),
    ("S0.25", "S = 0.25", "--model sound --pitching-torque-scale 0.25"),
    ("S0.5", "S = 0.5", "--model sound --pitching-torque-scale 0.5"),
    ("S1", "S = 1", "--model sound --pitching-torque-scale 1"),
]
PHYS_LABEL = {k: l for k, l, _ in PHYSICS}
DEFAULT_PHYS = "S1"
U_MAIN = [5.0, 6.5]
U_ALL = [5.0, 5.5, 6.0, 6.5]
RT_ALL = [6, 8, 10, 12]
RT_DEFAULT = 8
PAPER_RE = {5.0: 166444, 5.5: 183089, 6.0: 199733, 6.5: 216378}
PAPER_WINDOW = [2.1, 2.15, 2.2, 2.25]
RHO_G, MU_G = 1.205, 1.810e-5  # the driver's gas (include/matchstick/core/types.hpp, Gas)


def fmt_u(u):
    return f"{u:g}"


def plan():
    """[(name, U, physics key, RT, riser options)] — 18 runs."""
    runs = []
    for u in U_MAIN:
        for key, _, opt in PHYSICS:
            runs.append((f"U{fmt_u(u)}_{key}", u, key, RT_DEFAULT,
                         f"--inlet-velocity {fmt_u(u)} {opt}"))
    dopt = dict((k, o) for k, _, o in PHYSICS)[DEFAULT_PHYS]
    for u in U_MAIN:
        for rt in RT_ALL:
            if rt != RT_DEFAULT:
                runs.append((f"U{fmt_u(u)}_RT{rt}", u, DEFAULT_PHYS, rt,
                             f"--inlet-velocity {fmt_u(u)} {dopt} --slenderness {rt}"))
    for u in U_ALL:
        if u not in U_MAIN:
            runs.append((f"U{fmt_u(u)}_{DEFAULT_PHYS}", u, DEFAULT_PHYS, RT_DEFAULT,
                         f"--inlet-velocity {fmt_u(u)} {dopt}"))
    return runs


def run_name(u, phys=DEFAULT_PHYS, rt=RT_DEFAULT):
    if rt != RT_DEFAULT:
        return f"U{fmt_u(u)}_RT{rt}"
    return f"U{fmt_u(u)}_{phys}"


# ---------------------------------------------------------------------------------------------
# Reading a run


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return float("nan")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class Run:
    """One run's files. .pooled[g] = counts[6] over the window; .series = (times, {g: [n_t, 6]})
    or None; .exits[region] = dict(count, mean, std, ratio)."""

    def __init__(self, name, u, phys, rt, d):
        self.name, self.u, self.phys, self.rt, self.dir = name, u, phys, rt, d
        self.notes = []
        with open(os.path.join(d, "summary.json")) as f:
            self.summary = json.load(f)  # non-finite numbers are null
        self.groups = []
        self.pooled = {}
        for r in read_csv(os.path.join(d, "orientation.csv")):
            g = r["group"]
            if g not in self.pooled:
                self.groups.append(g)
                self.pooled[g] = np.zeros(BINS)
            b = int(round(num(r["theta_lo_deg"]) / BIN_DEG))
            n, fr = num(r["samples"]), num(r["fraction"])
            self.pooled[g][b] = round(fr * n) if n > 0 and math.isfinite(fr) else 0.0
        self.series = None
        sp = os.path.join(d, "orientation_series.csv")
        if os.path.exists(sp):
            self.series = self._read_series(sp)
            times, counts = self.series
            for g, c in counts.items():  # the series is the truth when present
                tot = c.sum(axis=0)
                if g in self.pooled and abs(tot.sum() - self.pooled[g].sum()) > 0.5:
                    self.notes.append(f"{g}: series total {tot.sum():.0f} ≠ orientation.csv "
                                      f"samples {self.pooled[g].sum():.0f}")
                self.pooled[g] = tot
                if g not in self.groups:
                    self.groups.append(g)
        # derived: the downward-moving cylinders (all − up), not the paper's sample; shown beside
        # it because the rods' drag depends on their attitude, so which rods rise depends on it
        if "all" in self.pooled and "up" in self.pooled:
            self.pooled["down"] = self.pooled["all"] - self.pooled["up"]
            self.groups.append("down")
            if self.series is not None and "all" in self.series[1] and "up" in self.series[1]:
                self.series[1]["down"] = self.series[1]["all"] - self.series[1]["up"]
        self.exits = {}
        ep = os.path.join(d, "exit_time.csv")
        self.exit_has_std = False
        if os.path.exists(ep):
            for r in read_csv(ep):
                self.exits[r["region"]] = dict(count=num(r["count"]), mean=num(r["mean_time_s"]),
                                               ratio=num(r["ratio"]),
                                               std=num(r.get("std_time_s")))
                self.exit_has_std = self.exit_has_std or "std_time_s" in r
        p = self.summary.get("parameters", {})
        self.check_param(p, "inlet_velocity_m_s", u)
        self.check_param(p, "slenderness", rt)
        if phys == "paper":
            if self.summary.get("model") != "paper":
                self.notes.append(f"summary.json model is {self.summary.get('model')}, not paper")
        else:
            self.check_param(p, "pitching_torque_scale", float(phys[1:]))
        if self.series is not None and len(self.series[0]) != num(self.s("statistics_samples")):
            self.notes.append(f"the series has {len(self.series[0])} instants, summary.json "
                              f"statistics_samples {self.s('statistics_samples')}")
        self.dt = num(p.get("stats_every_s"))
        if self.series is not None and len(self.series[0]) > 1:
            self.dt = float(np.median(np.diff(self.series[0])))

    def check_param(self, p, key, want):
        v = num(p.get(key))
        if not (math.isfinite(v) and abs(v - want) < 1e-9):
            self.notes.append(f"summary.json {key} = {p.get(key)}, the plan says {want:g}")

    @staticmethod
    def _read_series(path):
        rows = read_csv(path)
        times = sorted({num(r["time_s"]) for r in rows})
        index = {t: k for k, t in enumerate(times)}
        counts = {}
        for r in rows:
            g = r["group"]
            if g not in counts:
                counts[g] = np.zeros((len(times), BINS))
            b = int(round(num(r["theta_lo_deg"]) / BIN_DEG))
            counts[g][index[num(r["time_s"])], b] += num(r["count"])
        return np.array(times), counts

    # summary fields
    def s(self, *keys):
        v = self.summary
        for k in keys:
            if not isinstance(v, dict) or k not in v:
                return float("nan")
            v = v[k]
        return v

    def n(self, g):
        return float(self.pooled[g].sum()) if g in self.pooled else 0.0

    def instants(self):
        return len(self.series[0]) if self.series is not None else int(
            num(self.s("statistics_samples")))


def load_runs(out):
    runs, missing = {}, []
    for name, u, phys, rt, _ in plan():
        d = os.path.join(out, name)
        if not os.path.exists(os.path.join(d, "summary.json")):
            missing.append((name, "not run: no summary.json"))
            continue
        try:
            runs[name] = Run(name, u, phys, rt, d)
        except (OSError, ValueError, KeyError, IndexError, json.JSONDecodeError) as e:
            missing.append((name, f"unreadable: {type(e).__name__}: {e}"))
    return runs, missing


# ---------------------------------------------------------------------------------------------
# Statistics


class Est:
    """An estimate with its standard error (NaN: unknown)."""

    def __init__(self, v, se=float("nan"), n=0.0, extra=None):
        self.v, self.se, self.n = v, se, n
        self.extra = extra or {}

    def ok(self):
        return math.isfinite(self.v)

    def has_se(self):
        return math.isfinite(self.se)

    def __str__(self):
        return fmt_est(self.v, self.se)


def fmt_est(v, se, digits=3):
    if not math.isfinite(v):
        return "n/a"
    if not math.isfinite(se):
        return f"{v:.{digits}f} (no SE)"
    return f"{v:.{digits}f} ± {se:.{digits}f}"


def batch_slices(n, B):
    """B contiguous batches of n instants, at least 3 instants each; [] when fewer than 2."""
    Bn = min(B, n // 3)
    if Bn < 2:
        return []
    edges = np.linspace(0, n, Bn + 1).round().astype(int)
    return [slice(edges[k], edges[k + 1]) for k in range(Bn)]


def frac(c, bins):
    t = c.sum()
    return float(c[list(bins)].sum() / t) if t > 0 else float("nan")


class Stat:
    """Batch-means evaluation of statistics of one run's counts."""

    def __init__(self, run, B):
        self.run, self.B = run, B
        self.slices = batch_slices(run.instants(), B) if run.series is not None else []

    def pooled(self):
        return self.run.pooled

    def batch_counts(self):
        times, counts = self.run.series
        for s in self.slices:
            yield {g: c[s].sum(axis=0) for g, c in counts.items()}

    def eval(self, fn, n=0.0, floor=0.0):
        """fn(counts dict) -> float; Est with the batch-means SE, at least `floor`."""
        v = fn(self.pooled())
        if not self.slices:
            return Est(v, float("nan"), n)
        vals = np.array([fn(bc) for bc in self.batch_counts()])
        vals = vals[np.isfinite(vals)]
        se = float(np.std(vals, ddof=1) / math.sqrt(len(vals))) if len(vals) >= 2 else float("nan")
        if math.isfinite(floor) and (not math.isfinite(se) or se < floor):
            se = floor if len(vals) >= 2 or floor > 0 else se
        return Est(v, se, n, {"batches": len(vals)})

    def frac(self, g, bins):
        n = self.run.n(g)
        f = frac(self.pooled()[g], bins) if g in self.pooled() else float("nan")
        return self.eval(lambda c: frac(c[g], bins) if g in c else float("nan"), n,
                         binom_se(f, n))

    def diff(self, g1, b1, g2, b2):
        """P_g1(b1) − P_g2(b2), batch-means SE floored at the binomial SE of the two."""
        p = self.pooled()
        f1, f2 = frac(p[g1], b1), frac(p[g2], b2)
        fl = math.hypot(binom_se(f1, self.run.n(g1)), binom_se(f2, self.run.n(g2)))
        return self.eval(lambda c: frac(c[g1], b1) - frac(c[g2], b2), floor=fl)

    def fracs(self, g):
        return [self.frac(g, [b]) for b in range(BINS)]

    def tau(self, g):
        """(tau_int [s], n_eff) of the group's per-instant fractions: the largest over its bins."""
        if self.run.series is None or g not in self.run.series[1]:
            return float("nan"), float("nan")
        c = self.run.series[1][g]
        tot = c.sum(axis=1)
        keep = tot > 0
        if keep.sum() < 10:
            return float("nan"), float("nan")
        taus = []
        for b in range(BINS):
            t = ips_tau(c[keep, b] / tot[keep])
            if math.isfinite(t):
                taus.append(t)
        if not taus:
            return float("nan"), float("nan")
        tau = max(taus) * self.run.dt
        n = self.run.instants()
        return tau, n * self.run.dt / (2.0 * tau)

    def batch_length(self):
        return self.run.instants() * self.run.dt / len(self.slices) if self.slices else float(
            "nan")

    def short_batches(self, g):
        """True when the batches are not longer than 2 tau_int of group g."""
        tau, _ = self.tau(g)
        return bool(self.slices) and math.isfinite(tau) and self.batch_length() <= 2 * tau

    def window(self, g, bins, instants=PAPER_WINDOW):
        """The pooled fraction over the given instants (from the series), with an SE estimated
        from the per-instant sd over the whole window and tau_int (see the report)."""
        if self.run.series is None or g not in self.run.series[1]:
            return Est(float("nan"))
        times, counts = self.run.series
        idx = [int(np.argmin(np.abs(times - t))) for t in instants]
        if any(abs(times[i] - t) > 1e-6 + 0.01 * self.run.dt for i, t in zip(idx, instants)):
            return Est(float("nan"))
        c = counts[g]
        v = frac(c[idx].sum(axis=0), bins)
        tot = c.sum(axis=1)
        keep = tot > 0
        if keep.sum() < 3:
            return Est(v, float("nan"), float(c[idx].sum()))
        f = c[keep][:, bins].sum(axis=1) / tot[keep]
        sd = float(np.std(f, ddof=1))
        tau, _ = self.tau(g)
        m = 2.0 * tau / self.run.dt if math.isfinite(tau) else 1.0
        se = sd * math.sqrt(min(1.0, max(1.0, m) / len(instants)))
        n4 = float(c[idx].sum())
        return Est(v, max(se, binom_se(v, n4)), n4)


def ips_tau(x):
    """Integrated autocorrelation time in instants (Sokal's convention: 1/2 for uncorrelated
    samples) by Geyer's initial positive sequence; NaN for a constant series."""
    x = np.asarray(x, float)
    n = len(x)
    x = x - x.mean()
    g0 = float(np.dot(x, x) / n)
    if not g0 > 0:
        return float("nan")
    gam = np.array([np.dot(x[:n - k], x[k:]) / n for k in range(n)]) / g0
    s = 0.0
    for m in range(n // 2):
        G = gam[2 * m] + (gam[2 * m + 1] if 2 * m + 1 < n else 0.0)
        if G <= 0:
            break
        s += G
    return max(0.5, s - 0.5)


def wls_slope(xs, ests):
    """Slope of v against x over independent runs; weights 1/SE^2 (the SE floored at the
    binomial SE of the pooled samples); unweighted with no SE when an SE is unknown."""
    pts = [(x, e) for x, e in zip(xs, ests) if e.ok()]
    if len(pts) < 2:
        return Est(float("nan"))
    x = np.array([p[0] for p in pts], float)
    y = np.array([p[1].v for p in pts])
    if all(p[1].has_se() for p in pts):
        se = np.array([max(p[1].se, binom_se(p[1].v, p[1].n)) for p in pts])
        w = 1.0 / se ** 2
        xm = np.sum(w * x) / np.sum(w)
        ym = np.sum(w * y) / np.sum(w)
        sxx = np.sum(w * (x - xm) ** 2)
        return Est(float(np.sum(w * (x - xm) * (y - ym)) / sxx), float(1.0 / math.sqrt(sxx)),
                   extra={"points": len(pts)})
    xm, ym = x.mean(), y.mean()
    return Est(float(np.sum((x - xm) * (y - ym)) / np.sum((x - xm) ** 2)), float("nan"),
               extra={"points": len(pts)})


def binom_se(p, n):
    if not n > 0:
        return float("nan")
    p = min(max(p, 0.5 / n), 1 - 0.5 / n)
    return math.sqrt(p * (1 - p) / n)


def diff(a, b):
    se = math.sqrt(a.se ** 2 + b.se ** 2) if a.has_se() and b.has_se() else float("nan")
    return Est(a.v - b.v, se)


def exit_ratio(run, region):
    """Mean exit time of region / R5's, delta-method SE (exits independent)."""
    e, r5 = run.exits.get(region), run.exits.get("R5")
    if not e or not r5 or not (e["count"] > 0 and r5["count"] > 0):
        return Est(float("nan"), n=e["count"] if e else 0.0)
    r = e["mean"] / r5["mean"]
    if region == "R5":
        return Est(1.0, 0.0, e["count"])

    def rel(x):
        return x["std"] / math.sqrt(x["count"]) / x["mean"] if x["count"] >= 2 else float("nan")

    se = r * math.sqrt(rel(e) ** 2 + rel(r5) ** 2)
    return Est(r, se, e["count"], {"n5": r5["count"]})


# ---------------------------------------------------------------------------------------------
# Claims: each returns (verdict, text); verdicts "reproduced", "not reproduced", "opposite", or
# None (cannot be evaluated: text says why).

SIG = 2.0


def above(e):
    """e.v > 2 SE (SE unknown: the point estimate alone, flagged)."""
    se = e.se if e.has_se() else 0.0
    return e.v > SIG * se


def below(e):
    se = e.se if e.has_se() else 0.0
    return e.v < -SIG * se


def flag(*ests):
    """Nothing: an Est without SE prints "(no SE)" itself."""
    return ""


def nfmt(run, g, st):
    tau, neff = st.tau(g)
    s = f"n = {run.n(g):.0f}"
    if math.isfinite(neff):
        s += f", n_eff ≈ {neff:.0f}" + (" ⚠" if st.short_batches(g) else "")
    return s


def claim1(run, st, g):
    if run.n(g) == 0:
        return None, f"0 samples in {g}"
    p = st.frac(g, [0, 1, 2])
    iso = sum(ISO[g][:3])
    if above(Est(p.v - 0.5, p.se)):
        v = "reproduced"
    elif above(Est(iso - p.v, p.se)):
        v = "opposite"
    else:
        v = "not reproduced"
    return v, f"P(0–45°) = {p}{flag(p)}; {nfmt(run, g, st)}"


def claim2(run, st, g):
    if run.n(g) == 0:
        return None, f"0 samples in {g}"
    f = np.array([e.v for e in st.fracs(g)])
    k = max((b for b in range(BINS) if b != 1), key=lambda b: f[b])
    d = st.diff(g, [1], g, [k])
    f1 = st.frac(g, [1])
    if above(d):
        v = "reproduced"
    elif above(Est(ISO[g][1] - f1.v, f1.se)):
        v = "opposite"
    else:
        v = "not reproduced"
    peak = int(np.nanargmax(f))
    return v, (f"P(15–30°) = {f1}; largest bin {bin_label(peak)}; P(15–30°) − P({bin_label(k)}) "
               f"= {d}{flag(d)}; {nfmt(run, g, st)}")


def claim3(run, st, g):
    if run.n(g) == 0:
        return None, f"0 samples in {g}"
    f = np.array([e.v for e in st.fracs(g)])
    i = 1 + int(np.argmin(f[1:5]))
    j = 0 if f[0] >= f[5] else 5
    k = 1 + int(np.argmax(f[1:5]))
    d = st.diff(g, [i], g, [j])
    e = st.diff(g, [j], g, [k])
    f0, f5 = st.frac(g, [0]), st.frac(g, [5])
    if above(d):
        v = "reproduced"
    elif above(e):
        v = "opposite"
    else:
        v = "not reproduced"
    return v, (f"P(0–15°) = {f0}, P(75–90°) = {f5} (isotropic {ISO[g][0]:.3f}, {ISO[g][5]:.3f}); "
               f"lowest middle bin {bin_label(i)} − {bin_label(j)} = {d}{flag(d)}; "
               f"{nfmt(run, g, st)}")


def height_slope(run, st, bins):
    """Slope of the fraction in `bins` against the band's mid-height [1/m] over A1..A6, the bands
    with samples in every batch, weights = their pooled samples (fixed), batch-means SE."""
    lz = num((run.s("parameters", "riser_m") or [0, 0, 3.0])[2]) if isinstance(
        run.s("parameters", "riser_m"), list) else 3.0
    bands = []
    for a in range(6):
        g = f"up_A{a + 1}"
        if run.n(g) <= 0:
            continue
        if st.slices and any(bc[g].sum() <= 0 for bc in st.batch_counts()):
            continue
        bands.append((g, (a + 0.5) * lz / 6.0, run.n(g)))
    if len(bands) < 2:
        return Est(float("nan")), bands
    x = np.array([b[1] for b in bands])
    w = np.array([b[2] for b in bands])
    xm = np.sum(w * x) / np.sum(w)
    sxx = np.sum(w * (x - xm) ** 2)

    def slope(c):
        y = np.array([frac(c[g], bins) for g, _, _ in bands])
        if not np.all(np.isfinite(y)):
            return float("nan")
        return float(np.sum(w * (x - xm) * (y - np.sum(w * y) / np.sum(w))) / sxx)

    return st.eval(slope), bands


def claim4(run, st):
    s15, bands = height_slope(run, st, [1])
    s60, _ = height_slope(run, st, [4, 5])
    if not s15.ok():
        return None, f"fewer than 2 height bands with samples ({', '.join(b[0] for b in bands)})"
    good = [above(s15), below(s60)]
    bad = [below(s15), above(s60)]
    if all(good):
        v = "reproduced"
    elif any(bad) and not any(good):
        v = "opposite"
    else:
        v = "not reproduced"
    used = ", ".join(f"{g} (n = {n:.0f})" for g, _, n in bands)
    return v, (f"slope of P(15–30°) = {fmt_est(s15.v, s15.se, 4)} /m, of P(60–90°) = "
               f"{fmt_est(s60.v, s60.se, 4)} /m{flag(s15, s60)}; bands {used}")


def claim5(run, st):
    if run.n("up_R5") == 0 or run.n("up_R1") == 0:
        return None, f"R5 n = {run.n('up_R5'):.0f}, R1 n = {run.n('up_R1'):.0f}"
    f = np.array([e.v for e in st.fracs("up_R5")])
    i = 0 if f[0] >= f[1] else 1
    k = 2 + int(np.argmax(f[2:]))
    d1 = st.diff("up_R5", [i], "up_R5", [k])
    d2 = st.diff("up_R5", [0, 1], "up_R1", [0, 1])
    p5, p1 = st.frac("up_R5", [0, 1]), st.frac("up_R1", [0, 1])
    if above(d1) and above(d2):
        v = "reproduced"
    elif below(d2):
        v = "opposite"
    else:
        v = "not reproduced"
    return v, (f"R5 largest bin {bin_label(int(np.nanargmax(f)))}, {bin_label(i)} − "
               f"{bin_label(k)} = {d1}; P(0–30°) R5 {p5} vs R1 {p1}, difference {d2}"
               f"{flag(d1, d2)}; R5 n = {run.n('up_R5'):.0f}, R1 n = {run.n('up_R1'):.0f}")


def claim6a(runs, stats, u, g):
    names = [run_name(u, rt=rt) for rt in RT_ALL]
    have = [(rt, n) for rt, n in zip(RT_ALL, names) if n in runs and runs[n].n(g) > 0]
    if len(have) < 2:
        return None, "fewer than 2 RT runs with samples"
    ests = [stats[n].frac(g, [0, 1]) for _, n in have]
    s = wls_slope([rt for rt, _ in have], ests)
    v = "reproduced" if above(s) else "opposite" if below(s) else "not reproduced"
    pts = "; ".join(f"RT {rt}: {e} (n = {e.n:.0f})" for (rt, _), e in zip(have, ests))
    return v, f"slope of P(0–30°) = {fmt_est(s.v, s.se, 4)} per unit RT{flag(s)}; {pts}"


def claim6b(runs, stats, u, g):
    n = run_name(u, rt=RT_ALL[0])
    if n not in runs:
        return None, f"{n} missing"
    run, st = runs[n], stats[n]
    if run.n(g) == 0:
        return None, f"0 samples in {g}"
    f = np.array([e.v for e in st.fracs(g)])
    peak = int(np.nanargmax(f))
    if peak in (2, 3):
        k = max((b for b in range(BINS) if b not in (2, 3)), key=lambda b: f[b])
        d = st.diff(g, [peak], g, [k])
        v = "reproduced" if above(d) else "not reproduced"
    else:
        k = max((b for b in range(BINS) if b != peak), key=lambda b: f[b])
        d = st.diff(g, [peak], g, [k])
        v = "opposite" if peak in (0, 5) and above(d) else "not reproduced"
    return v, (f"RT {RT_ALL[0]}: largest bin {bin_label(peak)} = {f[peak]:.3f}, minus the next "
               f"({bin_label(k)}) {d}{flag(d)}; {nfmt(run, g, st)}")


def claim7(runs, stats, phys, g):
    us = U_ALL if phys == DEFAULT_PHYS else U_MAIN
    names = [(u, run_name(u, phys)) for u in us]
    have = [(u, n) for u, n in names if n in runs and runs[n].n(g) > 0]
    a, b = run_name(U_MAIN[0], phys), run_name(U_MAIN[1], phys)
    if a not in runs or b not in runs or runs[a].n(g) == 0 or runs[b].n(g) == 0:
        return None, f"needs {a} and {b} with samples"
    fa, fb = stats[a].fracs(g), stats[b].fracs(g)
    zs = []
    for x, y in zip(fa, fb):
        d = diff(x, y)
        zs.append(abs(d.v) / d.se if d.has_se() and d.se > 0 else
                  (0.0 if d.v == 0 else float("inf")) if d.has_se() else float("nan"))
    zmax = max(zs) if zs and all(math.isfinite(z) or z == float("inf") for z in zs) else float(
        "nan")
    worst = int(np.argmax([z if math.isfinite(z) else 1e300 for z in zs])) if zs else 0
    s = wls_slope([u for u, _ in have], [stats[n].frac(g, [0, 1, 2]) for _, n in have])
    pts = "; ".join(f"U {fmt_u(u)}: {stats[n].frac(g, [0, 1, 2])}" for u, n in have)
    if not math.isfinite(zmax) or not s.has_se():
        dmax = max(abs(x.v - y.v) for x, y in zip(fa, fb))
        return None, (f"no SE, not decided: largest |ΔP| between {fmt_u(U_MAIN[0])} and "
                      f"{fmt_u(U_MAIN[1])} m/s {dmax:.3f}; P(0–45°) {pts}")
    sig = zmax > SIG or not (abs(s.v) <= SIG * s.se)
    v = "not reproduced" if sig else "reproduced"
    return v, (f"largest |ΔP| / SE between {fmt_u(U_MAIN[0])} and {fmt_u(U_MAIN[1])} m/s: "
               f"{zmax:.1f} in {bin_label(worst)}; slope of P(0–45°) = {fmt_est(s.v, s.se, 4)} "
               f"per m/s; P(0–45°) {pts}")


def claim8(run):
    r = exit_ratio(run, "R1")
    n1 = run.exits.get("R1", {}).get("count", 0)
    n5 = run.exits.get("R5", {}).get("count", 0)
    if not r.ok():
        return None, f"exits R1 n = {n1:.0f}, R5 n = {n5:.0f}"
    d = Est(r.v - 1.0, r.se)
    v = "reproduced" if above(d) else "opposite" if below(d) else "not reproduced"
    why = "" if run.exit_has_std else " (exit_time.csv has no std_time_s)"
    return v, f"R1/R5 = {r}{flag(r)}{why}; exits R1 n = {n1:.0f}, R5 n = {n5:.0f}"


def bin_label(b):
    return f"{b * 15}–{b * 15 + 15}°"


# ---------------------------------------------------------------------------------------------
# Figures


def plt_module():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def savefig(plt, fig, path):
    tmp = path + ".tmp"
    fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    os.replace(tmp, path)


def clipped_err(ests):
    """± SE error bars kept within [0, 1] (a fraction); None when no SE is known."""
    if not any(e.has_se() and e.se > 0 for e in ests):
        return None
    lo = [min(e.se, e.v) if e.has_se() and e.ok() else 0.0 for e in ests]
    hi = [min(e.se, 1.0 - e.v) if e.has_se() and e.ok() else 0.0 for e in ests]
    return [lo, hi]


def bars(ax, entries, iso=None, title=""):
    """entries: [(label, Est per bin, n)] or (label, None, reason) for a missing run; groups with
    0 samples get a '0 samples' legend entry only. Colours by position (C0, C1, ...)."""
    drawn = [e for e in entries if e[1] is not None and e[2] > 0]
    width = 15.0 / (len(entries) + 1)
    for k, (label, ests, n) in enumerate(entries):
        if ests is None:
            ax.bar([0], [0], width=0, color="none", label=f"{label}: {n}")
            continue
        if n <= 0:
            ax.bar([0], [0], width=0, color="none", label=f"{label}: 0 samples")
            continue
        x = [b * 15 + (k + 0.5) * width for b in range(BINS)]
        v = [e.v for e in ests]
        ax.bar(x, v, width=width, align="edge", label=f"{label} (n = {n:.0f})", color=f"C{k}",
               yerr=clipped_err(ests),
               error_kw=dict(elinewidth=0.8, capsize=1.5, ecolor="k"))
    if iso is not None:
        ax.step([0, 15, 30, 45, 60, 75, 90], list(iso) + [iso[-1]], where="post", color="k",
                ls="--", lw=1, label="isotropic")
    ax.set_xticks(range(0, 91, 15))
    ax.set_xlim(0, 90)
    ax.set_ylim(bottom=0)
    ax.set_title(title, fontsize=9)
    if not drawn:
        ax.text(0.5, 0.5, "no samples", transform=ax.transAxes, ha="center")
    ax.legend(fontsize=6)


def fig7(plt, runs, stats, u, path):
    fig, axes = plt.subplots(2, len(PHYSICS), figsize=(3.2 * len(PHYSICS), 6.2), squeeze=False,
                             sharey="row", constrained_layout=True)
    for col, (key, label, _) in enumerate(PHYSICS):
        n = run_name(u, key)
        for row, g in enumerate(["up", "front_view"]):
            ax = axes[row][col]
            if n not in runs:
                ax.text(0.5, 0.5, f"{n}\nmissing", transform=ax.transAxes, ha="center")
                ax.set_title(f"{label}, {g}", fontsize=9)
                continue
            st = stats[n]
            bars(ax, [(g, st.fracs(g), runs[n].n(g))], ISO[g], f"{label}, {g}")
            pw = [st.window(g, [b]) for b in range(BINS)]
            if any(e.ok() for e in pw):
                ax.errorbar([b * 15 + 7.5 for b in range(BINS)], [e.v for e in pw],
                            yerr=clipped_err(pw), fmt="o", mfc="none",
                            color="tab:red", ms=4, lw=0.8, label="2.1–2.25 s (4 inst.)")
                ax.legend(fontsize=6)
            if row == 1:
                ax.set_xlabel("angle [deg]")
    axes[0][0].set_ylabel("fraction (θ, moving up)")
    axes[1][0].set_ylabel("fraction (front view)")
    fig.suptitle(f"Fig. 7: orientation of upward-moving cylinders, U = {fmt_u(u)} m/s", fontsize=10)
    savefig(plt, fig, path)


def fig_groups(plt, runs, stats, u, groups, title, path):
    fig, axes = plt.subplots(1, len(PHYSICS), figsize=(3.4 * len(PHYSICS), 3.6), squeeze=False,
                             sharey="row", constrained_layout=True)
    for col, (key, label, _) in enumerate(PHYSICS):
        ax = axes[0][col]
        n = run_name(u, key)
        if n not in runs:
            ax.text(0.5, 0.5, f"{n}\nmissing", transform=ax.transAxes, ha="center")
            ax.set_title(label, fontsize=9)
            continue
        bars(ax, [(g, stats[n].fracs(g), runs[n].n(g)) for g in groups], ISO_THETA, label)
        ax.set_xlabel("folded θ [deg]")
    axes[0][0].set_ylabel("fraction (upward-moving cylinders)")
    fig.suptitle(f"{title}, U = {fmt_u(u)} m/s", fontsize=10)
    savefig(plt, fig, path)


def fig8(plt, runs, path):
    fig, axes = plt.subplots(1, len(U_MAIN), figsize=(6 * len(U_MAIN), 3.8), squeeze=False,
                             sharey=True, constrained_layout=True)
    regions = [f"R{i}" for i in range(1, 6)]
    for col, u in enumerate(U_MAIN):
        ax = axes[0][col]
        width = 1.0 / (len(PHYSICS) + 1)
        for k, (key, label, _) in enumerate(PHYSICS):
            n = run_name(u, key)
            if n not in runs:
                ax.bar([0], [0], width=0, color="none", label=f"{label}: missing")
                continue
            es = [exit_ratio(runs[n], r) for r in regions]
            x = [i + (k - len(PHYSICS) / 2 + 0.5) * width for i in range(5)]
            ok = [i for i, e in enumerate(es) if e.ok()]
            nt = runs[n].exits.get("all", {}).get("count", 0)
            if not ok:
                ax.bar([0], [0], width=0, color="none", label=f"{label}: 0 samples")
                continue
            ax.bar([x[i] for i in ok], [es[i].v for i in ok], width=width, color=f"C{k}",
                   yerr=[es[i].se if es[i].has_se() else 0 for i in ok],
                   error_kw=dict(elinewidth=0.8, capsize=1.5), label=f"{label} (n = {nt:.0f})")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xticks(range(5))
        ax.set_xticklabels([f"{r}" for r in regions])
        ax.set_xlabel("radial region (R1 centre … R5 wall)")
        ax.set_title(f"U = {fmt_u(u)} m/s", fontsize=9)
        ax.legend(fontsize=6)
    axes[0][0].set_ylabel("mean time to exit / R5's")
    fig.suptitle("Fig. 8: time to the exit by radial region, relative to the near-wall region",
                 fontsize=10)
    savefig(plt, fig, path)


def fig_sweep(plt, runs, stats, entries_of, title, path):
    """entries_of(u) -> [(label, run name)]; rows up / front_view, columns U (or one column)."""
    cols = entries_of
    fig, axes = plt.subplots(2, len(cols), figsize=(5.5 * len(cols), 6.4), squeeze=False,
                             sharey="row", constrained_layout=True)
    for col, (ctitle, entries) in enumerate(cols):
        for row, g in enumerate(["up", "front_view"]):
            ax = axes[row][col]
            es = []
            for label, n in entries:
                if n in runs:
                    es.append((label, stats[n].fracs(g), runs[n].n(g)))
                else:
                    es.append((label, None, "missing"))
            bars(ax, es, ISO[g], f"{ctitle}, {g}")
            if row == 1:
                ax.set_xlabel("angle [deg]")
    axes[0][0].set_ylabel("fraction (θ, moving up)")
    axes[1][0].set_ylabel("fraction (front view)")
    fig.suptitle(title, fontsize=10)
    savefig(plt, fig, path)


# ---------------------------------------------------------------------------------------------
# The report


def reynolds(u, run=None):
    a, b = 0.5, 0.5
    if run is not None and isinstance(run.s("parameters", "riser_m"), list):
        a, b = run.s("parameters", "riser_m")[:2]
    dh = 2 * a * b / (a + b)
    return u * dh * RHO_G / MU_G


def cell(res):
    v, text = res
    if v is None:
        return f"— ({text})"
    return f"**{v}**<br>{text}"


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c).replace("|", "\\|").replace("\n", " ") for c in r) + " |"
            for r in rows]
    return "\n".join(out)


def report(out, path, B, quick):
    runs, missing = load_runs(out)
    stats = {n: Stat(r, B) for n, r in runs.items()}
    figdir = os.path.join(os.path.dirname(os.path.abspath(path)), "figures")
    os.makedirs(figdir, exist_ok=True)
    figs = {}
    plt = plt_module()

    def fig(key, fn, *a):
        name = f"study_{key}.png"
        fn(plt, *a, os.path.join(figdir, name))
        figs[key] = f"figures/{name}"

    for u in U_MAIN:
        fig(f"fig7_U{fmt_u(u)}", fig7, runs, stats, u)
        fig(f"fig9_U{fmt_u(u)}", fig_groups, runs, stats, u, [f"up_A{i}" for i in range(1, 7)],
            "Fig. 9: moving up, by height A1 (bottom) … A6 (top)")
        fig(f"fig10_U{fmt_u(u)}", fig_groups, runs, stats, u, [f"up_R{i}" for i in range(1, 6)],
            "Fig. 10: moving up, by radial region R1 (centre) … R5 (wall)")
    fig("fig8", fig8, runs)
    fig("fig11", fig_sweep, runs, stats,
        [(f"U = {fmt_u(u)} m/s", [(f"RT {rt}", run_name(u, rt=rt)) for rt in RT_ALL])
         for u in U_MAIN], "Fig. 11: slenderness RT = L/d (default physics, S = 1)")
    fig("fig12", fig_sweep, runs, stats,
        [("S = 1", [(f"U {fmt_u(u)} (Re {reynolds(u):.0f})", run_name(u)) for u in U_ALL])],
        "Fig. 12: inlet velocity (default physics, RT 8)")

    L = []
    w = L.append
    w("# The orientation study (issue 14)")
    w("")
    if quick:
        w("> **Quick smoke test** (`scripts/study orientation --quick` or `--smoke`: few "
          "cylinders, a short run; the parameters are listed below). The numbers test the "
          "pipeline; they are not results.")
        w("")
    w(f"Made by `scripts/orientation_study.py` from the runs in `{out}` "
      f"({len(runs)} of {len(plan())} runs present). Every run: "
      + ("a reduced run (see below)"
         if quick else "`--end-time 5 --stats-from 2 --stats-every 0.05`")
      + ", `--write-every 0`, seed 1" + ("" if quick else ", 5000 cylinders")
      + "; physics `paper` = "
      "`--model paper` (isotropic element drag, no torque, no lift), `S = s` = `--model sound "
      "--pitching-torque-scale s` (S = 1 is the default physics).")
    w("")
    seen = {}
    for r in runs.values():
        for key, label in [("particles", "cylinders"), ("end_time_s", "end time [s]"),
                           ("stats_from_s", "statistics from [s]"),
                           ("stats_every_s", "every [s]"), ("seed", "seed")]:
            seen.setdefault(label, set()).add(f"{num(r.s('parameters', key)):g}")
    if seen:
        w("As found in the runs' `summary.json`: "
          + "; ".join(f"{k} {', '.join(sorted(v, key=num))}" for k, v in seen.items()) + ".")
        w("")
    if missing:
        w("**Missing runs:** " + "; ".join(f"`{n}` ({why})" for n, why in missing) + ".")
        w("")
    no_series = sorted(n for n, r in runs.items() if r.series is None)
    if no_series:
        w("**No `orientation_series.csv`** in " + ", ".join(f"`{n}`" for n in no_series)
          + ": those runs use the pooled fractions of `orientation.csv` with **no error bars**; "
          "their claims are decided on the point estimates (marked \"no SE\").")
        w("")
    no_std = sorted(n for n, r in runs.items() if r.exits and not r.exit_has_std)
    if no_std:
        w("**No `std_time_s`** in the `exit_time.csv` of " + ", ".join(f"`{n}`" for n in no_std)
          + ": their exit-time ratios have no error bars.")
        w("")
    notes = [(n, x) for n, r in runs.items() for x in r.notes]
    if notes:
        w("**Checks:** " + "; ".join(f"`{n}`: {x}" for n, x in notes) + ".")
        w("")

    # --- runs
    w("## The runs")
    w("")
    rows = []
    for name, u, phys, rt, opt in plan():
        if name not in runs:
            rows.append([f"`{name}`", fmt_u(u), PHYS_LABEL[phys], rt, "missing", "", "", "", ""])
            continue
        r = runs[name]
        t = num(r.s("simulated_time_s"))
        # real cylinders (x parcel-weight; summaries before parcels have only the simulated)
        real = "real_cylinders_exited" in r.summary
        ex = num(r.s("real_cylinders_exited" if real else "particles_exited"))
        rows.append([f"`{name}`", fmt_u(u), PHYS_LABEL[phys], rt,
                     f"{num(r.s('real_cylinders_in_riser' if real else 'particles_in_riser')):.0f}",
                     f"{ex / t:.1f}" if t > 0 else "n/a",
                     f"{num(r.s('bed', 'height_m')):.3f}", r.instants(),
                     f"{num(r.s('wall_time_s')):.0f}"])
    w(md_table(["run", "U [m/s]", "physics", "RT", "cylinders in riser", "exits per s",
                "bed height [m]", "statistics instants", "wall time [s]"], rows))
    w("")
    w("Exits per second = `real_cylinders_exited` / `simulated_time_s` of `summary.json`: the count "
      "is cumulative from t = 0 (start-up included), as the sweep's regime map counts it. Bed "
      "height = `bed.height_m` (90th percentile of the centroid heights, at the end).")
    w("")
    w(md_table(["U [m/s]", "Re = U D_h ρ/μ (driver's gas)", "paper's Re"],
               [[fmt_u(u), f"{reynolds(u):.0f}", PAPER_RE[u]] for u in U_ALL]))
    w("")
    w(f"D_h = 0.5 m, ρ = {RHO_G} kg/m³, μ = {MU_G:.3g} Pa s. The paper's values correspond to "
      f"ν = {0.5 * 5 / PAPER_RE[5.0]:.4g} m²/s (ours: {MU_G / RHO_G:.4g}).")
    w("")

    # --- errors
    w("## How the errors are computed")
    w("")
    w(f"- Every orientation number is a function of pooled counts (cylinder-instants per 15° "
      f"bin). The instants of the statistics window (from `orientation_series.csv`) are split "
      f"into B = {B} contiguous batches (fewer if there are not 3 instants per batch; no SE with "
      f"fewer than 2 batches); the statistic is evaluated on each batch's pooled counts (a ratio "
      f"estimator: a batch's fraction = its bin count / its group count) and "
      f"SE = sd(batch values)/√B. Differences and trends within a run (claims 2, 3, 4, 5) are "
      f"evaluated per batch the same way, so the correlation between bins, groups and heights "
      f"at the same instants is included.")
    w("- Samples at successive instants are correlated. τ_int of a group = the largest over its "
      "bins of the integrated autocorrelation time of the per-instant fraction f_t = "
      "count_t(bin)/count_t(group) (Geyer's initial positive sequence, Sokal's convention: "
      "Δt/2 for uncorrelated instants; instants where the group is empty are skipped; not "
      "estimated below 10 instants). n_eff = n_instants Δt/(2 τ_int) is the effective number of "
      "independent instants, shown next to the raw cylinder-sample count n. ⚠ marks a group "
      "whose batches are not longer than 2 τ_int (the batch SE is then too small).")
    w("- The paper's own window (the four instants 2.1, 2.15, 2.2, 2.25 s) is taken from the "
      "series; its SE is estimated as sd_t · √(min(1, max(1, 2τ_int/Δt)/4)), sd_t the sd of "
      "the per-instant fraction over the whole window (4 instants are too few for batches).")
    w("- Exit-time ratio R_i/R5 = mean_i/mean_5, SE by the delta method: "
      "SE = ratio · √((s_i/√n_i/mean_i)² + (s_5/√n_5/mean_5)²), s the `std_time_s` of "
      "`exit_time.csv`. The exits are treated as independent. The exit times are those of every "
      "exit since t = 0 (the start-up included), as `exit_time.csv` records them.")
    w("- Trends across runs (RT, U) use the runs as independent: weighted least squares with "
      "w = 1/SE² (SE floored at the binomial SE of the pooled count); the slope's SE = "
      "1/√Σw(x − x̄)². Within a run the height trend weights each band by its pooled samples.")
    w("- Every SE of a fraction (or of a difference of fractions) is floored at the binomial SE "
      "of the pooled counts, √(p(1 − p)/n) with p kept within [0.5/n, 1 − 0.5/n]: the batch "
      "SE of a nearly empty bin can be 0, and correlated samples never do better than "
      "independent ones.")
    w("")
    qrows = []
    for name, *_ in plan():
        if name not in runs:
            continue
        r, st = runs[name], stats[name]
        nb = len(st.slices)
        blen = st.batch_length()
        for g in ["up", "front_view"]:
            tau, neff = st.tau(g)
            warn = " ⚠" if st.short_batches(g) else ""
            qrows.append([f"`{name}`", g, f"{r.n(g):.0f}", r.instants(), nb,
                          f"{blen:.2f}" if nb else "—",
                          f"{tau:.3f}{warn}" if math.isfinite(tau) else "n/a",
                          f"{neff:.1f}" if math.isfinite(neff) else "n/a"])
    w("Per run and group: cylinder-samples n, instants, batches B and their length, τ_int, "
      "n_eff (the other groups are in the claim cells).")
    w("")
    w(md_table(["run", "group", "n (cylinder-instants)", "instants", "B", "batch length [s]",
                "τ_int [s]", "n_eff (instants)"], qrows))
    w("")

    # --- claims
    w("## The paper's claims against each model")
    w("")
    w("Each cell: the verdict, the number(s) ± SE, the sample counts. Rules (SE as above, "
      "\"significant\" = more than 2 SE; a cell marked \"no SE\" is decided on the point "
      "estimate):")
    w("")
    w("1. *The majority of upward-moving cylinders at 0–45°.* P = P(0–45°). **reproduced** if "
      "P − 0.5 > 2 SE; **opposite** if the isotropic value (0.293 for θ, 0.5 for front_view) − "
      "P > 2 SE; else **not reproduced**.")
    w("2. *The peak at 15–30°.* **reproduced** if P(15–30°) exceeds the largest other bin by "
      "more than 2 SE (of the difference); **opposite** if P(15–30°) is below its isotropic "
      "value (0.100 for θ, 1/6 for front_view) by more than 2 SE; else **not reproduced**.")
    w("3. *Few near horizontal or upright (0–15° and 75–90° the lowest bins).* With j the larger "
      "of the two end bins and i the smallest of the four middle bins: **reproduced** if "
      "P(i) − P(j) > 2 SE; **opposite** if P(j) exceeds the largest middle bin by more than "
      "2 SE (an end bin is the peak); else **not reproduced**. P(0–15°), P(75–90°) and the "
      "isotropic values are shown. (For θ the isotropic distribution itself peaks at 75–90°.)")
    w("4. *More small angles higher up* (the 15–30° share increases with height, the 60–90° "
      "share decreases). Linear trends of P(15–30°) and P(60–90°) against the band's "
      "mid-height over up_A1…up_A6 (the upward-moving cylinders of each height band, as the paper counts them), the bands with samples in every batch, weights = their pooled "
      "samples, SE by batches. **reproduced** if slope(15–30°) > 2 SE and slope(60–90°) < −2 SE; "
      "**opposite** if either is significant the other way and neither the paper's way; else "
      "**not reproduced**. Folded θ only.")
    w("5. *A near-wall peak at 0–30°.* In the upward-moving cylinders of the regions (up_R5 near "
      "the wall, up_R1 the centre). **reproduced** if up_R5's largest bin is in 0–30° and "
      "exceeds its largest bin above 30° by more than 2 SE, and P_R5(0–30°) − P_R1(0–30°) > "
      "2 SE; **opposite** if P_R5(0–30°) − P_R1(0–30°) < −2 SE; else **not reproduced**. "
      "Folded θ only.")
    w("6. *Slenderness.* (a) As RT increases the 0–30° share increases (the broad-angle share, "
      "its complement, decreases): the weighted slope of P(0–30°) over RT 6, 8, 10, 12 "
      "(independent runs); **reproduced** if > 2 SE, **opposite** if < −2 SE, else **not "
      "reproduced**. (b) For small RT a single hump peaking near 45°: at RT 6, **reproduced** if "
      "the largest bin is 30–45° or 45–60° and exceeds every bin outside 30–60° by more than "
      "2 SE; **opposite** if the largest bin is an end bin (0–15° or 75–90°) and exceeds the "
      "next by more than 2 SE; else **not reproduced**. Only the default physics (S = 1) has RT "
      "runs.")
    w("7. *Velocity: marginal effect.* **reproduced** if no 15° bin differs between 5 and "
      "6.5 m/s by more than 2 SE (of the difference) and the weighted slope of P(0–45°) over "
      "U (5, 6.5; for S = 1 5, 5.5, 6, 6.5) is within 2 SE of zero; else **not reproduced** "
      "(no \"opposite\" for a null claim; not decided without SEs). With six bins a spurious 2 SE difference is not "
      "rare (≈ 25 % for independent bins).")
    w("8. *Exit-time ratio (Fig. 8): the time to the exit increases with the distance from the "
      "wall, R1/R5 > 1.* **reproduced** if R1/R5 − 1 > 2 SE; **opposite** if 1 − R1/R5 > 2 SE; "
      "else **not reproduced**.")
    w("")
    w("Claims 1–3, 6 and 7 are evaluated in `up` (the paper's simulation metric: folded 3-D θ "
      "of upward-moving cylinders) and in `front_view` (the paper's photographs: upward-moving "
      "cylinders whose projection on the front wall is ≥ 90 % of L, in-plane angle, isotropic "
      "1/6 per bin); 4 and 5 in θ only, in the upward-moving cylinders of each height band or region (up_A*, up_R*; the driver has no front_view split by height or region); 8 has no angle.")
    w("")
    header = ["claim"] + [PHYS_LABEL[k] for k, _, _ in PHYSICS]
    for u in U_MAIN:
        w(f"### U = {fmt_u(u)} m/s")
        w("")
        rows = []
        per_run = [
            ("1. majority at 0–45° (up)", lambda r, s: claim1(r, s, "up")),
            ("1. majority at 0–45° (front_view)", lambda r, s: claim1(r, s, "front_view")),
            ("2. peak at 15–30° (up)", lambda r, s: claim2(r, s, "up")),
            ("2. peak at 15–30° (front_view)", lambda r, s: claim2(r, s, "front_view")),
            ("3. few at 0–15° and 75–90° (up)", lambda r, s: claim3(r, s, "up")),
            ("3. few at 0–15° and 75–90° (front_view)", lambda r, s: claim3(r, s, "front_view")),
            ("(for comparison, not the paper's sample) 1. on the downward-moving (θ)",
             lambda r, s: claim1(r, s, "down")),
            ("(for comparison) 2. on the downward-moving (θ)", lambda r, s: claim2(r, s, "down")),
            ("4. more small angles higher up (θ, up_A1–A6)", claim4),
            ("5. near-wall peak at 0–30° (θ, up_R5 vs up_R1)", claim5),
        ]
        for label, fn in per_run:
            row = [label]
            for key, _, _ in PHYSICS:
                n = run_name(u, key)
                row.append(cell(fn(runs[n], stats[n])) if n in runs else "— (missing)")
            rows.append(row)
        for label, fn in [("6a. 0–30° share grows with RT (up)", lambda: claim6a(runs, stats, u, "up")),
                          ("6a. 0–30° share grows with RT (front_view)",
                           lambda: claim6a(runs, stats, u, "front_view")),
                          ("6b. RT 6: single hump near 45° (up)",
                           lambda: claim6b(runs, stats, u, "up")),
                          ("6b. RT 6: single hump near 45° (front_view)",
                           lambda: claim6b(runs, stats, u, "front_view"))]:
            rows.append([label] + ["— (RT runs at S = 1 only)" if k != DEFAULT_PHYS else cell(fn())
                                   for k, _, _ in PHYSICS])
        row = ["8. exit-time ratio R1/R5 > 1"]
        for key, _, _ in PHYSICS:
            n = run_name(u, key)
            row.append(cell(claim8(runs[n])) if n in runs else "— (missing)")
        rows.append(row)
        w(md_table(header, rows))
        w("")
    w(f"### Velocity (U = {fmt_u(U_MAIN[0])} … {fmt_u(U_MAIN[1])} m/s)")
    w("")
    rows = []
    for g in ["up", "front_view"]:
        rows.append([f"7. marginal velocity effect ({g})"]
                    + [cell(claim7(runs, stats, k, g)) for k, _, _ in PHYSICS])
    w(md_table(header, rows))
    w("")

    # --- the paper's 4-instant window
    w("## The paper's window (2.1–2.25 s, 4 instants) beside 2–5 s")
    w("")
    rows = []
    for name, *_ in plan():
        if name not in runs:
            continue
        st = stats[name]
        row = [f"`{name}`"]
        for g, bins in [("up", [0, 1, 2]), ("up", [1]), ("front_view", [0, 1, 2])]:
            row += [str(st.frac(g, bins)), str(st.window(g, bins))]
        rows.append(row)
    w(md_table(["run", "up P(0–45°) window", "up P(0–45°) 4 inst.", "up P(15–30°) window",
                "up P(15–30°) 4 inst.", "front_view P(0–45°) window",
                "front_view P(0–45°) 4 inst."], rows))
    w("")
    w("\"n/a\" in the 4-instant columns: those instants are not in the run's series (or it has "
      "no series).")
    w("")

    # --- figures
    w("## Figures")
    w("")
    w("Bars: the statistics window, error bars ± 1 SE (batch means); dashed: isotropic rods "
      "(θ: 0.034, 0.100, 0.159, 0.207, 0.241, 0.259; front_view: 1/6 per bin); red circles in "
      "Fig. 7: the paper's 4 instants. n in the legends = cylinder-instants; a group with no "
      "sample is listed as \"0 samples\" and not drawn. Figs. 9 and 10 hold the upward-moving "
      "cylinders of each band or region (up_A*, up_R*) in folded θ.")
    w("")
    for key, cap in [("fig7_U5", "Fig. 7, U = 5 m/s"), ("fig7_U6.5", "Fig. 7, U = 6.5 m/s"),
                     ("fig8", "Fig. 8: exit-time ratio"),
                     ("fig9_U5", "Fig. 9: heights, U = 5 m/s"),
                     ("fig9_U6.5", "Fig. 9: heights, U = 6.5 m/s"),
                     ("fig10_U5", "Fig. 10: radial regions, U = 5 m/s"),
                     ("fig10_U6.5", "Fig. 10: radial regions, U = 6.5 m/s"),
                     ("fig11", "Fig. 11: slenderness"), ("fig12", "Fig. 12: velocity")]:
        w(f"![{cap}]({figs[key]})")
        w("")

    w("## Discussion")
    w("")
    # the discussion is written by hand from the full study (same seed: the same numbers on any
    # machine and thread count) and kept beside the report, so a rerun keeps it
    disc = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs",
                        "orientation-study-discussion.md")
    if not quick and os.path.isfile(disc):
        with open(disc) as f:
            w(f.read().rstrip("\n"))
    else:
        w("(No discussion: " + ("a quick run." if quick else "docs/orientation-study-discussion.md "
                                "is missing.") + ")")
    w("")
    w("## How to reproduce")
    w("")
    w("```")
    w("scripts/study orientation            # 18 runs into out/study/, then this report")
    w("scripts/study orientation --jobs 2   # two runs at a time, --threads 1 each")
    w("scripts/study orientation --quick --out /tmp/study-quick   # smoke test, report there")
    w("```")
    w("")
    w("A run whose `summary.json` exists is skipped (the study resumes). "
      "`scripts/orientation_study.py report out/study` remakes the report from the runs.")
    w("")

    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(L))
    os.replace(tmp, path)
    print(f"orientation_study: {path} ({len(runs)} runs, {len(missing)} missing), figures in "
          f"{figdir}")


def main(argv):
    if len(argv) >= 2 and argv[1] == "plan" and len(argv) == 2:
        for name, _, _, _, opt in plan():
            print(f"{name}\t{opt}")
        return 0
    if len(argv) >= 3 and argv[1] == "report":
        out = argv[2]
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        path = os.path.join(root, "docs", "orientation-study.md")
        B, quick = 6, False
        k = 3
        while k < len(argv):
            a = argv[k]
            if a == "--report" and k + 1 < len(argv):
                path, k = argv[k + 1], k + 1
            elif a == "--batches" and k + 1 < len(argv):
                B, k = int(argv[k + 1]), k + 1
            elif a == "--quick":
                quick = True
            else:
                print(__doc__, file=sys.stderr)
                return 2
            k += 1
        if not os.path.isdir(out):
            print(f"orientation_study: {out} is not a directory", file=sys.stderr)
            return 1
        report(out, path, B, quick)
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
