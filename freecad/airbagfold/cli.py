"""Command line: ./airbagfold run PLAN.json --out DIR (from the repository root)."""
import argparse
import sys
import time


def main(argv=None):
    parser = argparse.ArgumentParser(prog="airbagfold",
                                     description="Fold flat airbags into crash-solver meshes.")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a plan file: build, mesh, fold and export a bag")
    run.add_argument("plan", help="plan file (JSON), see README 'Plan format'")
    run.add_argument("--out", required=True, help="output folder (created if missing)")
    args = parser.parse_args(argv)

    from .freecad_env import ensure_freecad
    ensure_freecad()
    from .core.errors import AirbagFoldError
    from .plan import load_plan
    from .plan_runner import run_plan

    started = time.time()
    try:
        plan = load_plan(args.plan)
        report = run_plan(plan, args.out, progress=lambda m: print(f"airbagfold: {m}", file=sys.stderr))
    except (AirbagFoldError, OSError) as exc:
        print(f"airbagfold: error: {exc}", file=sys.stderr)
        return 1
    print(f"airbagfold: {report['plan']}: {report['nodes']} nodes, {report['elements']} "
          f"elements, area {report['area_mm2']['total'] / 1e6:.6f} m^2, "
          f"closed={report['closed']}, in {time.time() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
