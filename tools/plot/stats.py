"""Statistics the figures draw, computed once so that the CSVs hold exactly
what is drawn. Quantiles are NumPy's default (linear interpolation between
order statistics, as in matplotlib's own box plots)."""

import math

import numpy as np

from .schema import FAILED_SCORE

# Box-plot fields, in CSV order.
BOX_FIELDS = ("n", "nonfinite", "min", "q1", "median", "q3", "max", "whislo", "whishi", "fliers")


def worst_for_nonfinite(values):
    """Scores as the GA ranks them: a null (NaN or infinite) F or Υ ranks
    worst, like a failed flight (FAILED_SCORE). Returns (array, count)."""
    a = np.asarray(values, dtype=float)
    bad = ~np.isfinite(a)
    a = np.where(bad, FAILED_SCORE, a)
    return a, int(bad.sum())


def box_stats(values, nonfinite=0):
    """Tukey box plot of finite values: quartiles, whiskers at the furthest
    values within 1.5 IQR of the box, the rest fliers. None if empty."""
    a = np.sort(np.asarray(values, dtype=float))
    if a.size == 0:
        return None
    q1, med, q3 = (float(x) for x in np.percentile(a, [25, 50, 75]))
    iqr = q3 - q1
    inside = a[(a >= q1 - 1.5 * iqr) & (a <= q3 + 1.5 * iqr)]
    whislo, whishi = float(inside.min()), float(inside.max())
    fliers = a[(a < whislo) | (a > whishi)]
    return {"n": int(a.size), "nonfinite": nonfinite, "min": float(a[0]), "q1": q1, "median": med, "q3": q3,
            "max": float(a[-1]), "whislo": whislo, "whishi": whishi, "fliers": int(fliers.size),
            "_flier_values": [float(x) for x in fliers]}


def quartiles(values):
    """(n, q1, median, q3) of the finite values; NaNs when there are none."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return 0, math.nan, math.nan, math.nan
    q1, med, q3 = np.percentile(a, [25, 50, 75])
    return int(a.size), float(q1), float(med), float(q3)


def share(flags):
    """(n, share of true flags); NaN share when there are none."""
    n = len(flags)
    return n, (sum(1 for f in flags if f) / n if n else math.nan)


def histogram(values, edges):
    """(counts, density) over `edges`; values outside are not counted (the
    caller reports them). Density integrates to the share of values inside."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    counts, _ = np.histogram(a, bins=edges)
    widths = np.diff(edges)
    total = a.size
    density = counts / (total * widths) if total else np.zeros_like(widths)
    return [int(c) for c in counts], [float(d) for d in density]
