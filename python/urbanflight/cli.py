"""The ``urbanflight`` command line."""
from __future__ import annotations

import argparse
import sys


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    summary = run_demo(out_dir=args.out, duration_s=args.duration, seed=args.seed)
    for key, value in summary.items():
        print(f"{key:28s} {value}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="urbanflight", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="S1000 released at hover thrust into the urban wind with Dryden gusts")
    demo.add_argument("--out", default="out/demo", help="output folder (summary.json, drift.png)")
    demo.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    demo.add_argument("--seed", type=int, default=0)
    demo.set_defaults(func=_cmd_demo)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
