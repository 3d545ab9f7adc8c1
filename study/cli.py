"""The ``sari`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from analysis.errors import AnalysisError
from assist.errors import AssistError
from robot.errors import RobotError
from study.errors import StudyError, UsageError

KNOWN_ERRORS = (RobotError, AssistError, StudyError, AnalysisError)


def _cmd_render(args: argparse.Namespace) -> int:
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


def _cmd_demo(args: argparse.Namespace) -> int:
    from robot.render import render, save_png
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.reach import demo_waypoints, scripted_reach

    out = Path(args.out)
    with Scene() as scene:
        flt = SafetyFilter()
        log = scripted_reach(scene, flt, demo_waypoints(scene))
        summary = log.summary(scene, flt)
        import numpy as np

        picture = render(scene.client, trajectories=[np.array(log.ee)], labels=["end effector"])
        path = save_png(picture, out / "demo.png")
    (out / "demo.json").write_text(json.dumps(summary, indent=2) + "\n")
    print("Scripted reach through the safety filter (notepad, into the table, open the drawer)")
    for key, value in summary.items():
        print(f"  {key:>22}: {value}")
    print(f"picture: {path}")
    print(f"summary: {out / 'demo.json'}")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from study import bench

    if args.n is not None and args.n < 1:
        raise UsageError(f"bench -n must be a positive count, got {args.n}")
    if args.what == "safety":
        result = bench.bench_safety_recorded(n=args.n or 10_000, seed=args.seed)
    else:
        result = bench.bench_sim(steps=args.n or 5000)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:>16}: {value}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``sari`` (exposed for tests and docs)."""
    parser = argparse.ArgumentParser(
        prog="sari", description="Study harness for learned shared autonomy."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("demo", help="scripted reach through the safety filter; writes a picture")
    p.add_argument("--out", default="runs/demo", help="output folder (default: runs/demo)")
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("render", help="render the scene headless to a PNG")
    p.add_argument("--out", default="scene.png", help="PNG path (default: scene.png)")
    p.add_argument("--top", action="store_true", help="top-down view")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("bench", help="benchmarks (JSON with --json)")
    p.add_argument("what", choices=["safety", "sim"])
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("-n", type=int, default=None, help="number of samples / steps")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``sari``; errors of the harness become one line on stderr and exit status 2."""
    args = build_parser().parse_args(argv)
    try:
        code: int = args.func(args)
    except KNOWN_ERRORS as exc:
        print(f"sari: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sari: interrupted", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
