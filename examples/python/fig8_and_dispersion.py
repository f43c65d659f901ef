"""The paper's Fig 8 and a landing-dispersion histogram, with matplotlib.

Left: Fig 8, the hop distance (Eq 20, back to launch height) of the Table 1 Hedgehog at
5000 rpm against the constant brake torque on slopes of 0°, 15° and 30°, from the stride model
(the sweep scenes/paper/fig5_8.ron). Right: where the engine model first touches down when the
flywheel speed and the brake torque scatter about the nominal 5000 rpm and 6 N·m
(scenes/hedgehog_phobos.ron): each sample is one `hopsim.run` with its own overrides.

    python examples/python/fig8_and_dispersion.py --out docs/python_fig8_dispersion.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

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


def dispersion(ax, samples: int, seed: int) -> np.ndarray:
    base = hopsim.load_scene(ROOT / "scenes" / "hedgehog_phobos.ron")
    rng = np.random.default_rng(seed)
    rpm = rng.normal(5000.0, 100.0, samples)
    torque = rng.normal(6.0, 0.5, samples)
    landing = np.empty(samples)
    for i in range(samples):
        scene = base.with_overrides({"maneuver.flywheel_rpm": rpm[i], "maneuver.brake.torque": torque[i]})
        landing[i] = hopsim.run(scene, "engine").summary["touchdowns"][0]["x_m"]
    ax.hist(landing, bins=max(5, samples // 10), color="tab:gray", edgecolor="black")
    ax.axvline(np.median(landing), color="tab:red", label=f"median {np.median(landing):.1f} m")
    ax.set_xlabel("first touchdown x (m)")
    ax.set_ylabel("samples")
    ax.set_title(f"Landing dispersion, engine: ω_f ~ N(5000, 100) rpm,\nτ̄ ~ N(6, 0.5) N·m, {samples} samples")
    ax.legend()
    return landing


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("fig8_dispersion.png"), help="PNG to write")
    parser.add_argument("--samples", type=int, default=200, help="dispersion samples")
    parser.add_argument("--seed", type=int, default=1, help="seed of the dispersion draws")
    args = parser.parse_args(argv)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    fig8(left)
    landing = dispersion(right, args.samples, args.seed)
    fig.savefig(args.out, dpi=80)
    print(f"wrote {args.out}: first touchdown {landing.mean():.2f} ± {landing.std(ddof=1):.2f} m")


if __name__ == "__main__":
    main()
