"""The figures. Each figure function takes a Context and returns the paths it
wrote (PNG, SVG and the CSV of what it drew), or raises Skip with a one-line
reason when the runs cannot support it.

Panels: runs are grouped by (trajectory class, experiment name); each group is
a panel (the paper's rows), ordered line, sine, chevron, then other classes.
Runs of one experiment share a panel: box plots pool their individuals (one
box per generation; with several runs each run's median is drawn on top as a
line), line plots draw one line per run.
"""

import math
from collections import OrderedDict

import numpy as np

from . import output
from .output import BLUE, RED, RUN_COLOURS, DOUBLE_COLUMN_IN, SINGLE_COLUMN_IN
from .schema import CHAMPIONS, GENES, TRAJECTORY_ORDER
from .stats import BOX_FIELDS, box_stats, histogram, quartiles, share, worst_for_nonfinite

# Scores above CLIP (failed flights score 1e9) are drawn at CLIP; the CSVs
# keep the true values.
CLIP = 1e4
TRADEOFF_GENERATIONS = (5, 10, 20, 50)
RUN_MARKERS = ("o", "s", "^", "v", "D", "P")
ACC_TRAIN, ACC_HELD_OUT, ACC_MAJORITY = "#d9822b", "#2b8a3e", "#7b3fa0"
GENE_BINS = 20
HIST_BINS = 40


class Skip(Exception):
    """The runs cannot support a figure; the message says why (one line)."""


class Panel:
    def __init__(self, trajectory, experiment, runs):
        self.trajectory = trajectory
        self.experiment = experiment
        self.runs = runs
        n = len(runs)
        self.title = "%s (%s%s)" % (trajectory, experiment, ", %d runs" % n if n > 1 else "")

    @property
    def generations(self):
        return max(len(r.generations) for r in self.runs)


def make_panels(runs):
    groups = OrderedDict()
    for r in runs:
        groups.setdefault((r.trajectory, r.name), []).append(r)

    def order(key):
        t, name = key
        return (TRAJECTORY_ORDER.index(t) if t in TRAJECTORY_ORDER else len(TRAJECTORY_ORDER), t, name)

    return [Panel(t, name, groups[(t, name)]) for (t, name) in sorted(groups, key=order)]


class Context:
    def __init__(self, runs, out_dir, dpi):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.figure
        import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)
        self.mpl = matplotlib
        self.Figure = matplotlib.figure.Figure
        self.runs = runs
        self.panels = make_panels(runs)
        self.out_dir = out_dir
        self.dpi = dpi
        self.colour = {r.label: RUN_COLOURS[i % len(RUN_COLOURS)] for i, r in enumerate(runs)}

    def figure(self, width, height):
        return self.Figure(figsize=(width, height), layout="constrained")

    def save(self, fig, name):
        return output.save_figure(fig, self.out_dir, name, self.dpi)

    def csv(self, name, header, rows):
        import os
        return output.write_csv(os.path.join(self.out_dir, name + ".csv"), header, rows)


def _style(ctx):
    return ctx.mpl.rc_context(output.STYLE)


def _need_generations(ctx, minimum=1):
    if not any(len(r.generations) >= minimum for r in ctx.runs):
        raise Skip("no generation recorded yet")


def _integer_ticks(ctx, ax):
    ax.xaxis.set_major_locator(ctx.mpl.ticker.MaxNLocator(integer=True, nbins=10, steps=[1, 2, 5, 10]))


def _clip(v):
    return max(-CLIP, min(CLIP, v))


def _symlog(ctx, ax, axis="y", lo=None, hi=None):
    """A symlog axis, linear in [−1, 1], ticks as plain numbers below 10⁴;
    limits from the drawn range [lo, hi] when given."""
    (ax.set_yscale if axis == "y" else ax.set_xscale)("symlog", linthresh=1.0, linscale=0.8)
    which = ax.yaxis if axis == "y" else ax.xaxis

    def fmt(v, _pos):
        if v == 0:
            return "0"
        if abs(v) < 1e4:
            return "%g" % v
        return "%s10$^{%d}$" % ("−" if v < 0 else "", round(math.log10(abs(v))))

    which.set_major_formatter(ctx.mpl.ticker.FuncFormatter(fmt))
    if lo is not None and hi is not None:
        def pad(v, up):
            if abs(v) <= 1:
                return v + (0.25 if up else -0.25)
            return v * 2.0 if (v > 0) == up else v / 2.0
        lo, hi = pad(lo, False), pad(hi, True)
        (ax.set_ylim if axis == "y" else ax.set_xlim)(lo, hi)
        # Decades (and 0 when the range crosses it), at most 7 of them.
        ticks = [t for t in [-(10.0 ** k) for k in range(6, -1, -1)] + [0.0] + [10.0 ** k for k in range(7)]
                 if lo <= t <= hi and (t != 0.0 or lo < 0)]
        while len(ticks) > 7:
            ticks = ticks[::2]
        which.set_major_locator(ctx.mpl.ticker.FixedLocator(ticks))
        which.set_minor_locator(ctx.mpl.ticker.NullLocator())


def _legend_row(ctx, fig, gridspec_row, handles, ncol):
    """A legend in its own row of the figure's grid, under every column."""
    ax = fig.add_subplot(gridspec_row)
    ax.set_axis_off()
    ax.legend(handles=handles, loc="center", ncol=ncol, frameon=False)


def _draw_boxes(ax, boxes, positions, colour, clip):
    """Box plots from precomputed statistics (the CSV's), display-clipped."""
    c = _clip if clip else (lambda v: v)
    stats = [{"med": c(b["median"]), "q1": c(b["q1"]), "q3": c(b["q3"]), "whislo": c(b["whislo"]),
              "whishi": c(b["whishi"]), "fliers": [c(v) for v in b["_flier_values"]]} for b in boxes]
    if not stats:
        return
    ax.bxp(stats, positions=positions, widths=0.36, patch_artist=True, manage_ticks=False,
           boxprops={"facecolor": colour, "edgecolor": colour, "alpha": 0.55, "linewidth": 0.5},
           medianprops={"color": "black", "linewidth": 0.7},
           whiskerprops={"color": colour, "linewidth": 0.5}, capprops={"color": colour, "linewidth": 0.5},
           flierprops={"marker": ".", "markersize": 2.0, "markerfacecolor": colour,
                       "markeredgecolor": colour, "alpha": 0.7})


# --- fitness and genetic: F and Υ per generation (paper Figs. 3 and 4)

def _score_boxes(ctx, score, fig_name, title):
    _need_generations(ctx)
    pop_k, off_k = {"F": (1, 2), "Y": (3, 4)}[score]
    symbol = {"F": "F", "Y": "Υ"}[score]
    header = ("panel", "trajectory", "experiment", "run", "generation", "group") + BOX_FIELDS + ("kappa",)
    rows = []
    clipped = False
    with _style(ctx):
        n = len(ctx.panels)
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.4 + 1.75 * n)
        axes = fig.subplots(n, 1, squeeze=False)[:, 0]
        for ax, panel in zip(axes, ctx.panels):
            kappa = panel.runs[0].kappa
            pooled = {"population": [], "new": []}
            for g in range(panel.generations):
                per_run = []
                for r in panel.runs:
                    if g < len(r.generations):
                        gen = r.generations[g]
                        per_run.append((r, [p[pop_k] for p in gen.population], [o[off_k] for o in gen.offspring]))
                for group, k in (("population", 1), ("new", 2)):
                    vals = [v for pr in per_run for v in pr[k]]
                    a, bad = worst_for_nonfinite(vals)
                    b = box_stats(a, bad)
                    if b is None:
                        continue
                    clipped |= b["max"] > CLIP or b["min"] < -CLIP
                    pooled[group].append((g, b))
                    label = panel.runs[0].label if len(panel.runs) == 1 else "pooled"
                    rows.append((panel.title, panel.trajectory, panel.experiment, label, g, group)
                                + tuple(b[f] for f in BOX_FIELDS) + (kappa,))
                    if len(panel.runs) > 1:
                        for r, pop, new in per_run:
                            a1, bad1 = worst_for_nonfinite(pop if k == 1 else new)
                            b1 = box_stats(a1, bad1)
                            if b1 is not None:
                                rows.append((panel.title, panel.trajectory, panel.experiment, r.label, g, group)
                                            + tuple(b1[f] for f in BOX_FIELDS) + (kappa,))
            for group, colour, dx in (("population", BLUE, -0.2), ("new", RED, 0.2)):
                _draw_boxes(ax, [b for _, b in pooled[group]], [g + dx for g, _ in pooled[group]], colour, True)
            if len(panel.runs) > 1:
                for r in panel.runs:
                    meds = [(g, np.median(worst_for_nonfinite([p[pop_k] for p in gen.population])[0]))
                            for g, gen in enumerate(r.generations) if gen.population]
                    ax.plot([m[0] for m in meds], [_clip(m[1]) for m in meds], color=ctx.colour[r.label],
                            lw=0.7, marker=".", ms=2, label="population median, " + r.label)
            ax.axhline(kappa, color="black", ls="--", lw=0.8, label="κ = %g" % kappa)
            drawn = [_clip(v) for grp in pooled.values() for _, b in grp
                     for v in [b["min"], b["max"]]] + [kappa]
            _symlog(ctx, ax, "y", min(drawn), max(drawn))
            ax.set_xlim(-0.7, panel.generations - 0.3)
            _integer_ticks(ctx, ax)
            ax.set_title(panel.title)
            ax.grid(axis="y")
        for ax in axes:
            ax.set_ylabel(symbol + " (symlog: linear in [−1, 1])" + ("\n> 10⁴ drawn at 10⁴" if clipped else ""))
        axes[-1].set_xlabel("generation")
        P = ctx.mpl.patches.Patch
        handles = [P(facecolor=BLUE, alpha=0.55, label="population"), P(facecolor=RED, alpha=0.55,
                                                                          label="new chromosomes")]
        h, _ = axes[0].get_legend_handles_labels()
        axes[-1].legend(handles=handles + h, loc="upper center", bbox_to_anchor=(0.5, -0.3),
                        ncol=min(5, 2 + len(h)))
        fig.suptitle(title)
        paths = ctx.save(fig, fig_name)
    paths.append(ctx.csv(fig_name, header, rows))
    return paths


def fig_fitness(ctx):
    return _score_boxes(ctx, "F", "fitness", "Flocking loss F per generation")


def fig_genetic(ctx):
    return _score_boxes(ctx, "Y", "genetic", "Genetic loss Υ per generation")


# --- privacy: P of the population and the discriminator's accuracy (Fig. 5)

def fig_privacy(ctx):
    _need_generations(ctx)
    header = ("panel", "trajectory", "experiment", "run", "generation") + BOX_FIELDS
    acc_header = ("panel", "run", "generation", "train_accuracy", "held_out_accuracy", "held_out_windows",
                  "majority_share", "chance")
    rows, acc_rows = [], []
    with _style(ctx):
        n = len(ctx.panels)
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.4 + 1.75 * n)
        axes = fig.subplots(n, 1, squeeze=False)[:, 0]
        for ax, panel in zip(axes, ctx.panels):
            boxes = []
            for g in range(panel.generations):
                vals = [p[2] for r in panel.runs if g < len(r.generations) for p in r.generations[g].population]
                a = np.asarray(vals, dtype=float)
                b = box_stats(a[np.isfinite(a)], int((~np.isfinite(a)).sum()))
                if b is None:
                    continue
                boxes.append((g, b))
                label = panel.runs[0].label if len(panel.runs) == 1 else "pooled"
                rows.append((panel.title, panel.trajectory, panel.experiment, label, g)
                            + tuple(b[f] for f in BOX_FIELDS))
            _draw_boxes(ax, [b for _, b in boxes], [g for g, _ in boxes], BLUE, False)
            ax.set_ylim(-0.02, 1.05)
            ax.set_ylabel("P = 1/(cross-entropy + γ)")
            ax.set_xlim(-0.7, panel.generations - 0.3)
            _integer_ticks(ctx, ax)
            ax.set_title(panel.title)
            acc = ax.twinx()
            multi = len(panel.runs) > 1
            for i, r in enumerate(panel.runs):
                gs = [g.generation for g in r.generations]
                for g in r.generations:
                    acc_rows.append((panel.title, r.label, g.generation, g.train_accuracy, g.held_out_accuracy,
                                     g.held_out_windows, g.majority_share, g.chance))
                mk = RUN_MARKERS[i % len(RUN_MARKERS)] if multi else None
                acc.plot(gs, [g.train_accuracy for g in r.generations], color=ACC_TRAIN, lw=1.0, marker=mk, ms=2)
                acc.plot(gs, [g.held_out_accuracy for g in r.generations], color=ACC_HELD_OUT, lw=1.0, ls="--",
                         marker=mk or ".", ms=2.5)
                acc.plot(gs, [g.majority_share for g in r.generations], color=ACC_MAJORITY, lw=0.7, ls="-.",
                         marker=mk, ms=2)
            acc.axhline(panel.runs[0].chance, color="black", ls=":", lw=0.9)
            acc.set_ylim(-0.02, 1.05)
            acc.set_ylabel("discriminator accuracy")
            if multi:
                L = ctx.mpl.lines.Line2D
                acc.legend(handles=[L([], [], color="grey", marker=RUN_MARKERS[i % len(RUN_MARKERS)], ms=3, lw=0.6,
                                      label=r.label) for i, r in enumerate(panel.runs)],
                           loc="lower right", title="runs", fontsize=5.5, title_fontsize=5.5)
        axes[-1].set_xlabel("generation")
        L = ctx.mpl.lines.Line2D
        handles = [ctx.mpl.patches.Patch(facecolor=BLUE, alpha=0.55, label="P of the population (left axis)"),
                   L([], [], color=ACC_TRAIN, lw=1.0, label="training accuracy (archive)"),
                   L([], [], color=ACC_HELD_OUT, lw=1.0, ls="--", marker=".", ms=2.5,
                     label="held-out accuracy (the generation's new flights)"),
                   L([], [], color=ACC_MAJORITY, lw=0.7, ls="-.",
                     label="share of the archive's most common leader"),
                   L([], [], color="black", ls=":", lw=0.9, label="chance (1/N)")]
        axes[-1].legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=3)
        fig.suptitle("Privacy loss P and the discriminator's accuracy per generation")
        paths = ctx.save(fig, "privacy")
    paths.append(ctx.csv("privacy", header, rows))
    paths.append(ctx.csv("privacy-accuracy", acc_header, acc_rows))
    return paths


# --- tradeoff: F against P at generations 5, 10, 20, 50 (Fig. 6)

def fig_tradeoff(ctx):
    reached = max(len(r.generations) for r in ctx.runs) - 1 if ctx.runs else -1
    snaps = [g for g in TRADEOFF_GENERATIONS if g <= reached]
    if not snaps:
        raise Skip("needs generation %d (the runs reached %d)" % (TRADEOFF_GENERATIONS[0], max(reached, 0)))
    header = ("panel", "run", "up_to_generation", "task_id", "generation", "F", "P", "P_pretrained")
    rows = []
    any_pretrained = False
    with _style(ctx):
        n, m = len(ctx.panels), len(snaps)
        fig = ctx.figure(DOUBLE_COLUMN_IN if m > 1 else SINGLE_COLUMN_IN + 0.6, 0.7 + 1.6 * n)
        gs = fig.add_gridspec(n + 1, m, height_ratios=[1.0] * n + [0.12])
        axes = np.array([[fig.add_subplot(gs[i, j]) for j in range(m)] for i in range(n)])
        cmap = ctx.mpl.colormaps["viridis"]
        norm = ctx.mpl.colors.Normalize(vmin=0, vmax=snaps[-1])
        clipped = False
        for i, panel in enumerate(ctx.panels):
            for j, snap in enumerate(snaps):
                ax = axes[i, j]
                pts = []
                for r in panel.runs:
                    if snap >= len(r.generations):
                        continue
                    for f in sorted(r.flights.values(), key=lambda f: f.task_id):
                        if f.generation <= snap and f.ok and math.isfinite(f.F) and math.isfinite(f.P):
                            pts.append(f)
                            rows.append((panel.title, r.label, snap, f.task_id, f.generation, f.F, f.P,
                                         f.P_pretrained))
                if not pts:
                    ax.text(0.5, 0.5, "generation %d\nnot reached" % snap, ha="center", va="center",
                            transform=ax.transAxes)
                else:
                    clipped |= any(abs(f.F) > CLIP for f in pts)
                    x = [_clip(f.F) for f in pts]
                    col = [cmap(norm(f.generation)) for f in pts]
                    ax.scatter(x, [f.P for f in pts], s=5, c=col, marker="o", linewidths=0, zorder=3)
                    pre = [(xx, f.P_pretrained, c) for xx, f, c in zip(x, pts, col) if math.isfinite(f.P_pretrained)]
                    if pre:
                        any_pretrained = True
                        ax.scatter([p[0] for p in pre], [p[1] for p in pre], s=9, marker="^", facecolors="none",
                                   edgecolors=[p[2] for p in pre], linewidths=0.5, zorder=2)
                kappa = panel.runs[0].kappa
                ax.axvline(kappa, color="black", ls="--", lw=0.7)
                xs = [_clip(f.F) for f in pts] + [kappa]
                _symlog(ctx, ax, "x", min(xs), max(xs))
                ax.set_ylim(-0.02, 1.05)
                if j > 0:
                    ax.tick_params(labelleft=False)
                ax.grid(True)
                ax.set_title("%s: generations 0–%d" % (panel.trajectory, snap), fontsize=6.5)
                if j == 0:
                    ax.set_ylabel("P (%s)" % panel.experiment)
                if i == n - 1:
                    ax.set_xlabel("F (symlog%s)" % ("; > 10⁴ at 10⁴" if clipped else ""))
        L = ctx.mpl.lines.Line2D
        handles = [L([], [], marker="o", ls="none", color="grey", ms=3, label="P, online discriminator")]
        if any_pretrained:
            handles.append(L([], [], marker="^", ls="none", mfc="none", color="grey", ms=3.5,
                             label="P, pretrained discriminator"))
        handles.append(L([], [], color="black", ls="--", lw=0.7, label="κ"))
        _legend_row(ctx, fig, gs[n, :], handles, len(handles))
        sm = ctx.mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=axes, label="generation", shrink=0.8, aspect=30)
        fig.suptitle("Flocking against privacy: every ok flight up to the generation")
        paths = ctx.save(fig, "tradeoff")
    paths.append(ctx.csv("tradeoff", header, rows))
    return paths


# --- champions: trajectories in 3-D (Fig. 7)

def _champion_runs(ctx):
    runs = [r for p in ctx.panels for r in p.runs if r.champions]
    if not runs:
        raise Skip("no champions/*.csv yet (written when a run finishes)")
    return runs


def _same_flight(run):
    s = run.summary or {}
    return "min_F" in s and "min_Y" in s and s["min_F"]["task_id"] == s["min_Y"]["task_id"]


def fig_champions(ctx):
    runs = _champion_runs(ctx)
    header = ("run", "champion", "t", "robot", "x", "y", "z", "is_leader", "crashed")
    rows = []
    with _style(ctx):
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.6 + 2.3 * len(runs))
        gs = fig.add_gridspec(len(runs) + 1, 2, height_ratios=[1.0] * len(runs) + [0.08])
        for i, r in enumerate(runs):
            for j, name in enumerate(CHAMPIONS):
                ax = fig.add_subplot(gs[i, j], projection="3d")
                ch = r.champions.get(name)
                if ch is None:
                    ax.set_axis_off()
                    ax.set_title("%s: no %s.csv" % (r.label, name))
                    continue
                c = {k: np.asarray(v) for k, v in ch.columns.items()}
                times = np.unique(c["t"])
                dt = float(np.median(np.diff(times))) if times.size > 1 else 1.0
                step = max(1, int(round(0.5 / dt)))  # drawn at about 2 Hz
                keep_t = set(times[::step].tolist())
                keep = np.array([t in keep_t for t in c["t"]])
                for robot in np.unique(c["robot"]).astype(int):
                    sel = keep & (c["robot"] == robot)
                    order = np.argsort(c["t"][sel], kind="stable")
                    xs, ys, zs = (c[k][sel][order] for k in ("x", "y", "z"))
                    lead = bool(np.any(c["is_leader"][sel] > 0))
                    crashed = c["crashed"][sel][order] > 0
                    for t, x, y, z, cr in zip(c["t"][sel][order], xs, ys, zs, crashed):
                        rows.append((r.label, name, float(t), int(robot), float(x), float(y), float(z), int(lead),
                                     int(cr)))
                    ax.plot(xs, ys, zs, color=RED if lead else BLUE, lw=1.3 if lead else 0.5,
                            alpha=1.0 if lead else 0.75, zorder=3 if lead else 2)
                    if crashed.any():
                        ax.scatter(xs[crashed], ys[crashed], zs[crashed], marker="x", s=6, color="black",
                                   linewidths=0.5, depthshade=False)
                ranges = [max(float(np.ptp(c[k])), 1.0) for k in ("x", "y", "z")]
                top = max(ranges)
                ax.set_box_aspect([max(v, 0.35 * top) for v in ranges], zoom=1.25)
                ax.view_init(elev=24, azim=-65)
                for setter, label in ((ax.set_xlabel, "x (m)"), (ax.set_ylabel, "y (m)"), (ax.set_zlabel, "z (m)")):
                    setter(label, labelpad=-6, fontsize=6)
                for axis, nb in ((ax.xaxis, 6), (ax.yaxis, 3), (ax.zaxis, 3)):
                    axis.set_major_locator(ctx.mpl.ticker.MaxNLocator(nb))
                ax.tick_params(labelsize=5, pad=-3)
                s = (r.summary or {}).get(name)
                score = "F = %.3g, P = %.3g, Υ = %.3g" % (s["F"], s["P"], s["Y"]) if s else ""
                same = " (the min-F flight)" if name == "min_Y" and _same_flight(r) else ""
                who = r.label if r.label == r.trajectory else "%s (%s)" % (r.label, r.trajectory)
                ax.set_title("%s: min %s%s\n%s" % (who, "F" if name == "min_F" else "Υ", same, score),
                             fontsize=6.5, pad=0)
        L = ctx.mpl.lines.Line2D
        _legend_row(ctx, fig, gs[len(runs), :],
                    [L([], [], color=RED, lw=1.3, label="leader"), L([], [], color=BLUE, lw=0.6, label="followers"),
                     L([], [], color="black", marker="x", ls="none", ms=3, label="crashed robot (its samples after the crash)")],
                    3)
        fig.suptitle("Champion trajectories (re-simulated; drawn at about 2 Hz)")
        paths = ctx.save(fig, "champions")
    paths.append(ctx.csv("champions", header, rows))
    return paths


# --- velocity: leader against followers in the champions (SM4)

def _velocity_samples(run, champion):
    """Per role ('leader', 'followers'): speed, along and across (m/s) of the
    robots still flying, after the metrics start; along/across are relative
    to the flock's mean horizontal velocity at that sample (samples where the
    flock's mean speed is below 0.05 m/s have no direction and are left out
    of along/across)."""
    c = {k: np.asarray(v) for k, v in champion.columns.items()}
    out = {role: {"speed": [], "along": [], "across": []} for role in ("leader", "followers")}
    sel = (c["t"] >= run.metric_start_s - 1e-9) & (c["crashed"] == 0)
    t = c["t"][sel]
    vx, vy, vz, lead = c["vx"][sel], c["vy"][sel], c["vz"][sel], c["is_leader"][sel] > 0
    order = np.argsort(t, kind="stable")
    t, vx, vy, vz, lead = t[order], vx[order], vy[order], vz[order], lead[order]
    bounds = np.flatnonzero(np.diff(t)) + 1
    for idx in np.split(np.arange(t.size), bounds):
        if idx.size == 0:
            continue
        mx, my = float(np.mean(vx[idx])), float(np.mean(vy[idx]))
        norm = math.hypot(mx, my)
        for k in idx:
            role = out["leader" if lead[k] else "followers"]
            role["speed"].append(math.sqrt(vx[k] ** 2 + vy[k] ** 2 + vz[k] ** 2))
            if norm >= 0.05:
                ux, uy = mx / norm, my / norm
                role["along"].append(vx[k] * ux + vy[k] * uy)
                role["across"].append(-vx[k] * uy + vy[k] * ux)
    return out


def fig_velocity(ctx):
    runs = _champion_runs(ctx)
    header = ("run", "champion", "quantity", "role", "bin_lo", "bin_hi", "count", "density", "n", "mean", "std")
    rows = []
    items = [(r, name) for r in runs for name in CHAMPIONS
             if name in r.champions and not (name == "min_Y" and _same_flight(r))]
    quantities = (("speed", "speed |v| (m/s)"), ("along", "along the flock's heading (m/s)"),
                  ("across", "across it, left + (m/s)"))
    with _style(ctx):
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.5 + 1.35 * len(items))
        axes = fig.subplots(len(items), 3, squeeze=False)
        for i, (r, name) in enumerate(items):
            samples = _velocity_samples(r, r.champions[name])
            for j, (q, qlabel) in enumerate(quantities):
                ax = axes[i, j]
                both = samples["leader"][q] + samples["followers"][q]
                if not both:
                    ax.text(0.5, 0.5, "no samples", ha="center", va="center", transform=ax.transAxes)
                    continue
                lo, hi = min(both), max(both)
                if hi - lo < 1e-6:
                    lo, hi = lo - 0.05, hi + 0.05
                edges = np.linspace(lo, hi, HIST_BINS + 1)
                for role, colour in (("followers", BLUE), ("leader", RED)):
                    vals = samples[role][q]
                    counts, dens = histogram(vals, edges)
                    mean = float(np.mean(vals)) if vals else math.nan
                    std = float(np.std(vals)) if vals else math.nan
                    for k in range(HIST_BINS):
                        rows.append((r.label, name, q, role, float(edges[k]), float(edges[k + 1]), counts[k],
                                     dens[k], len(vals), mean, std))
                    if vals:
                        label = "%s (mean %s)" % (role, ("%.2f" % mean).replace("-0.00", "0.00"))
                        if role == "followers":
                            ax.stairs(dens, edges, fill=True, color=colour, alpha=0.45, label=label)
                        else:
                            ax.stairs(dens, edges, color=colour, lw=1.0, label=label)
                ax.legend(loc="upper right", fontsize=5.5, handlelength=1.2)
                if i == len(items) - 1:
                    ax.set_xlabel(qlabel)
                if j == 0:
                    ax.set_ylabel("%s %s\ndensity (per m/s)" % (r.label, "min F" if name == "min_F" else "min Υ"))
                ax.set_title("%s: %s" % (r.trajectory, q), fontsize=6.5)
        fig.suptitle("Champions' velocities, leader against followers (flying robots, after settling)")
        paths = ctx.save(fig, "velocity")
    paths.append(ctx.csv("velocity", header, rows))
    return paths


# --- metrics: flocking statistics per generation and their distributions (Fig. 8)

METRICS = (
    ("alignment", "alignment\nφa (–)", lambda f: f.alignment),
    ("speed_mps", "flock speed\n(m/s)", lambda f: f.speed),
    ("spacing_m", "spacing\n(m, log)", lambda f: f.spacing),
    ("tracking_error_m", "tracking error\n(m, symlog)", lambda f: f.tracking_error),
)


def fig_metrics(ctx):
    _need_generations(ctx)
    header = ("panel", "run", "generation", "quantity", "n", "q1", "median", "q3")
    rows = []
    paths = []
    with _style(ctx):
        n = len(ctx.panels)
        fig = ctx.figure(DOUBLE_COLUMN_IN if n > 1 else SINGLE_COLUMN_IN + 0.5, 6.4)
        axes = fig.subplots(len(METRICS) + 1, n, squeeze=False, sharex="col", sharey="row")
        for j, panel in enumerate(ctx.panels):
            for r in panel.runs:
                colour = ctx.colour[r.label] if len(panel.runs) > 1 else BLUE
                per_gen = [[f for f in r.flights_of(g.generation) if f.ok] for g in r.generations]
                gens = list(range(len(per_gen)))
                for i, (q, _, get) in enumerate(METRICS):
                    qs = [quartiles([get(f) for f in fl]) for fl in per_gen]
                    for g, (cnt, q1, med, q3) in zip(gens, qs):
                        rows.append((panel.title, r.label, g, q, cnt, q1, med, q3))
                    ax = axes[i, j]
                    ax.fill_between(gens, [x[1] for x in qs], [x[3] for x in qs], color=colour, alpha=0.25, lw=0)
                    ax.plot(gens, [x[2] for x in qs], color=colour, lw=1.0, label=r.label)
                ax = axes[len(METRICS), j]
                for q, flag, ls in (("crash_rate", lambda f: f.crashed_robots > 0, "-"),
                                    ("leader_crash_rate", lambda f: f.leader_crashed, "--")):
                    sh = [share([flag(f) for f in fl]) for fl in per_gen]
                    for g, (cnt, s) in zip(gens, sh):
                        rows.append((panel.title, r.label, g, q, cnt, None, s, None))
                    ax.plot(gens, [100 * s for _, s in sh], color=colour, ls=ls, lw=1.0,
                            label=("a robot crashed" if q == "crash_rate" else "the leader crashed")
                            + ((", " + r.label) if len(panel.runs) > 1 else ""))
            axes[0, j].set_title(panel.title)
            axes[-1, j].set_xlabel("generation")
            axes[-1, j].set_ylim(-3, 103)
            _integer_ticks(ctx, axes[-1, j])
        for i, (_, label, _) in enumerate(METRICS):
            axes[i, 0].set_ylabel(label)
        axes[-1, 0].set_ylabel("flights with\na crash (%)")
        plain = ctx.mpl.ticker.FuncFormatter(lambda x, _p: "%g" % x)
        for j, panel in enumerate(ctx.panels):
            obj = panel.runs[0].experiment.get("objective", {})
            for i, keys in ((1, ("speed_floor_mps", "speed_target_mps")), (2, ("spacing_min_m", "spacing_max_m"))):
                for key in keys:
                    if isinstance(obj.get(key), (int, float)):
                        axes[i, j].axhline(obj[key], color="black", ls=":", lw=0.7)
            for i in range(len(METRICS) + 1):
                axes[i, j].grid(True)
        axes[2, 0].set_yscale("log")
        axes[2, 0].yaxis.set_major_locator(ctx.mpl.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        axes[2, 0].yaxis.set_major_formatter(plain)
        axes[2, 0].yaxis.set_minor_formatter(ctx.mpl.ticker.NullFormatter())
        axes[3, 0].set_yscale("symlog", linthresh=0.1, linscale=0.6)
        axes[3, 0].yaxis.set_major_formatter(plain)
        axes[3, 0].set_ylim(bottom=0)
        axes[0, 0].set_ylim(min(-0.05, axes[0, 0].get_ylim()[0]), 1.05)
        axes[-1, 0].legend(loc="upper right", fontsize=5.5)
        if any(len(p.runs) > 1 for p in ctx.panels):
            axes[0, 0].legend(loc="lower right", fontsize=5.5)
        fig.suptitle("Flocking statistics per generation: median and IQR of the generation's flights\n"
                     "(dotted: the objective's speed floor and target, spacing bounds)")
        paths += ctx.save(fig, "metrics")
        paths.append(ctx.csv("metrics", header, rows))
        paths += _metrics_distributions(ctx)
    return paths


def _metrics_distributions(ctx):
    """Histograms of the statistics over every evolved flight, one line per
    panel, as the share of the panel's flights per bin. Alignment and speed:
    linear bins over their range; spacing and tracking error: log bins from
    the smallest positive value (at least 1 mm) to the 99th percentile. Values
    beyond the end bins are counted in them ('below', 'above' in the CSV)."""
    header = ("panel", "quantity", "bin_lo", "bin_hi", "count", "share", "n", "below", "above")
    rows = []
    data = {p.title: [f for r in p.runs for f in sorted(r.flights.values(), key=lambda f: f.task_id)
                      if f.phase == "evolve" and f.ok] for p in ctx.panels}
    if not any(data.values()):
        return []
    fig = ctx.figure(DOUBLE_COLUMN_IN, 3.9)
    axes = fig.subplots(2, 2).ravel()
    for ax, (q, label, get) in zip(axes, METRICS):
        allv = np.asarray([get(f) for fl in data.values() for f in fl], dtype=float)
        allv = allv[np.isfinite(allv)]
        if allv.size == 0:
            continue
        log = q in ("spacing_m", "tracking_error_m")
        if log:
            pos = allv[allv >= 1e-3]
            lo = float(pos.min()) if pos.size else 1e-3
            hi = max(float(np.percentile(allv, 99)), lo * 10)
            edges = np.geomspace(lo, hi, HIST_BINS + 1)
        else:
            lo, hi = float(allv.min()), float(allv.max())
            if hi - lo < 1e-9:
                lo, hi = lo - 0.5, hi + 0.5
            edges = np.linspace(lo, hi, HIST_BINS + 1)
        for k, p in enumerate(ctx.panels):
            v = np.asarray([get(f) for f in data[p.title]], dtype=float)
            v = v[np.isfinite(v)]
            if v.size == 0:
                continue
            below, above = int((v < edges[0]).sum()), int((v > edges[-1]).sum())
            counts, _ = histogram(np.clip(v, edges[0], edges[-1]), edges)
            shares = [c / v.size for c in counts]
            for b in range(HIST_BINS):
                rows.append((p.title, q, float(edges[b]), float(edges[b + 1]), counts[b], shares[b], int(v.size),
                             below, above))
            extra = "" if not (below or above) else ", %d in the end bins" % (below + above)
            ax.stairs([100 * x for x in shares], edges, color=RUN_COLOURS[k % len(RUN_COLOURS)], lw=1.0,
                      label="%s: %d flights%s" % (p.title, v.size, extra))
        if log:
            ax.set_xscale("log")
            ax.xaxis.set_major_formatter(ctx.mpl.ticker.FuncFormatter(lambda x, _p: "%g" % x))
        ax.set_xlabel(label.replace("\n", " ").replace(", log", "").replace(", symlog", "")
                      + (" (log bins)" if log else ""))
        ax.set_ylabel("flights per bin (%)")
        ax.set_ylim(bottom=0)
        ax.grid(True)
        ax.legend(loc="best", fontsize=5.5)
    fig.suptitle("Flocking statistics over every evolved flight")
    paths = ctx.save(fig, "metrics-distributions")
    paths.append(ctx.csv("metrics-distributions", header, rows))
    return paths


# --- genes: the population's genes over the run (SM1)

def fig_genes(ctx):
    """One strip per gene (its axis spans the gene's bounds), generations
    along x, the share of the population in each of GENE_BINS bins as colour,
    the median as a dashed line; one column per panel."""
    _need_generations(ctx)
    header = ("panel", "gene", "lower", "upper", "generation", "bin", "u_lo", "u_hi", "count", "share")
    med_header = ("panel", "gene", "generation", "n", "median", "median_normalised")
    rows, med_rows = [], []
    edges = np.linspace(0.0, 1.0, GENE_BINS + 1)
    gap = 0.25  # between strips, in strip heights
    with _style(ctx):
        n = len(ctx.panels)
        fig = ctx.figure(DOUBLE_COLUMN_IN if n > 1 else SINGLE_COLUMN_IN + 0.6, 7.2)
        axes = fig.subplots(1, n, squeeze=False, sharey=True)[0]
        image = None
        for j, panel in enumerate(ctx.panels):
            ax = axes[j]
            G = panel.generations
            for i, (gene, lower, upper) in enumerate(GENES):
                grid = np.zeros((GENE_BINS, G))
                meds = []
                for g in range(G):
                    vals = [r.flights[p[0]].genes[i] for r in panel.runs if g < len(r.generations)
                            for p in r.generations[g].population]
                    u = (np.asarray(vals, dtype=float) - lower) / (upper - lower)
                    counts, _ = np.histogram(np.clip(u, 0.0, 1.0), bins=edges)
                    total = max(len(vals), 1)
                    grid[:, g] = counts / total
                    for b in range(GENE_BINS):
                        rows.append((panel.title, gene, lower, upper, g, b, float(edges[b]), float(edges[b + 1]),
                                     int(counts[b]), float(counts[b]) / total))
                    med = float(np.median(vals)) if vals else math.nan
                    meds.append((med - lower) / (upper - lower))
                    med_rows.append((panel.title, gene, g, len(vals), med, meds[-1]))
                base = -(i + 1) * (1 + gap)  # strips top-down in schema order
                image = ax.pcolormesh(np.arange(G + 1) - 0.5, base + edges, grid, cmap="Blues", vmin=0.0, vmax=1.0,
                                      shading="flat", rasterized=True)
                ax.plot(range(G), [base + m for m in meds], color="#d9822b", lw=0.6, ls=(0, (2, 1.5)))
                ax.axhspan(base, base + 1, fill=False, lw=0.4, edgecolor="0.4")
            ax.set_yticks([-(i + 1) * (1 + gap) + 0.5 for i in range(len(GENES))])
            ax.set_yticklabels(["%s [%g, %g]" % g for g in GENES], fontsize=5.8)
            ax.tick_params(axis="y", length=0)
            ax.set_ylim(-len(GENES) * (1 + gap) - 0.1, -gap + 0.1)
            ax.set_xlim(-0.5, G - 0.5)
            for side in ("left", "right", "top"):
                ax.spines[side].set_visible(False)
            ax.set_title(panel.title)
            ax.set_xlabel("generation")
            _integer_ticks(ctx, ax)
        fig.colorbar(image, ax=axes, location="bottom", shrink=0.6, aspect=40, pad=0.01,
                     label="share of the population in the bin (each strip spans the gene's bounds, lower at "
                           "the bottom; dashed orange: median)")
        fig.suptitle("Genes of the population per generation")
        paths = ctx.save(fig, "genes")
    paths.append(ctx.csv("genes", header, rows))
    paths.append(ctx.csv("genes-median", med_header, med_rows))
    return paths


# --- pretrain: pretraining curves (pretrain.json)

def fig_pretrain(ctx):
    runs = [r for p in ctx.panels for r in p.runs if r.pretrain and r.pretrain["history"]]
    if not runs:
        why = "pretrain.json has no history (weights given, or no pretraining)" \
            if any(r.pretrain for r in ctx.runs) else "no pretrain.json yet"
        raise Skip(why)
    header = ("run", "experiment", "epoch", "loss", "train_accuracy", "held_out_accuracy", "chance")
    rows = []
    with _style(ctx):
        fig = ctx.figure(SINGLE_COLUMN_IN, 3.6)
        ax_loss, ax_acc = fig.subplots(2, 1, sharex=True)
        # Runs with identical curves (same seed and pretraining settings) are drawn once.
        groups = OrderedDict()
        for r in runs:
            groups.setdefault(tuple(r.pretrain["history"]), []).append(r)
        for r in runs:
            for e, loss, tr, te in r.pretrain["history"]:
                rows.append((r.label, r.name, e, loss, tr, te, r.pretrain["chance"]))
        many = len(groups) > 1
        for h, members in groups.items():
            ep = [x[0] for x in h]
            colour = ctx.colour[members[0].label]
            who = ", ".join(m.label for m in members) + (" (identical)" if len(members) > 1 else "")
            ax_loss.plot(ep, [x[1] for x in h], color=colour, lw=1.0, marker=".", ms=2.5, label=who)
            ax_acc.plot(ep, [x[2] for x in h], color=colour, lw=1.0, label="training" + (", " + who if many else ""))
            ax_acc.plot(ep, [x[3] for x in h], color=colour, lw=1.0, ls="--", marker=".", ms=2.5,
                        label="held-out flights" + (", " + who if many else ""))
        ax_acc.axhline(runs[0].pretrain["chance"], color="black", ls=":", lw=0.9, label="chance (1/N)")
        ax_loss.set_yscale("log")
        ax_loss.yaxis.set_major_formatter(ctx.mpl.ticker.FuncFormatter(lambda x, _p: "%g" % x))
        ax_loss.yaxis.set_minor_formatter(ctx.mpl.ticker.FuncFormatter(
            lambda x, _p: "%g" % x if ("%.0e" % x)[0] in "25" else ""))
        ax_loss.set_ylabel("training loss\n(cross-entropy, log)")
        ax_acc.set_ylabel("accuracy")
        ax_acc.set_ylim(-0.02, 1.02)
        ax_acc.set_xlabel("epoch")
        for ax in (ax_loss, ax_acc):
            ax.grid(True)
        ax_loss.legend(fontsize=5.5)
        ax_acc.legend(fontsize=5.5, loc="lower right", ncol=2 if many else 1)
        p = runs[0].pretrain
        sub = "%d flights, %d with crashes left out, %d held out" % (p["flights"], p["crashed_left_out"],
                                                                     p["test_flights"])
        fig.suptitle("Discriminator pretraining" + ("\n" + sub if not many else ""))
        paths = ctx.save(fig, "pretrain")
    paths.append(ctx.csv("pretrain", header, rows))
    return paths


FIGURES = OrderedDict([
    ("fitness", (fig_fitness, "Fig. 3: F per generation, box plots of the population (blue) and of the "
                              "generation's new chromosomes (red), κ; one panel per trajectory class")),
    ("genetic", (fig_genetic, "Fig. 4: the genetic loss Υ, drawn as fitness")),
    ("privacy", (fig_privacy, "Fig. 5: P of the population per generation (box plots) and the "
                              "discriminator's training and held-out accuracy, chance")),
    ("tradeoff", (fig_tradeoff, "Fig. 6: F against P of every flight up to generations 5, 10, 20, 50, "
                                "online and (where recorded) pretrained discriminator")),
    ("champions", (fig_champions, "Fig. 7: the min-F and min-Υ champions' trajectories in 3-D, leader "
                                  "marked, crashed robots' samples marked")),
    ("metrics", (fig_metrics, "Fig. 8: alignment, speed, spacing, tracking error (median, IQR) and crash "
                              "rate per generation; metrics-distributions: their histograms")),
    ("genes", (fig_genes, "SM1: the population's genes per generation, scaled to each gene's bounds")),
    ("velocity", (fig_velocity, "SM4: leader and follower velocities in the champions (speed, along and "
                                "across the flock's heading)")),
    ("pretrain", (fig_pretrain, "pretraining: loss, training and held-out accuracy per epoch, chance")),
])

NEEDS_CHAMPIONS = ("champions", "velocity")
