"""Shared helpers of the plot scripts: read an experiment's table.csv, save a PNG under plots/."""
import csv
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# Overridable so that tests can chart results written elsewhere.
RESULTS = os.environ.get("VISGRAD_RESULTS", os.path.join(ROOT, "results"))
PLOTS = os.environ.get("VISGRAD_PLOTS", os.path.join(ROOT, "plots"))


def results_dir(name):
    """results/NAME, or results/NAME-quick with --quick on the command line."""
    quick = "--quick" in sys.argv
    return os.path.join(RESULTS, name + ("-quick" if quick else ""))


def read_table(name):
    """Rows of results/NAME/table.csv as dicts, or None (with a message) when the experiment has not run."""
    path = os.path.join(results_dir(name), "table.csv")
    if not os.path.exists(path):
        print(f"{path}: not found; run 'visgrad experiment experiments/{name}.json' first", file=sys.stderr)
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, filename):
    out = os.path.join(PLOTS, filename)
    if "--quick" in sys.argv:
        out = out.replace(".png", "-quick.png")
    fig.savefig(out, dpi=110, bbox_inches="tight")
    print(out)
