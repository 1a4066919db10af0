"""Writing figures and their data: atomically (a temporary file in the same
folder, then a rename, so a viewer never sees half a file), deterministically
(no timestamps in CSV, PNG or SVG), in a style readable at a paper column's
width."""

import contextlib
import math
import os
import tempfile

SINGLE_COLUMN_IN = 3.5
DOUBLE_COLUMN_IN = 7.0

# Colours: population blue and new chromosomes red as in the paper.
BLUE = "#1f5fa8"
RED = "#c8312b"
# Runs: colours apart from the population/new-chromosome blue and red.
RUN_COLOURS = ("#2b8a3e", "#7b3fa0", "#d9822b", "#17a3b8", "#8c564b", "#e377c2", "#555555", "#bcbd22")

STYLE = {
    "font.size": 7,
    "axes.titlesize": 7.5,
    "axes.labelsize": 7,
    "xtick.labelsize": 6.5,
    "ytick.labelsize": 6.5,
    "legend.fontsize": 6.5,
    "legend.framealpha": 0.85,
    "figure.titlesize": 8.5,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.4,
    "svg.hashsalt": "flock-plot",
    "svg.fonttype": "path",
}


def atomic_write(path, write):
    """Calls write(file_object) on a temporary file beside `path`, then
    renames it to `path`."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def csv_cell(v):
    """Deterministic CSV text: shortest round-trip floats, empty for
    missing (None or NaN)."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    s = str(v)
    if any(c in s for c in ',"\n'):
        s = '"' + s.replace('"', '""') + '"'
    return s


def write_csv(path, header, rows):
    text = ",".join(header) + "\n" + "".join(",".join(csv_cell(v) for v in row) + "\n" for row in rows)
    atomic_write(path, lambda f: f.write(text.encode("utf-8")))
    return path


def save_figure(fig, out_dir, name, dpi):
    """NAME.png and NAME.svg in out_dir; returns their paths."""
    paths = []
    for fmt, meta in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
        path = os.path.join(out_dir, name + "." + fmt)
        atomic_write(path, lambda f, fmt=fmt, meta=meta: fig.savefig(f, format=fmt, dpi=dpi, metadata=meta))
        paths.append(path)
    return paths
