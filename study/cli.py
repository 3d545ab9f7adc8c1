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


def _cmd_reach(args: argparse.Namespace) -> int:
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
    elif args.what == "sim":
        result = bench.bench_sim(steps=args.n or 5000)
    elif args.what == "step":
        result = bench.bench_step(trials=args.n or 6, seed=args.seed)
    elif args.what == "study":
        if args.participants < 1:
            raise UsageError(f"--participants must be >= 1, got {args.participants}")
        result = bench.bench_study(participants=args.participants, seed=args.seed or 1)
    else:
        result = bench.bench_train(interactions=args.n or 30, seed=args.seed)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:>16}: {value}")
    return 0


def _cmd_trial(args: argparse.Namespace) -> int:
    import numpy as np

    from assist.base import NoAssist
    from robot.render import Camera, render, save_gif
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.interface import InterfaceConfig, Participant
    from study.participants import DeviceParticipant, SimulatedConfig, SimulatedParticipant
    from study.tasks import get_task
    from study.trial import run_trial

    task = get_task(args.task)
    config = SimulatedConfig(
        style=args.style, sigma=args.sigma, deadband=args.deadband, delay=args.delay
    )
    interface = InterfaceConfig(max_speed=args.speed)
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

        participant: Participant
        if args.input == "simulated":
            participant = simulated()
        else:
            from study import devices

            device = (
                devices.KeyboardDevice(scene.client)
                if args.input == "keyboard"
                else devices.JoystickDevice()
            )
            participant = DeviceParticipant(device)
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
            )
        if args.gif and frames:
            frames.append(render(scene.client, camera))
            save_gif(frames, args.gif, fps=args.fps)
    m = result.metrics(ref_time)
    summary = {
        "task": task.name,
        "outcome": result.outcome,
        "success": result.success,
        "duration_s": round(result.duration_s, 3),
        "input_time_s": round(m["input_time_s"], 3),
        "effort": None if np.isnan(m["effort"]) else round(m["effort"], 4),
        "final_error_m": round(result.final_error_m, 4),
        "mean_beta": round(m["mean_beta"], 4),
        "motion_effort_rad": round(m["motion_effort"], 4),
        "conflict_fraction": round(m["conflict_fraction"], 4),
        "faults": result.faults,
        "reference_time_s": None if np.isnan(ref_time) else round(ref_time, 3),
        "seed": args.seed,
    }
    if args.json:
        print(json.dumps(summary))
    else:
        for key, value in summary.items():
            print(f"{key:>18}: {value}")
        if args.gif:
            print(f"{'gif':>18}: {args.gif}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from study.protocol import describe, load_protocol, protocol_sha256

    protocol = load_protocol(args.file)
    print(describe(protocol))
    print(f"sha256: {protocol_sha256(protocol)}")
    print(f"{args.file}: valid")
    return 0


def _cmd_experiment(args: argparse.Namespace) -> int:
    from analysis.figures import experiment_figure, save
    from study.experiments import run_experiment

    table = run_experiment(args.name, seeds=args.seeds, workers=args.workers, quick=args.quick)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = args.name.replace("-", "_")
    (out / f"{stem}.json").write_text(json.dumps(table, indent=1) + "\n")
    figure = save(experiment_figure(table), out / f"{stem}.png")
    if args.json:
        print(json.dumps({k: v for k, v in table.items() if k not in ("beta", "per_seed")}))
    else:
        for key, value in table.items():
            if key not in ("beta", "per_seed"):
                print(f"{key:>14}: {value}")
        print(f"{'table':>14}: {out / f'{stem}.json'}")
        print(f"{'figure':>14}: {figure}")
    return 0


def _phases(text: str | None) -> list[str] | None:
    return None if text is None else [name.strip() for name in text.split(",") if name.strip()]


def _cmd_run(args: argparse.Namespace) -> int:
    from study.runner import run

    out = args.out
    if out is None:
        from study.protocol import load_protocol

        out = Path("runs") / load_protocol(args.protocol).study
    folder = run(
        args.protocol,
        out,
        args.participants,
        args.workers,
        args.seed,
        backend=args.backend,
        address=args.address,
        phases=_phases(args.phases),
    )
    print(f"run folder: {folder}")
    return 0


def _cmd_resume(args: argparse.Namespace) -> int:
    from study.runner import resume

    folder = resume(
        args.folder,
        workers=args.workers,
        backend=args.backend,
        address=args.address,
        phases=_phases(args.phases),
    )
    print(f"run folder: {folder}")
    return 0


def _cmd_session(args: argparse.Namespace) -> int:
    from study.session import run_session

    result = run_session(
        args.protocol,
        args.participant,
        input_kind=args.input,
        out=args.out,
        resume=args.resume,
        countdown=args.countdown,
    )
    return 0 if result.complete else 1


def _cmd_demo(args: argparse.Namespace) -> int:
    import time

    from study.runner import resume, run

    out = Path(args.out)
    protocol = Path(__file__).resolve().parents[1] / "protocols" / "smoke.yaml"
    t0 = time.perf_counter()
    if (out / "meta.json").is_file():
        print(f"{out} holds a run: resuming it (remove the folder for a fresh one)")
        folder = resume(out, workers=args.workers)
    else:
        print(f"running {protocol.name} with simulated participants into {out}")
        folder = run(protocol, out, workers=args.workers, seed=args.seed)
    print(f"run folder: {folder} ({time.perf_counter() - t0:.0f} s)")
    print(f"report: {_write_report(folder)}")
    return 0


def _write_report(folder: Path) -> Path:
    from analysis.report import write_report

    return write_report(folder)


def _cmd_report(args: argparse.Namespace) -> int:
    import json as json_module

    path = _write_report(Path(args.folder))
    stats = json_module.loads((path.parent / "stats.json").read_text())
    for record in stats["hypotheses"]:
        verdict = "supported" if record["supported"] else "not supported"
        print(f"{record['hypothesis']:>7}: {verdict}")
    print(f"report: {path}")
    print(f"statistics: {path.parent / 'stats.json'}")
    return 0


def _cmd_power(args: argparse.Namespace) -> int:
    from analysis.report import power_table

    table = power_table(args.folder)
    if args.json:
        print(table.to_json(orient="records"))
    else:
        with_pandas = table.to_string(index=False)
        print(with_pandas)
    return 0


def _batch_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--backend",
        choices=["process", "ray"],
        default="process",
        help="process: spawned processes here (default); ray: Ray tasks",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join (default: RAY_ADDRESS, else a local instance)",
    )
    p.add_argument(
        "--phases", default=None, help="comma-separated phases to run (default: all, in order)"
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``sari`` (exposed for tests and docs)."""
    parser = argparse.ArgumentParser(
        prog="sari", description="Study harness for learned shared autonomy."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "demo", help="a short simulated study end to end (protocols/smoke.yaml), then its report"
    )
    p.add_argument("--out", default="runs/demo", help="run folder (default: runs/demo)")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the protocol's)")
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("reach", help="scripted reach through the safety filter; writes a picture")
    p.add_argument("--out", default="runs/reach", help="output folder (default: runs/reach)")
    p.set_defaults(func=_cmd_reach)

    p = sub.add_parser("render", help="render the scene headless to a PNG")
    p.add_argument("--out", default="scene.png", help="PNG path (default: scene.png)")
    p.add_argument("--top", action="store_true", help="top-down view")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("trial", help="one trial of one task; prints its metrics")
    p.add_argument("--task", required=True, help="notepad, tape, soup_can, cup, drawer or glass")
    p.add_argument("--style", default="direct", help="simulated style: direct, arc or cautious")
    p.add_argument("--sigma", type=float, default=0.1, help="joystick noise [full deflection]")
    p.add_argument(
        "--deadband", type=float, default=0.05, help="joystick deadband [full deflection]"
    )
    p.add_argument("--delay", type=float, default=0.2, help="reaction delay [s]")
    p.add_argument("--speed", type=float, default=0.15, help="hand speed at full deflection [m/s]")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--input", choices=["simulated", "keyboard", "joystick"], default="simulated")
    p.add_argument(
        "--gui", action="store_true", help="open the PyBullet window, paced to real time"
    )
    p.add_argument(
        "--gif", default=None, help="write an animated GIF of the trial (rendered headless)"
    )
    p.add_argument("--fps", type=float, default=10.0, help="GIF frames per second")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_trial)

    p = sub.add_parser("validate", help="check a study protocol (YAML) and summarize it")
    p.add_argument("file", help="protocol file, e.g. protocols/paper.yaml")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("experiment", help="the paper's simulations: recognition, return, new-tasks")
    p.add_argument("name", choices=["recognition", "return", "new-tasks"])
    p.add_argument("--seeds", type=int, default=5, help="independent seeds (default 5)")
    p.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: all cores)"
    )
    p.add_argument(
        "--out", default="runs/experiments", help="folder for the JSON table and PNG figure"
    )
    p.add_argument(
        "--quick", action="store_true", help="fewer demonstrations and training steps (smoke runs)"
    )
    p.add_argument("--json", action="store_true", help="print the table as one JSON object")
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("bench", help="benchmarks (JSON with --json)")
    p.add_argument("what", choices=["safety", "sim", "step", "train", "study"])
    p.add_argument(
        "--participants",
        type=int,
        default=4,
        help="study: simulated participants of protocols/paper.yaml (default 4)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "-n",
        type=int,
        default=None,
        help="samples (safety), steps (sim), trials (step), interactions (train)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("run", help="run a protocol's simulated participants into a run folder")
    p.add_argument("protocol", help="protocol file, e.g. protocols/smoke.yaml")
    p.add_argument("--participants", type=int, default=None, help="participants to run")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--out", default=None, help="run folder (default runs/<study>)")
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the protocol's)")
    _batch_options(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("report", help="statistics and figures of a run: RUN/report/index.html")
    p.add_argument("folder", help="the run folder")
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser(
        "power", help="participants needed for 80%% power, from a run's effect sizes"
    )
    p.add_argument("folder", help="the run folder")
    p.add_argument("--json", action="store_true", help="print JSON records")
    p.set_defaults(func=_cmd_power)

    p = sub.add_parser("resume", help="continue a stopped run")
    p.add_argument("folder", help="the run folder")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    _batch_options(p)
    p.set_defaults(func=_cmd_resume)

    p = sub.add_parser(
        "session", help="a real participant's session; the experimenter drives it from here"
    )
    p.add_argument("protocol", help="protocol file with participants.real")
    p.add_argument("--participant", required=True, help="pseudonym, e.g. P07 (never a name)")
    p.add_argument(
        "--input", choices=["keyboard", "joystick"], default=None, help="default: the protocol's"
    )
    p.add_argument("--out", default=None, help="run folder, may be shared (default runs/<study>)")
    p.add_argument("--resume", action="store_true", help="continue this participant's session")
    p.add_argument(
        "--countdown", type=float, default=3.0, help="wait after start before a trial [s]"
    )
    p.set_defaults(func=_cmd_session)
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
