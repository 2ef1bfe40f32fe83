"""Command line: ./airbagfold run PLAN.json --out DIR (from the repository root)."""
import argparse
import json
import os
import signal
import sys
import time

from ..adapters.freecad_env import ensure_freecad
from ..meshing import gmsh_process
from ..core.errors import AirbagFoldError
from .paper import comparison_table
from .plan import load_plan


class RunInterrupted(BaseException):
    """A signal asked the run to stop (not an Exception: nothing on the way may keep it)."""


def _stop_on_signals():
    """SIGTERM, SIGINT (Ctrl-C) and SIGHUP end the run: Gmsh children are ended, the run
    unwinds (its staging folder removed), and main() prints one line. Returns the list the
    handler puts the signal into (a feature's execute that the signal interrupts ends in
    FreeCAD's error state, and the list tells main that it was the signal)."""
    seen = []

    def stop(signum, _frame):
        first = not seen
        seen.append(signal.Signals(signum))
        gmsh_process.end_children()
        if first:
            raise RunInterrupted(signal.Signals(signum).name)

    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, stop)
    return seen


def main(argv=None):
    parser = argparse.ArgumentParser(prog="airbagfold",
                                     description="Fold flat airbags into crash-solver meshes.")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a plan file: build, mesh, fold and export a bag")
    run.add_argument("plan", help="plan file (JSON), see README 'Plan format'")
    run.add_argument("--out", required=True, help="output folder (created if missing)")
    run.add_argument("--no-pictures", action="store_true",
                     help="do not draw the PNG picture of each step")
    run.add_argument("--gmsh", metavar="GMSH",
                     help="the Gmsh to mesh with: pypi (default), system (Debian's) or the "
                          "path of a Gmsh executable")
    run.add_argument("--strict", action="store_true",
                     help="exit with status 3 when the result exceeds a quality limit (the "
                          "results are written all the same)")
    table = sub.add_parser("paper-table",
                           help="print a run's areas (and inflated volumes, when measured) "
                                "beside the paper's case study")
    table.add_argument("report", help="report.json written by 'run'")
    args = parser.parse_args(argv)

    if args.command == "paper-table":
        try:
            with open(args.report, encoding="utf-8") as handle:
                print(comparison_table(json.load(handle)))
        except (OSError, ValueError, KeyError) as exc:
            print(f"airbagfold: error: cannot read {args.report!r}: {exc}", file=sys.stderr)
            return 1
        return 0

    interrupted = _stop_on_signals()
    if args.gmsh:
        os.environ["AIRBAGFOLD_GMSH"] = args.gmsh      # read by gmsh_mesher.gmsh_command
    started = time.time()
    try:
        ensure_freecad()
        from .plan_runner import run_plan  # it imports FreeCAD: only once that is found
        try:
            if args.gmsh:
                gmsh_process.gmsh_command(args.gmsh)   # an unknown choice fails now
            plan = load_plan(args.plan)
            report = run_plan(plan, args.out, pictures=not args.no_pictures,
                              progress=lambda m: print(f"airbagfold: {m}", file=sys.stderr))
        except (AirbagFoldError, OSError) as exc:
            if not interrupted:
                print(f"airbagfold: error: {exc}", file=sys.stderr)
                return 1
            raise RunInterrupted(interrupted[0].name) from None
    except RunInterrupted:
        print(f"airbagfold: interrupted by {interrupted[0].name}; the run's unfinished "
              f"results were removed", file=sys.stderr)
        return 128 + interrupted[0].value
    print(f"airbagfold: {report['plan']}: {report['nodes']} nodes, {report['elements']} "
          f"elements, area {report['area_mm2']['total'] / 1e6:.6f} m^2, "
          f"closed={report['closed']}, in {time.time() - started:.1f} s")
    if report["warnings"]:
        print(f"airbagfold: {len(report['warnings'])} quality limits exceeded (see the warnings "
              "above and report.json)" + ("; failing (--strict)" if args.strict else ""),
              file=sys.stderr)
        return 3 if args.strict else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
