"""The ``orchard`` command: parses arguments, calls the library, prints. Nothing else.

Every user error is an :class:`~orchard.errors.OrchardError`; it is printed as
one line on stderr and the exit code is 2. ``orchard validate`` exits 1 when
it finds problems; an interrupt (Ctrl-C) exits 130.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import NoReturn

from orchard._version import __version__
from orchard.errors import OrchardError

EXIT_FINDINGS = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
EXIT_CODES = """exit codes:
  0    success
  1    orchard validate found problems in the plan
  2    bad input or usage (one line on stderr; nothing written)
  130  interrupted (Ctrl-C); orchard plan keeps DIR/.trees for --resume"""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    from orchard.params import PlanParams

    defaults = PlanParams()
    parser = _Parser(
        prog="orchard",
        description="Harvest planning for apple-picking robots.",
        epilog=EXIT_CODES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"orchard {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    plan = sub.add_parser(
        "plan",
        help="plan a world and write DIR/plan.json",
        epilog=EXIT_CODES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    plan.add_argument("world", nargs="?", help="catalog world name or path to a world TOML")
    plan.add_argument("--apples", metavar="CSV", help="plan your own tree/row from an apple CSV")
    plan.add_argument("--units", help="length unit of --apples: m, cm, mm, ft or in (default: m)")
    plan.add_argument("--wood", metavar="MESH", help="wood mesh (OBJ/PLY/STL/GLB) for --apples")
    plan.add_argument(
        "--wood-up",
        choices=("z", "y"),
        help="up axis of --wood: z (default) or y (glTF's convention); the apples' is z",
    )
    plan.add_argument(
        "--ground-z",
        type=float,
        metavar="Z",
        help="z of the ground in --apples and --wood, in --units (default: 0); subtracted",
    )
    plan.add_argument(
        "--ground",
        choices=("auto", "wood", "flat"),
        help="the ground under --apples: the wood's when it slopes (auto, default), the "
        "wood's always, or flat at z = 0",
    )
    plan.add_argument(
        "--ground-csv",
        metavar="CSV",
        help="surveyed ground points (x, y, z in --units, --ground-z subtracted) for --apples",
    )
    plan.add_argument(
        "--robot", default="ur5-lift", help="catalog robot name or robot TOML (default: ur5-lift)"
    )
    plan.add_argument("--beta", type=float, help="zone diameter in m (default: 2 x arm reach)")
    plan.add_argument(
        "--zoning",
        choices=("cover", "hopp"),
        help=f"zoning method (default: {defaults.zoning})",
    )
    plan.add_argument(
        "--seed", type=int, help=f"random seed; same seed, same plan (default: {defaults.seed})"
    )
    plan.add_argument("--fleet", type=int, help=f"number of robots (default: {defaults.fleet})")
    plan.add_argument("--params", metavar="TOML", help="planner parameters file")
    plan.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    plan.add_argument(
        "--engine",
        choices=("local", "dask"),
        default="local",
        help="where trees are planned: local processes or a Dask cluster (default: local)",
    )
    plan.add_argument(
        "--scheduler", metavar="ADDRESS", help="Dask scheduler to use (with --engine dask)"
    )
    plan.add_argument("--resume", action="store_true", help="reuse finished trees in DIR/.trees")
    plan.add_argument(
        "--out",
        metavar="DIR",
        help="output folder: new, empty, or one orchard wrote (default: out/WORLD)",
    )
    plan.add_argument("--quiet", action="store_true", help="no progress output")

    validate = sub.add_parser("validate", help="re-check a written plan independently")
    validate.add_argument("plan_dir", metavar="PLAN_DIR")
    validate.add_argument(
        "--parent", metavar="DIR", help="a continuation's parent plan folder (default: beside it)"
    )
    validate.add_argument(
        "--robot",
        metavar="FILE",
        help="robot TOML (or catalog name) the plan's robot figures must match "
        "(default: each robot's model in the catalog)",
    )
    validate.add_argument(
        "--workers",
        type=int,
        help="processes for the geometry checks (default: 1, this process; same findings)",
    )
    validate.add_argument(
        "--engine",
        choices=("local", "dask"),
        default="local",
        help="where the geometry checks run: local processes or a Dask cluster (default: local)",
    )
    validate.add_argument(
        "--scheduler", metavar="ADDRESS", help="Dask scheduler to use (with --engine dask)"
    )

    show = sub.add_parser("show", help="draw one tree of a written plan")
    show.add_argument("plan_dir", metavar="PLAN_DIR")
    show.add_argument("--tree", required=True, help="tree id, e.g. t0")
    show.add_argument("--out", metavar="PNG", help="picture file (default: PLAN_DIR/tree_ID.png)")

    _field_parsers(sub)
    _add_export_parsers(sub)
    _add_size(sub)
    sub.add_parser("worlds", help="list the world catalog")
    sub.add_parser("robots", help="list the robot catalog")
    return parser


def _field_parsers(sub: argparse._SubParsersAction) -> None:
    simulate = sub.add_parser("simulate", help="execute a written plan stochastically: events")
    simulate.add_argument("plan_dir", metavar="PLAN_DIR")
    simulate.add_argument("--out", metavar="EVENTS.jsonl", required=True, help="new events file")
    simulate.add_argument("--pick-failure", type=float, default=0.0, metavar="P")
    simulate.add_argument("--retries", type=int, default=0, metavar="N", help="tries after a fail")
    simulate.add_argument("--found", type=float, default=0.0, metavar="P", help="per apple")
    simulate.add_argument("--missing", type=float, default=0.0, metavar="P", help="per apple")
    simulate.add_argument(
        "--down", action="append", default=[], metavar="ROBOT@T[+D]", help="e.g. r2@2h+30min"
    )
    simulate.add_argument("--time-noise", type=float, default=0.0, metavar="P")
    simulate.add_argument("--until", metavar="T", help="no events after T (e.g. 2h)")
    simulate.add_argument("--seed", type=int, default=0)
    replan = sub.add_parser("replan", help="a continuation plan from field events at time T")
    replan.add_argument("plan_dir", metavar="PLAN_DIR")
    replan.add_argument("--events", metavar="EVENTS.jsonl", required=True)
    replan.add_argument("--at", metavar="T", required=True, help="time, e.g. 7200, 2h, 90min")
    replan.add_argument("--out", metavar="NEW_DIR", required=True)
    replan.add_argument("--world", help="world of the plan (default: its name in the catalog)")
    replan.add_argument("--robot", help="robot of the plan (default: its model in the catalog)")
    replan.add_argument("--workers", type=int, default=1, help="processes for re-zoned trees")
    replan.add_argument(
        "--rezone",
        choices=("quick", "changed", "all"),
        default="quick",
        help="quick: changed trees keep their zones for the apples left (default); "
        "changed: they go through the tree stage; all: every tree does",
    )
    replan.add_argument("--no-pictures", action="store_true")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from orchard.field.run import run_simulate
    from orchard.field.simulate import FieldModel, parse_breakdowns, parse_duration_s

    model = FieldModel(
        pick_failure=args.pick_failure,
        retries=args.retries,
        found=args.found,
        missing=args.missing,
        time_noise=args.time_noise,
        down=parse_breakdowns(args.down),
        until_s=None if args.until is None else parse_duration_s(args.until, "--until"),
        seed=args.seed,
    )
    events = run_simulate(args.plan_dir, args.out, model)
    print(f"wrote {len(events)} events to {args.out}")
    return 0


def _cmd_replan(args: argparse.Namespace) -> int:
    from orchard.field.run import run_replan
    from orchard.field.simulate import parse_duration_s

    result = run_replan(
        args.plan_dir,
        args.events,
        parse_duration_s(args.at, "--at"),
        args.out,
        world=args.world,
        robot=args.robot,
        workers=args.workers,
        pictures=not args.no_pictures,
        rezone=args.rezone,
    )
    c = result.continuation
    print(
        f"{len(c.data['done'])} apples done; trees: {len(c.patched)} kept their zones for the "
        f"apples left, {len(c.rezoned)} zoned again, {len(c.kept)} unchanged; "
        f"makespan {c.data['metrics']['makespan_s']:.1f} s"
    )
    print(f"wrote {args.out}")
    return 0


def _add_export_parsers(sub: argparse._SubParsersAction[_Parser]) -> None:
    view = sub.add_parser("view", help="watch a written plan in Rerun (orchard[view])")
    view.add_argument("plan_dir", metavar="PLAN_DIR")
    view.add_argument("--save", metavar="FILE.rrd", help="write a recording instead of opening")
    export = sub.add_parser("export", help="a plan as a ROS 2 bag and/or per-robot CSVs")
    export.add_argument("plan_dir", metavar="PLAN_DIR")
    export.add_argument("--ros2", metavar="FILE.mcap", help="ROS 2 bag in MCAP (orchard[ros])")
    export.add_argument("--tasks", metavar="DIR", help="one task CSV per robot")


def _cmd_view(args: argparse.Namespace) -> int:
    from orchard.export import rerun_view

    if args.save is None:
        rerun_view.view(args.plan_dir)
        return 0
    print(f"wrote {rerun_view.export_rerun(args.plan_dir, args.save)}")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from orchard.export import export_plan

    for path in export_plan(args.plan_dir, ros2=args.ros2, tasks=args.tasks):
        print(f"wrote {path}")
    return 0


def _add_size(sub: argparse._SubParsersAction) -> None:
    size = sub.add_parser("size", help="how many robots: makespan and efficiency per fleet size")
    size.add_argument("world", help="catalog world name or path to a world TOML")
    size.add_argument("--robot", default="ur5-lift", help="catalog robot name or robot TOML")
    size.add_argument(
        "--fleet",
        help="fleet sizes, e.g. 1-16 or 1,2,4 (default: 1-16, or up to as many robots as "
        "the aisles hold at the safety distance)",
    )
    size.add_argument("--deadline", help="e.g. 8h, 90m, 2d: pick the smallest fleet meeting it")
    size.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    size.add_argument("--out", metavar="DIR", help="output folder (default: out/WORLD-size)")
    size.add_argument("--quiet", action="store_true", help="no progress output")


def _cmd_size(args: argparse.Namespace) -> int:
    from orchard.plan.sizing import run_size

    result = run_size(
        args.world,
        args.robot,
        args.fleet,
        args.deadline,
        args.out,
        workers=args.workers,
        quiet=args.quiet,
    )
    print(result.text, end="")
    print(f"\nwrote {result.out_dir}")
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    from orchard.run import PlanRequest, run_plan

    request = PlanRequest(
        world=args.world,
        apples_csv=args.apples,
        units=args.units,
        ground_z=args.ground_z,
        ground=args.ground,
        ground_csv=args.ground_csv,
        wood_mesh=args.wood,
        wood_up=args.wood_up,
        robot=args.robot,
        params_file=args.params,
        overrides={
            "beta_m": args.beta,
            "zoning": args.zoning,
            "seed": args.seed,
            "fleet": args.fleet,
        },
        out_dir=args.out,
        workers=args.workers,
        engine=args.engine,
        scheduler=args.scheduler,
        resume=args.resume,
        quiet=args.quiet,
    )
    result = run_plan(request)
    print(result.summary)
    print(f"\nwrote {result.out_dir}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from orchard.validate import check_plan_folder
    from orchard.validate.engine import validation_engine

    engine = validation_engine(args.workers, args.engine, args.scheduler)
    report = check_plan_folder(
        args.plan_dir, robot_file=args.robot, parent_dir=args.parent, engine=engine
    )
    for finding in report.findings:
        print(finding)
    if report.findings:
        print(f"{len(report.findings)} finding(s) in {args.plan_dir}", file=sys.stderr)
        return EXIT_FINDINGS
    print("; ".join([f"{args.plan_dir}: plan is valid", *report.summary_lines()]))
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    from orchard.report.pictures import draw_tree_from_folder

    out = draw_tree_from_folder(Path(args.plan_dir), args.tree, args.out)
    print(f"wrote {out}")
    return 0


def _cmd_catalog(kind: str) -> int:
    if kind == "worlds":
        from orchard.world import list_worlds

        rows = list_worlds()
    else:
        from orchard.fleet import list_robots

        rows = list_robots()
    width = max((len(name) for name, _ in rows), default=0)
    for name, description in rows:
        print(f"{name.ljust(width)}  {description}")
    return 0


# The modules each command needs, imported up front with Ctrl-C held back: some
# third-party imports catch BaseException and would swallow a KeyboardInterrupt.
_COMMAND_MODULES = {
    "plan": "orchard.run",
    "size": "orchard.plan.sizing",
    "validate": "orchard.validate.checker",  # the package loads its names on first use
    "show": "orchard.report.pictures",
    "simulate": "orchard.field.run",
    "replan": "orchard.field.run",
    "view": "orchard.export.rerun_view",
    "export": "orchard.export",
    "worlds": "orchard.world",
    "robots": "orchard.fleet",
}


@contextlib.contextmanager
def _sigint_held() -> Iterator[None]:
    """Delay Ctrl-C until the block ends (then it is raised as usual)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        with _sigint_held():  # a Ctrl-C now is raised when the imports are done
            parser = _parser()
            args = parser.parse_args(argv)
            if args.command is None:
                parser.print_help(sys.stderr)
                return EXIT_USAGE
            importlib.import_module(_COMMAND_MODULES[args.command])
        if args.command == "plan":
            return _cmd_plan(args)
        if args.command == "validate":
            return _cmd_validate(args)
        if args.command == "size":
            return _cmd_size(args)
        if args.command == "show":
            return _cmd_show(args)
        if args.command in ("simulate", "replan"):
            return _cmd_simulate(args) if args.command == "simulate" else _cmd_replan(args)
        if args.command in ("view", "export"):
            return _cmd_view(args) if args.command == "view" else _cmd_export(args)
        return _cmd_catalog(args.command)
    except OrchardError as exc:
        print(f"orchard: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("orchard: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SystemError as exc:
        if not _from_interrupt(exc):
            raise
        print("orchard: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _from_interrupt(exc: BaseException) -> bool:
    """``exc`` was caused by a Ctrl-C: Python's handler raised ``KeyboardInterrupt``
    inside a C call (a compiled numba kernel's dispatcher), and the interpreter turned
    that into ``SystemError: ... returned a result with an exception set``, the
    interrupt as its cause."""
    seen: set[int] = set()
    cause: BaseException | None = exc
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def run() -> NoReturn:
    """The console entry point: :func:`main`, then exit with its code. A Ctrl-C that
    arrives while the interpreter shuts down (after an interrupt was already handled,
    or a normal end) is ignored, so the exit code stays :func:`main`'s: Python resets
    its SIGINT handler to the default during shutdown, which would kill the process
    by the signal instead."""
    code = main()
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":
    run()
