"""``sari render``, ``sari reach`` and ``sari trial``: the scene, the filter and one trial."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from study.commands.command_spec import Command
from study.commands.flags import renamed
from study.errors import UsageError

if TYPE_CHECKING:
    from robot.scene import Scene
    from study.trial.loop import TrialResult
    from study.trial.teleop import Participant


def render_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari render``."""
    p.add_argument("--out", default="scene.png", help="PNG path (default: scene.png)")
    p.add_argument("--top", action="store_true", help="top-down view")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)


def render(args: argparse.Namespace) -> int:
    """A headless picture of the scene."""
    from robot.render import Camera, render, save_png
    from robot.scene import Scene

    camera = (
        Camera.top_down(args.width, args.height)
        if args.top
        else Camera(width=args.width, height=args.height)
    )
    with Scene() as scene:
        path = save_png(render(scene.client, camera), args.out)
    print(f"wrote {path}")
    return 0


def reach_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari reach``."""
    p.add_argument("--out", default="runs/reach", help="output folder (default: runs/reach)")


def reach(args: argparse.Namespace) -> int:
    """The scripted reach through the safety filter, with a picture and a summary.

    The reach pushes 10 cm into the table below the notepad; the picture draws the
    filter's table margin there (a square at ``table_z + table_margin``), where the
    hand must stop.
    """
    from robot.render import render, save_png
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.experiments.reach import demo_waypoints, scripted_reach

    out = Path(args.out)
    with Scene() as scene:
        flt = SafetyFilter()
        log = scripted_reach(scene, flt, demo_waypoints(scene))
        summary = log.summary(scene, flt)
        import numpy as np

        margin = flt.config.table_margin
        x, y, _ = scene.target("notepad")
        z = scene.panda.table_z + margin
        half = 0.12
        square = np.array(
            [[x - half, y - half, z], [x + half, y - half, z], [x + half, y + half, z],
             [x - half, y + half, z], [x - half, y - half, z]]
        )  # fmt: skip
        picture = render(
            scene.client,
            trajectories=[np.array(log.ee), square],
            labels=["end effector", f"table margin ({100 * margin:.0f} cm above the top)"],
        )
        path = save_png(picture, out / "demo.png")
    (out / "demo.json").write_text(json.dumps(summary, indent=2) + "\n")
    print("Scripted reach through the safety filter (notepad, into the table, open the drawer)")
    for key, value in summary.items():
        print(f"  {key:>22}: {value}")
    print(
        f"  the reach aimed 10 cm below the table top; the filter held the hand "
        f"{summary['min_ee_height_m']} m above it (table margin {margin} m, drawn in the picture)"
    )
    print(f"picture: {path}")
    print(f"summary: {out / 'demo.json'}")
    return 0


def trial_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari trial``."""
    p.add_argument("--task", required=True, help="notepad, tape, soup_can, cup, drawer or glass")
    p.add_argument("--style", default="direct", help="simulated style: direct, arc or cautious")
    p.add_argument("--sigma", type=float, default=0.1, help="joystick noise [full deflection]")
    p.add_argument(
        "--deadband", type=float, default=0.05, help="joystick deadband [full deflection]"
    )
    p.add_argument("--delay", type=float, default=0.2, help="reaction delay [s]")
    p.add_argument(
        "--max-speed",
        type=float,
        default=0.15,
        help="hand speed at full deflection [m/s] (protocol: interface.max_speed; the "
        "participant's cruise deflection is participants.simulated.speed)",
    )
    p.add_argument(
        "--speed",
        nargs="?",
        action=renamed(
            "--speed",
            "--max-speed",
            "the hand's speed at full deflection [m/s] (protocol interface.max_speed), "
            "not participants.simulated.speed, which is a deflection in (0, 1]",
        ),
        help=argparse.SUPPRESS,
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--input", choices=["simulated", "keyboard", "joystick"], default="simulated")
    p.add_argument(
        "--gui", action="store_true", help="open the PyBullet window, paced to real time"
    )
    p.add_argument(
        "--countdown",
        type=float,
        default=3.0,
        help="with --gui and a person: countdown in the window before the trial [s]",
    )
    p.add_argument(
        "--hold", type=float, default=2.0, help="with --gui: keep the end message on screen [s]"
    )
    p.add_argument(
        "--gif", default=None, help="write an animated GIF of the trial (rendered headless)"
    )
    p.add_argument("--fps", type=float, default=10.0, help="GIF frames per second (> 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def trial(args: argparse.Namespace) -> int:
    """One trial of one task by a simulated participant or a person; prints its metrics."""
    import numpy as np

    from assist.base import NoAssist
    from robot.render import Camera, render, save_gif
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.people.config import SimulatedConfig
    from study.people.simulated import SimulatedParticipant
    from study.trial.display import JOYSTICK_KEYS, KEYBOARD_KEYS, DisplaySpec
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task
    from study.trial.teleop import InterfaceConfig

    task = get_task(args.task)
    config = SimulatedConfig(
        style=args.style, sigma=args.sigma, deadband=args.deadband, delay=args.delay
    )
    interface = InterfaceConfig(max_speed=args.max_speed)
    if args.input != "simulated" and not args.gui and args.input == "keyboard":
        raise UsageError("--input keyboard reads keys from the PyBullet window: add --gui")
    with Scene(gui=args.gui) as scene:
        safety = SafetyFilter()

        def simulated() -> SimulatedParticipant:
            return SimulatedParticipant(config, interface)

        # The effort's reference: an unassisted rollout of the simulated participant, same seed.
        reference = run_trial(
            scene,
            task,
            simulated(),
            NoAssist(),
            safety,
            rng=np.random.default_rng(args.seed),
            interface=interface,
        )
        ref_time = reference.duration_s if reference.success else float("nan")
        frames: list[np.ndarray] = []
        camera = Camera(width=320, height=240)
        every = max(1, round(1.0 / (args.fps * scene.panda.dt)))

        def grab(k: int, s: Scene) -> None:
            if k % every == 0:
                frames.append(render(s.client, camera))

        participant = simulated() if args.input == "simulated" else _person(args.input, scene)
        if args.input == "simulated" and not args.gui and not args.gif:
            result = reference  # the unassisted trial is the trial itself
        else:
            result = run_trial(
                scene,
                task,
                participant,
                NoAssist(),
                safety,
                rng=np.random.default_rng(args.seed),
                interface=interface,
                paced=args.gui,
                observer=grab if args.gif else None,
                display=DisplaySpec(
                    trial=1,
                    total=1,
                    countdown_s=args.countdown if args.input != "simulated" else 0.0,
                    keys=JOYSTICK_KEYS if args.input == "joystick" else KEYBOARD_KEYS,
                ),
            )
            if args.gui:
                time.sleep(args.hold)  # the end message, before the window closes
        if args.gif and frames:
            frames.append(render(scene.client, camera))
            save_gif(frames, args.gif, fps=args.fps)
    summary = _summary(result, ref_time, args.seed)
    if args.json:
        print(json.dumps(summary))
    else:
        for key, value in summary.items():
            print(f"{key:>18}: {value}")
        if args.gif:
            print(f"{'gif':>18}: {args.gif}")
    return 0


def _person(kind: str, scene: Scene) -> Participant:
    """A person at the keyboard (keys from the scene's window) or the joystick."""
    from study.trial import devices
    from study.trial.teleop import DeviceParticipant

    device = (
        devices.KeyboardDevice(scene.client) if kind == "keyboard" else devices.JoystickDevice()
    )
    return DeviceParticipant(device)


def _summary(result: TrialResult, ref_time: float, seed: int) -> dict[str, Any]:
    """The trial's metrics as ``sari trial`` prints them (rounded; NaN as None)."""
    import math

    m = result.metrics(ref_time)
    summary: dict[str, Any] = {
        "task": result.task,
        "outcome": result.outcome,
        "success": result.success,
        "duration_s": round(result.duration_s, 3),
        "input_time_s": round(m["input_time_s"], 3),
        "effort": None if math.isnan(m["effort"]) else round(m["effort"], 4),
        "final_error_m": round(result.final_error_m, 4),
        "mean_beta": round(m["mean_beta"], 4),
        "motion_effort_rad": round(m["motion_effort"], 4),
        "conflict_fraction": round(m["conflict_fraction"], 4),
        "faults": result.faults,
        "reference_time_s": None if math.isnan(ref_time) else round(ref_time, 3),
        "seed": seed,
    }
    if result.achieved_hz is not None:
        summary["achieved_hz"] = round(result.achieved_hz, 1)
        summary["control_hz"] = round(1.0 / result.dt, 1)
    return summary


REACH = Command(
    "reach",
    "scripted reach through the safety filter, down to the table's margin and held "
    "there; writes a picture with the margin drawn",
    reach_arguments,
    reach,
)
"""``sari reach``."""


RENDER = Command(
    "render",
    "render the scene headless to a PNG",
    render_arguments,
    render,
)
"""``sari render``."""


TRIAL = Command(
    "trial",
    "one trial of one task; prints its metrics",
    trial_arguments,
    trial,
)
"""``sari trial``."""
