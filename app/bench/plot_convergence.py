#!/usr/bin/env python3
"""Plots pathview bench's convergence.csv: relMSE against render time, log-log,
one line per configuration. Usage: plot_convergence.py CSV PNG.
Exit status 3 if matplotlib is missing, 4 if no error is above zero (nothing
to draw on a log axis), 2 on bad input."""
import csv
import sys


def main(argv):
    if len(argv) != 3:
        print("usage: plot_convergence.py convergence.csv convergence.png", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed", file=sys.stderr)
        return 3

    runs = {}  # config -> ([seconds], [relmse], [rmse]) in file order
    modes = {}  # config -> light sampling (bsdf, nee, mis)
    with open(argv[1], newline="") as f:
        for row in csv.DictReader(f):
            t, rel, rmse = float(row["seconds"]), float(row["relmse"]), float(row["rmse"])
            if t > 0 and rel > 0 and rmse > 0:
                s = runs.setdefault(row["config"], ([], [], []))
                s[0].append(t), s[1].append(rel), s[2].append(rmse)
                modes[row["config"]] = row.get("light_sampling", "")
    if not runs:
        print("no error above zero in " + argv[1], file=sys.stderr)
        return 4

    fig, (ax_rel, ax_rmse) = plt.subplots(1, 2, figsize=(13, 5.5))
    markers = "osD^v<>ph*"
    line_styles = {"bsdf": "--", "nee": "-."}  # mis (and anything else): solid
    for i, (name, (t, rel, rmse)) in enumerate(runs.items()):
        style = dict(marker=markers[i % len(markers)], markersize=4, linewidth=1.5,
                     linestyle=line_styles.get(modes[name], "-"))
        ax_rel.plot(t, rel, label=name, **style)
        ax_rmse.plot(t, rmse, label=name, **style)

    # A 1/t guide: what an unbiased estimator's MSE follows.
    t_all = sorted(x for t, _, _ in runs.values() for x in t)
    first = next(iter(runs.values()))
    t0, t1 = t_all[0], t_all[-1]
    y0 = first[1][0] * first[0][0] / t0
    ax_rel.plot([t0, t1], [y0, y0 * t0 / t1], color="grey", linewidth=0.8, linestyle=":", label="slope -1 (1/t)")

    for ax, what in ((ax_rel, "relMSE (relative mean squared error)"), (ax_rmse, "RMSE")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render time [s]")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
    ax_rel.set_title("relMSE against time")
    ax_rmse.set_title("RMSE against time")
    ax_rel.legend(fontsize=8, loc="lower left")
    fig.suptitle("pathview bench: error against render time (log-log)")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
