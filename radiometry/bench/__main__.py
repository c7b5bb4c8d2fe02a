"""``python -m radiometry.bench [--quick] [--out FILE]``: run the benchmarks, print the report
(or write it to FILE; the repository's record: ``--out docs/performance.md``)."""

from __future__ import annotations

import argparse
import sys

from radiometry.bench import main


def cli(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m radiometry.bench", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small problems, few repetitions")
    parser.add_argument("--out", default=None,
                        help="markdown file to write (default: print the report on stdout)")
    args = parser.parse_args(argv)
    report = main(quick=args.quick, out=args.out)
    if args.out is None:
        sys.stdout.write(report)
    else:
        print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(cli())
