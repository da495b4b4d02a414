"""The demo's figure: the primal image, the fd reference and each estimator's gradient at 3× scale, labelled
with its name, MAE_rel and time (results/demo/compare.json), into results/demo/demo.png.

    /usr/bin/python3 plots/demo.py [results/demo]
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

WHAT = {
    "naive": "AD through the path tracer:\nmisses the boundary term",
    "fd": "finite differences\n(common random numbers)",
    "reparam": "reparameterization\n(Loubet et al. 2019)",
    "edge": "edge sampling\n(Li et al. 2018)",
    "hybrid": "primary edges +\nreparameterization",
}


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "results", "demo")
    with open(os.path.join(folder, "compare.json")) as f:
        run = json.load(f)
    results = [r for r in run["results"] if r.get("runs", 0) > 0]
    # gradients.png holds the reference and every estimator side by side on one colour scale: cut it.
    row = mpimg.imread(os.path.join(folder, "gradients.png"))
    n = len(results) + 1
    h, w = row.shape[0], run["size"][0]
    gap = (row.shape[1] - n * w) // (n - 1)  # the strip's separators
    cut = lambda i: row[:, i * (w + gap):i * (w + gap) + w]
    ref = run["reference"]
    panels = [(mpimg.imread(os.path.join(folder, "primal.png")), "primal", f"{run['size'][0]}×{run['size'][1]}"),
              (cut(0), "fd reference",
               f"{ref['spp']} spp, h = {ref['eps']}\nits own error {ref['reference_error']:.3f}"
               if ref.get("reference_error") is not None else f"{ref['spp']} spp, h = {ref['eps']}")]
    for i, r in enumerate(results, start=1):
        label = f"MAE_rel {r['mae_rel']:.3f}   proj {r['proj']:.2f}\n{r['time_s']:.2f} s at {r['spp']} spp"
        panels.append((cut(i), r["estimator"], WHAT.get(r["estimator"], "") + "\n" + label))
    scale = 3  # figure pixels per image pixel
    dpi = 100
    cols = len(panels)
    fig_w, fig_h = cols * (w * scale + 24) / dpi, (h * scale + 150) / dpi
    fig, axes = plt.subplots(1, cols, figsize=(fig_w, fig_h), dpi=dpi)
    for ax, (image, title, text) in zip(axes, panels):
        ax.imshow(image, interpolation="nearest")
        ax.set_title(title, fontsize=11, fontweight="bold")
        ax.set_xlabel(text, fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(f"d(image) / d({run['param'] or run['params'][0]}) on {os.path.basename(run['scene'])}: "
                 "blue negative, red positive, one symmetric scale", fontsize=10)
    fig.tight_layout()
    out = os.path.join(folder, "demo.png")
    fig.savefig(out + ".tmp.png")
    os.replace(out + ".tmp.png", out)
    print(out)


if __name__ == "__main__":
    main()
