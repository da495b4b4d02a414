"""Shared helpers of the plot scripts: read an experiment's table.csv, save a PNG under plots/."""
import csv
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# Overridable so that tests can chart results written elsewhere.
RESULTS = os.environ.get("VISGRAD_RESULTS", os.path.join(ROOT, "results"))
PLOTS = os.environ.get("VISGRAD_PLOTS", os.path.join(ROOT, "plots"))


def variant():
    """"-quick" or "-paper" when --quick or --paper is on the command line (the experiment's variant), else ""."""
    return "-quick" if "--quick" in sys.argv else "-paper" if "--paper" in sys.argv else ""


def results_dir(name):
    """results/NAME, or results/NAME-quick (NAME-paper) with --quick (--paper) on the command line."""
    return os.path.join(RESULTS, name + variant())


def read_table(name):
    """Rows of results/NAME/table.csv as dicts, or None (with a message) when the experiment has not run."""
    path = os.path.join(results_dir(name), "table.csv")
    if not os.path.exists(path):
        print(f"{path}: not found; run 'visgrad experiment experiments/{name}.json{variant().replace('-', ' --')}' "
              "first", file=sys.stderr)
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, filename, dpi=110):
    out = os.path.join(PLOTS, filename).replace(".png", variant() + ".png")
    fig.savefig(out, dpi=dpi, bbox_inches="tight")
    print(out)


def at_time(pts, t):
    """(MAE at time t on a log-log polyline through pts, exact?) or None. Past its slowest run an estimator's
    error at t is at most its last one (error falls with time): that bound is returned with exact False. Before
    its fastest run it has no result at t: None."""
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if t0 <= t <= t1:
            if t1 == t0:
                return min(e0, e1), True
            a = (math.log(t) - math.log(t0)) / (math.log(t1) - math.log(t0))
            return math.exp((1 - a) * math.log(e0) + a * math.log(e1)), True
    if pts and t > pts[-1][0]:
        return min(e for _, e in pts), False
    return None


def plain_log_ticks(ax, axis="both"):
    """Plain numbers (0.05, 0.1, 2) on a log axis instead of powers of ten, with some minor ticks labelled too
    when it spans under two decades, where matplotlib would label only one or two powers of ten (axis: "x",
    "y" or "both")."""
    from matplotlib.ticker import Formatter

    class Plain(Formatter):
        def __init__(self, minor):
            self.minor = minor

        def __call__(self, x, pos=None):
            if x <= 0:
                return ""
            if self.minor:
                lo, hi = sorted(self.axis.get_view_interval())
                decades = math.log10(hi / lo) if lo > 0 else 99
                first = round(x / 10 ** math.floor(math.log10(x) + 1e-9), 3)
                keep = {2, 5} if decades > 1.2 else {2, 3, 5} if decades > 0.6 else set(range(2, 10))
                if decades > 2 or first not in keep:
                    return ""
            return f"{x:g}"

    for name in ("x", "y") if axis == "both" else (axis,):
        a = getattr(ax, name + "axis")
        if a.get_scale() != "log":
            continue
        a.set_major_formatter(Plain(False))
        a.set_minor_formatter(Plain(True))
