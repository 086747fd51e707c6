"""The `zfold` command line.

Subcommands live in `zfold_mbs.app.commands`, one module each. Any input error
(model card, option value, unreadable card, unwritable output folder,
unreachable speed range) ends with one line on stderr and exit code 2. A
computation that fails on valid input (an Exudyn solve, ...) ends with one
line saying what failed and exit code 3; ``--debug`` (before or after the
subcommand) shows the traceback instead. Non-finite option values (``nan``,
``inf``) are rejected for every float option.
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
from pathlib import Path

from aero.errors import AeroInputError
from analyses.errors import AnalysisFailure, AnalysisInputError
from zfold_mbs.errors import InputError, SolverError

__all__ = ["USER_ERRORS", "build_parser", "main"]

USER_ERRORS = (InputError, AeroInputError, AnalysisInputError)
EXIT_INPUT, EXIT_INTERNAL = 2, 3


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
    from zfold_mbs import __version__

    parser = _Parser(prog="zfold", description="Aeroelasticity of folding wings (Exudyn + UVLM).")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal failure")
    parser.add_argument("--version", action="version", version=f"zfold-mbs {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=getattr(mod, "HELP", ""), description=getattr(mod, "HELP", ""))
        mod.add_arguments(p)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an internal failure")
        p.set_defaults(_run=mod.run, _parser=p)
    return parser


def _check_finite_options(args: argparse.Namespace) -> None:
    """Every float option value is finite (argparse's float() accepts 'nan' and 'inf')."""
    import math

    for action in args._parser._actions:
        value = getattr(args, action.dest, None)
        values = value if isinstance(value, list) else [value]
        for v in values:
            if isinstance(v, float) and not math.isfinite(v):
                name = action.option_strings[0] if action.option_strings else action.dest
                raise InputError(f"{name}: must be finite, got {v}")


def _compressibility_warning(args: argparse.Namespace) -> str | None:
    """The card's one-line warning for the fastest speed the command uses (``--speed``, else the
    card's ``flutter.speed_max``) above the incompressible range, or None. A card that does not
    load gets no warning here: the command reports it in its own one line."""
    card_arg = getattr(args, "card", None)
    if not isinstance(card_arg, str):
        return None
    from zfold_mbs.card import load_card

    try:
        card = load_card(card_arg)
    except (InputError, OSError):
        return None
    speed = getattr(args, "speed", None)
    if isinstance(speed, float):
        return card.air.compressibility_warning(speed, f"--speed {speed:g}")
    return card.air.compressibility_warning(card.flutter.speed_max,
                                            f"flutter.speed_max = {card.flutter.speed_max:g}")


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return EXIT_INPUT
    where = f"zfold {args.command}"
    try:
        _check_finite_options(args)
        if getattr(args, "out", None) is not None:  # before any work: --out must be a usable folder
            from zfold_mbs.io import check_output_dir

            # (a command whose --out is a FILE, e.g. `zfold export`, sets _out_is_file: its folder is checked)
            out = Path(args.out).parent if getattr(args, "_out_is_file", False) else args.out
            check_output_dir(out)
        warning = _compressibility_warning(args)
        if warning is not None:  # its own line, before the work (an error, if any, follows on one line)
            print(f"{where}: warning: {warning}", file=sys.stderr)
        return int(args._run(args) or 0)
    except USER_ERRORS as exc:
        print(f"{where}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except FileNotFoundError as exc:
        why = exc.strerror if exc.strerror and exc.strerror != "No such file or directory" else ""
        print(f"{where}: error: file not found: {exc.filename}" + (f" ({why})" if why else ""), file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print(f"{where}: interrupted (results written so far are complete files)", file=sys.stderr)
        return 130
    except OSError as exc:
        if args.debug:
            raise
        if exc.filename is not None:  # a path the user gave (card, --out) cannot be used
            print(f"{where}: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
            return EXIT_INPUT
        print(f"{where}: internal error: {type(exc).__name__}: {_one_line(exc)} (--debug shows the traceback)",
              file=sys.stderr)
        return EXIT_INTERNAL
    except (SolverError, AnalysisFailure) as exc:
        if args.debug:
            raise
        print(f"{where}: failed: {_one_line(exc)} (--debug shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL
    except Exception as exc:  # noqa: BLE001 - an internal failure: one line, exit 3
        if args.debug:
            raise
        print(f"{where}: internal error: {type(exc).__name__}: {_one_line(exc)} (--debug shows the traceback)",
              file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
