"""The figures and tables of docs/sensors.md and docs/estimation.md
("Under noise"), from runs of the master: one flight of missions/sensors.toml,
missions/estimation-sensors.toml at each filter time constant (for the
Cramér–Rao bounds), and the campaigns sensor_grade.toml and
estimation_noise.toml (2 min 30 s on two cores, December 2026). Writes the figures
into docs/figures/ and prints the tables in Markdown.

    .venv/bin/python scripts/sensor_study.py [--master dist/gannet-master] [--work DIR] [--figures DIR]
"""

import argparse
import csv
import json
import pathlib
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
LEVELS = [0.1, 0.3, 1.0, 3.0, 10.0]
TIME_CONSTANTS = [1.0, 3.0, 10.0]
SHOWN = ["m_x_hat", "d_x_hat", "m_N_hat", "W_minus_B_hat"]


def master(binary, *args):
    r = subprocess.run([binary, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"gannet-master {' '.join(args)} failed:\n{r.stderr}")


def table(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    conv = {"true": 1.0, "false": 0.0}
    return {
        n: np.array([conv.get(r[i], None) if r[i] in conv else float(r[i] or "nan") for r in rows[1:]])
        for i, n in enumerate(rows[0])
    }


def runs(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def number(x):
    return float(x) if x not in ("", None) else float("nan")


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def finish_series(fig, axes, legend_loc, title, path):
    """The time axis, the legend and the title of a figure of seed 1's run, saved."""
    axes[0].legend(fontsize=8, loc=legend_loc)
    axes[-1].set_xlabel("time t (s)")
    fig.suptitle(f"missions/sensors.toml, seed 1: {title}")
    save(fig, path)


def fig_measured(t, path):
    """Each sensor's measurement against the true value, 60 s to 75 s."""
    window = (t["time"] >= 60) & (t["time"] <= 75)
    panels = [
        ("depth z (m)", "z", "z", "depth"),
        ("heading ψ (rad)", "psi", "psi", "ahrs"),
        ("DVL surge u (m/s)", "u", "u", "dvl"),
        ("USBL north x (m)", "x", "x", "usbl"),
    ]
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    for ax, (label, measured, true, sensor) in zip(axes, panels):
        ax.plot(t["time"][window], t[f"plant.{true}"][window], color="black", lw=1, label="true (plant)")
        ax.step(
            t["time"][window],
            t[f"sensors.{measured}"][window],
            where="post",
            color="tab:red",
            lw=0.8,
            label="measured, held (sensors)",
        )
        ax.plot(
            t["time"][window],
            t[f"navigation.{true}"][window],
            color="tab:blue",
            lw=0.8,
            ls="--",
            label="estimated (navigation)",
        )
        ax.set_ylabel(label)
    finish_series(fig, axes, "best", "measured and estimated against true", path)


def fig_navigation(t, path):
    """The navigation's error with its 3σ band."""
    panels = [("x", "sigma_x", "m"), ("y", "sigma_y", "m"), ("z", "sigma_z", "m"), ("psi", "sigma_psi", "rad")]
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    every = slice(None, None, 20)  # 0.2 s: the figure stays small, the 1 Hz fixes show
    time = t["time"][every]
    for ax, (name, sigma, unit) in zip(axes, panels):
        err = (t[f"navigation.{name}"] - t[f"plant.{name}"])[every]
        if name == "psi":
            err = np.angle(np.exp(1j * err))
        band = 3 * t[f"navigation.{sigma}"][every]
        ax.fill_between(time, -band, band, color="tab:blue", alpha=0.2, lw=0, label="±3σ (navigation)")
        ax.plot(time, err, color="black", lw=0.6, label="error: estimate − true")
        lim = np.percentile(np.abs(band), 99) * 1.2
        ax.set_ylim(-lim, lim)
        ax.set_ylabel(f"{name} ({unit})")
    finish_series(fig, axes, "upper right", "navigation error and its 3σ band", path)


def fig_estimates(rows, crb, path):
    """Each estimate's relative error over the seeds, per filter time
    constant, with its Cramér–Rao band around the mean."""
    fig, axes = plt.subplots(1, len(SHOWN), figsize=(11, 3.6))
    for ax, name in zip(axes, SHOWN):
        for k, tf in enumerate(TIME_CONSTANTS):
            v = np.array(
                [
                    100 * number(r[f"{name}_relative_error"])
                    for r in rows
                    if number(r["filter_time_constant"]) == tf and r["projection"] == "1" and r["completed"] == "true"
                ]
            )
            x = k + np.linspace(-0.25, 0.25, len(v))
            ax.plot(x, v, ".", ms=3, color="tab:blue")
            b = crb.get((tf, name))
            if b is not None:
                m = v.mean()
                ax.fill_between([k - 0.35, k + 0.35], m - 100 * b, m + 100 * b, color="tab:orange", alpha=0.3, lw=0)
            ax.hlines(v.mean(), k - 0.35, k + 0.35, color="black", lw=1)
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xticks(range(len(TIME_CONSTANTS)), [f"T_f = {tf:g} s" for tf in TIME_CONSTANTS], fontsize=8)
        ax.set_title(name, fontsize=9)
    axes[0].set_ylabel("relative error at the end (%)")
    fig.suptitle(
        "missions/estimation-sensors.toml, 50 seeds: estimates (dots), their mean (bar), ± the Cramér–Rao bound (band)",
        fontsize=9,
    )
    save(fig, path)


def fig_grade(rows, path):
    """The campaign's errors against the sensors' grade."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for column, label, colour in [
        ("tracking_rms", "true tracking error, rms", "black"),
        ("navigation_rms", "navigation error, rms", "tab:blue"),
        ("position_sigma_rms", "navigation σ, rms", "tab:orange"),
    ]:
        med, lo, hi = [], [], []
        for k in LEVELS:
            v = np.array(
                [number(r[column]) for r in rows if number(r["noise_scale"]) == k and r["completed"] == "true"]
            )
            med.append(np.median(v))
            lo.append(np.percentile(v, 5))
            hi.append(np.percentile(v, 95))
        a.plot(LEVELS, med, "o-", color=colour, label=label)
        a.fill_between(LEVELS, lo, hi, color=colour, alpha=0.15, lw=0)
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xlabel("noise scale (× the default grade)")
    a.set_ylabel("m (median, p5–p95 over the seeds that complete)")
    a.legend(fontsize=8)
    for name in SHOWN:
        mean = [
            np.mean(
                [
                    100 * number(r[f"{name}_relative_error"])
                    for r in rows
                    if number(r["noise_scale"]) == k and r["completed"] == "true"
                ]
            )
            for k in LEVELS
        ]
        b.plot(LEVELS, mean, "o-", label=name)
    b.axhline(0, color="grey", lw=0.5)
    b.set_xscale("log")
    b.set_xlabel("noise scale (× the default grade)")
    b.set_ylabel("mean relative error over the seeds (%)")
    b.legend(fontsize=8)
    fig.suptitle("campaigns/sensor_grade.toml: 50 seeds at each grade")
    save(fig, path)


def information(summary):
    """(estimate → (crb, well excited)) of a run's summary."""
    out = {}
    for d in json.loads(summary.read_text())["information"]:
        for name, b, w in zip(d["parameters"], d["crb"], d["well_excited"]):
            out[name] = (b, w)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--master", default=str(ROOT / "dist" / "gannet-master"))
    ap.add_argument("--work", help="where the runs go (default: a temporary folder)")
    ap.add_argument("--figures", default=str(ROOT / "docs" / "figures"))
    args = ap.parse_args()
    work = pathlib.Path(args.work or tempfile.mkdtemp(prefix="sensor-study-"))
    figures = pathlib.Path(args.figures)
    missions, campaigns = ROOT / "missions", ROOT / "campaigns"

    master(args.master, "run", str(missions / "sensors.toml"), "--no-plots", "--out", str(work / "sensors"))
    t = table(work / "sensors" / "results.csv")
    fig_measured(t, figures / "sensors_measured.svg")
    fig_navigation(t, figures / "navigation_error.svg")

    crb, excited = {}, {}
    for tf in TIME_CONSTANTS:
        out = work / f"estimation-tf{tf:g}"
        master(
            args.master,
            "run",
            str(missions / "estimation-sensors.toml"),
            "--no-plots",
            "--out",
            str(out),
            "--set",
            f"autopilot.filter_time_constant={tf}",
        )
        for name, (b, w) in information(out / "summary.json").items():
            crb[(tf, name)] = b
            excited[(tf, name)] = w
    for name in ("estimation_noise", "sensor_grade"):
        master(args.master, "campaign", str(campaigns / f"{name}.toml"), "--out", str(work / name))
    est = runs(work / "estimation_noise" / "runs.csv")
    grade = runs(work / "sensor_grade" / "runs.csv")
    fig_estimates(est, crb, figures / "estimates_over_seeds.svg")
    fig_grade(grade, figures / "error_vs_grade.svg")

    print("| T_f (s) | projection | completed | estimate | well excited | bias (mean) | spread (sd) | CRB |")
    print("|---|---|---|---|---|---|---|---|")
    for tf in TIME_CONSTANTS:
        for proj, label in [("1", "on"), ("2", "off")]:
            sel = [r for r in est if number(r["filter_time_constant"]) == tf and r["projection"] == proj]
            done = [r for r in sel if r["completed"] == "true"]
            for name in SHOWN:
                v = np.array([100 * number(r[f"{name}_relative_error"]) for r in done])
                b = crb.get((tf, name))
                cells = [f"{v.mean():+.2f} %", f"{v.std(ddof=1):.2f} %"] if len(v) > 1 else ["–", "–"]
                print(
                    f"| {tf:g} | {label} | {len(done)}/{len(sel)} | {name} | "
                    f"{'yes' if excited.get((tf, name)) else 'no'} | {cells[0]} | {cells[1]} | "
                    f"{100 * b:.2f} % |"
                    if b is not None
                    else "| – |"
                )
    print()
    print(
        "| noise scale | completed | tracking rms (m) | navigation rms (m) | σ rms (m) | "
        + " | ".join(f"{n} bias" for n in SHOWN)
        + " |"
    )
    print("|---" * (5 + len(SHOWN)) + "|")
    for k in LEVELS:
        sel = [r for r in grade if number(r["noise_scale"]) == k]
        done = [r for r in sel if r["completed"] == "true"]
        med = lambda c: np.median([number(r[c]) for r in done])  # noqa: E731
        bias = [np.mean([100 * number(r[f"{n}_relative_error"]) for r in done]) for n in SHOWN]
        print(
            f"| {k:g} | {len(done)}/{len(sel)} | {med('tracking_rms'):.3f} | {med('navigation_rms'):.3f} | "
            f"{med('position_sigma_rms'):.3f} | " + " | ".join(f"{b:+.2f} %" for b in bias) + " |"
        )


if __name__ == "__main__":
    main()
