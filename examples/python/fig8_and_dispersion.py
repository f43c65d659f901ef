"""The paper's Fig 8 and a landing-dispersion histogram, with matplotlib.

Left: Fig 8, the hop distance (Eq 20, back to launch height) of the Table 1 Hedgehog at
5000 rpm against the constant brake torque on slopes of 0°, 15° and 30°, from the stride model
(the sweep scenes/paper/fig5_8.ron). Right: where the engine model brings the rover to rest in
the Monte Carlo landing study scenes/studies/landing_flat.ron (flywheel speed, brake, friction,
restitution and start position uncertain), with the study's target site.

    python examples/python/fig8_and_dispersion.py --out docs/python_fig8_dispersion.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import hopsim  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def fig8(ax) -> None:
    table = hopsim.sweep(ROOT / "scenes" / "paper" / "fig5_8.ron")
    reduced = table[table["model"] == "reduced"]
    for slope, rows in reduced.groupby("environment.slope_deg"):
        ax.plot(rows["maneuver.brake.torque"], rows["range_flat_m"], label=f"β = {slope:g}°")
    ax.set_xscale("log")
    ax.set_xlabel("brake torque τ̄ (N·m)")
    ax.set_ylabel("hop distance, Eq 20 (m)")
    ax.set_title("Fig 8: 5000 rpm, α = 45°, stride model")
    ax.legend()


def dispersion(ax, samples: int) -> dict:
    """The landing study scenes/studies/landing_flat.ron (engine, to rest): where the rover
    comes to rest, with the study's target site and its hit probability."""
    study = hopsim.montecarlo(ROOT / "scenes" / "studies" / "landing_flat.ron", samples=samples)
    rest = study.samples["rest_x_m"].dropna().to_numpy()
    stats = study.statistics
    site = stats["targets"][0]
    ax.hist(rest, bins=max(5, len(rest) // 5), color="tab:gray", edgecolor="black")
    ax.axvspan(site["from"], site["to"], color="tab:green", alpha=0.2,
               label=f"site {site['from']:g}–{site['to']:g} m: P = {site['probability']:.2f} "
                     f"[{site['ci95'][0]:.2f}, {site['ci95'][1]:.2f}]")
    ax.axvline(stats["keys"]["rest_x_m"]["p50"], color="tab:red", label="median")
    ax.set_xlabel("rest position x (m)")
    ax.set_ylabel("samples")
    ax.set_title(f"Landing dispersion: 1500 rpm, engine to rest\nstudies/landing_flat.ron, {stats['samples']} samples")
    ax.legend(fontsize="small")
    return stats


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("fig8_dispersion.png"), help="PNG to write")
    parser.add_argument("--samples", type=int, default=60, help="landing study samples (the study has 200)")
    args = parser.parse_args(argv)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    fig8(left)
    stats = dispersion(right, args.samples)
    fig.savefig(args.out, dpi=80)
    rest = stats["keys"]["rest_x_m"]
    print(f"wrote {args.out}: rest x {rest['mean']:.2f} ± {rest['sd']:.2f} m over {stats['samples']} samples")


if __name__ == "__main__":
    main()
