"""The simulated arm in side view: links, the elbow's parallelogram, the centres of mass, the task.

``python -m pipeline.figures.arm [out.png]`` draws ``phantom.urdf`` as pybullet poses it (default
``docs/figures/arm.png``) at the start of a letter on the writing plane and over a 3-block obstacle,
with the default task placement, so the picture is the model the simulation runs.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pybullet as p

from pipeline.figures.common import MM, save
from pipeline.sim import Arm, ArmGeometry, Placement, inverse
from pipeline.sim.phantom_kinematics import URDF_PATH
from pipeline.sim.reference import letter_like, obstacle_like

Points = Mapping[str, tuple[np.ndarray, np.ndarray]]  # link -> (frame origin, centre of mass), world

# (from link's origin, to link's origin, style): the links as bars between joint axes
_BARS = (
    ("turret", "upper_arm", {"color": "0.4", "lw": 4}),
    ("upper_arm", "forearm", {"color": "tab:blue", "lw": 3}),
    ("forearm", "pen", {"color": "tab:blue", "lw": 2}),
    ("pen", "pen_tip", {"color": "k", "lw": 1.2}),
    ("crank", "link_c", {"color": "tab:orange", "lw": 3}),
)


def _side(x: np.ndarray, along: np.ndarray | None = None) -> np.ndarray:
    """World points (..., 3) -> (horizontal coordinate, height) in millimetres.

    With ``along`` (a horizontal unit vector, the arm's plane) the coordinate is signed, so what
    sits behind the waist axis (the counterweights) stays behind; without, it is the distance from
    the axis (for pen paths, which leave the arm's plane as the waist turns).
    """
    x = np.asarray(x, dtype=float)
    r = x[..., :2] @ along if along is not None else np.hypot(x[..., 0], x[..., 1])
    return np.stack([r, x[..., 2]], axis=-1) * MM


def figure(
    poses: Sequence[tuple[str, Points]],
    masses: Mapping[str, float],
    paths: Mapping[str, np.ndarray],
    path: Path,
    title: str = "",
) -> Path:
    """One panel per ``(label, points)`` pose; ``masses[link]`` (kg) label the centres of mass;
    ``paths[name]`` (T, 3) are pen paths in the world frame, drawn in every panel."""
    fig, axes = plt.subplots(1, len(poses), figsize=(5.2 * len(poses), 3.9), squeeze=False)
    for ax, (label, pts) in zip(axes[0], poses):
        elbow = pts["forearm"][0][:2]
        plane = elbow / np.linalg.norm(elbow)  # the elbow is always in front of the waist axis
        ax.axhline(0.0, color="0.5", lw=1)
        for a, b, style in _BARS:
            seg = _side(np.stack([pts[a][0], pts[b][0]]), plane)
            ax.plot(seg[:, 0], seg[:, 1], solid_capstyle="round", **style)
        # link_c runs from the crank pin, parallel to the upper arm, to the forearm: the loop
        origin, com = pts["link_c"]
        seg = _side(np.stack([origin, 2 * com - origin]), plane)
        ax.plot(seg[:, 0], seg[:, 1], color="tab:orange", lw=2, ls="--", label="parallelogram (passive)")
        for link, m in masses.items():
            c = _side(pts[link][1], plane)
            ax.plot(*c, "o", ms=3 + 40 * m, mfc="none", mec="tab:red", mew=1.2)
            ax.annotate(f"{link} {m * 1e3:.1f} g", c, fontsize=6, xytext=(4, -9), textcoords="offset points")
        for (name, x), colour in zip(paths.items(), ("tab:green", "tab:purple", "tab:brown")):
            s = _side(x)
            ax.plot(s[:, 0], s[:, 1], color=colour, lw=1, label=name)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel(
            "horizontal, in the arm's plane (mm; pen paths: distance from the waist axis)", fontsize=7
        )
        ax.set_ylabel("height above the table (mm)", fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6, loc="upper right")
    fig.suptitle(title or "the simulated arm, side view (circles: centres of mass, area ~ mass)", fontsize=9)
    fig.tight_layout()
    return save(fig, path)


def main(argv: Sequence[str] | None = None) -> int:
    """Draw ``phantom.urdf`` at a writing pose and over the obstacle into ``argv[0]``."""
    out = Path((argv or sys.argv[1:] or ["docs/figures/arm.png"])[0])
    geom, placement = ArmGeometry.from_urdf(), Placement()
    masses = {
        link.get("name"): float(link.find("inertial/mass").get("value"))
        for link in ET.parse(URDF_PATH).getroot().iter("link")
        if link.get("name") in ("upper_arm", "forearm", "crank", "link_c")
    }
    letter = placement.to_world(letter_like(2.0)[1])
    over = placement.to_world(obstacle_like(3)[1])
    client = p.connect(p.DIRECT)
    try:
        arm = Arm(client)
        top = int(np.argmax(over[:, 2]))
        poses = [
            ("writing: start of a letter", arm.link_points(inverse(letter[0], geom))),
            ("over the 3-block obstacle", arm.link_points(inverse(over[top], geom))),
        ]
    finally:
        p.disconnect(client)
    figure(poses, masses, {"letter (pen path)": letter, "over the obstacle": over}, out)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
