"""The `zfold` command line.

Subcommands live in `zfold_mbs.app.commands`, one module each. Any input error
(model card, option value, unreachable speed range) ends with one line on
stderr and exit code 2; nothing prints a bare traceback for bad input.
"""
from __future__ import annotations

import os

# The matrices here are small (tens to a few thousand states) and the studies parallelize over
# processes; multi-threaded BLAS on 2 cores only oversubscribes them (measured: the 78-point map
# 10x slower). Set before numpy is imported; an explicit OMP_NUM_THREADS etc. still wins.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import importlib
import pkgutil
import sys

from aero.errors import AeroInputError
from analyses.errors import AnalysisInputError
from zfold_mbs.errors import InputError

__all__ = ["USER_ERRORS", "build_parser", "main"]

USER_ERRORS = (InputError, AeroInputError, AnalysisInputError)


def _command_modules():
    import zfold_mbs.app.commands as pkg

    mods = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"zfold_mbs.app.commands.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return mods


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in one line with exit code 2."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(2, f"zfold: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="zfold", description="Aeroelasticity of folding wings (Exudyn + UVLM).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=getattr(mod, "HELP", ""), description=getattr(mod, "HELP", ""))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except USER_ERRORS as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"zfold {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"zfold {args.command}: error: file not found: {exc.filename}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
