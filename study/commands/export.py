"""``sari export`` (a run as a LeRobot dataset) and ``sari replay`` (a recorded trial shown)."""

from __future__ import annotations

import argparse

from study.commands.command_spec import Command
from study.commands.flags import renamed
from study.errors import UsageError


def export_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari export``."""
    p.add_argument("run", help="the run folder")
    p.add_argument("--format", default="lerobot", help="dataset format (lerobot)")
    p.add_argument("--out", required=True, help="dataset folder to create")
    p.add_argument("--force", action="store_true", help="replace an existing dataset folder")
    p.add_argument("--video", action="store_true", help="also a rendered video per episode")


def export(args: argparse.Namespace) -> int:
    """Write a run folder as a LeRobot v3.0 dataset, read it back, print the counts."""
    from analysis.export import export_lerobot, read_lerobot
    from study.store.meta import versions
    from study.store.provenance import code_revision

    if args.format != "lerobot":
        raise UsageError(f"unknown export format {args.format!r} (known: lerobot)")
    from study.store.integrity import checked

    checked(args.run, "export")
    video = None
    if args.video:
        import importlib.util

        if importlib.util.find_spec("av") is None:
            raise UsageError(
                "--video needs PyAV to encode the episodes, which this install lacks: "
                "pip install -e '.[video]'"
            )
        from study.replay.video import RenderedTrials

        video = RenderedTrials(args.run)
    try:
        summary = export_lerobot(
            args.run,
            args.out,
            overwrite=args.force,
            exported_by={"code_revision": code_revision(), "versions": versions()},
            video=video,
        )
    finally:
        if video is not None:
            video.close()
    back = read_lerobot(summary.folder)
    print(f"wrote {summary.folder} (LeRobot {back.info['codebase_version']}, {summary.fps} fps)")
    print(f"  episodes: {len(back.episodes)} (trials that ran)")
    print(f"  frames:   {len(back.frames)} (control steps)")
    print(f"  tasks:    {', '.join(summary.tasks)}")
    for line in summary.left_out:
        print(f"  left out: {line}")
    return 0


def replay_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``sari replay``."""
    p.add_argument("run", help="the run folder")
    p.add_argument(
        "--trial",
        required=True,
        help="trial id, e.g. learn-004; in a run of several participants, theirs too: "
        "S02/learn-004 (or --participant S02)",
    )
    p.add_argument("--participant", default=None, help="pseudonym (when several have the id)")
    p.add_argument("--gif", default=None, help="write an annotated GIF here (headless)")
    p.add_argument("--gui", action="store_true", help="play it in the PyBullet window")
    p.add_argument("--fps", type=float, default=10.0, help="GIF pictures per second of trial")
    p.add_argument("--rate", type=float, default=1.0, help="--gui: times real time")
    p.add_argument(
        "--speed",
        nargs="?",
        action=renamed("--speed", "--rate", "the pace of the replay, times real time"),
        help=argparse.SUPPRESS,
    )


def replay(args: argparse.Namespace) -> int:
    """Show a recorded trial: an annotated GIF (headless) or the PyBullet window."""
    from study.replay import load_trial, replay_gif, replay_gui

    if bool(args.gif) == bool(args.gui):
        raise UsageError("choose one of --gif OUT.gif and --gui")
    participant, sep, trial_id = args.trial.rpartition("/")
    if sep and args.participant is not None and participant != args.participant:
        raise UsageError(
            f"--trial {args.trial!r} names participant {participant!r}, "
            f"--participant {args.participant!r}: give one"
        )
    trial = load_trial(args.run, trial_id, participant or args.participant)
    who = f"{trial.row['participant']}/{trial.row['trial_id']}"
    if args.gui:
        replay_gui(trial, speed=args.rate)
        print(f"replayed {who} ({len(trial.steps)} steps)")
        return 0
    path, frames = replay_gif(trial, args.gif, fps=args.fps)
    print(f"wrote {path}: {who}, {frames} pictures of {len(trial.steps)} steps")
    return 0


EXPORT = Command(
    "export",
    "a run folder as a dataset (LeRobot v3.0 layout)",
    export_arguments,
    export,
)
"""``sari export``."""


REPLAY = Command(
    "replay",
    "show a recorded trial again (GIF or window)",
    replay_arguments,
    replay,
)
"""``sari replay``."""
