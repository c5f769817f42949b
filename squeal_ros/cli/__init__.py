"""``squeal``: the command-line face of squeal_ros, one module per command.

Offline commands use the core directly (no ROS): ``modes``, ``stability``,
``curving``, ``params``, ``simulate`` and ``analyze`` (streamed runs and their
verdicts), ``sweep`` (parameter studies on Dask, :mod:`squeal_ros.studies`),
``wheel-modes`` (a wheel's modes from its cross-section) and ``assess`` (will this
vehicle squeal in this curve).
``wheel``, ``spectrum``, ``controller``, ``demo``, ``record``, ``route`` and ``view``
start the ROS 2 nodes with the arguments that follow
(``squeal wheel --ros-args --params-file config/wheel.yaml``).

Parameters come from the same ROS 2 params files as the nodes: later
``--params-file`` files override earlier ones, ``-p NAME:=VALUE`` overrides
files.  Bad values exit with status 2 and one line naming the parameter and its
allowed range.

Each command is a module of this package with ``add_parser(subparsers)`` and
``run(args) -> int``, listed once in :data:`COMMANDS`.  Importing the package loads
nothing heavy and changes nothing in the process; :func:`entry` (the console script)
sets the BLAS threads before numpy loads.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from .arguments import join_negative_values, unknown_reason
from .nodes import NODE_COMMANDS, run_node

#: command -> module of this package (``add_parser``, ``run``); the node commands share one
COMMANDS = {
    'modes': 'modes', 'stability': 'stability', 'simulate': 'simulate',
    'curving': 'curving', 'sweep': 'sweep', 'params': 'params', 'analyze': 'analyze',
    'assess': 'assess', 'wheel-modes': 'wheel_modes',
    **{name: 'nodes' for name in NODE_COMMANDS},
}


def _module(name: str):
    return importlib.import_module(f'{__name__}.{COMMANDS[name]}')


def _parser(commands: dict | None = None) -> argparse.ArgumentParser:
    """The ``squeal`` parser; ``commands`` (if given) receives command -> its parser."""
    parser = argparse.ArgumentParser(
        prog='squeal', description='Curve squeal of a railway wheel (Heckl & Abrahams 2000): '
        'disc modes, stability, simulation, analysis, and the ROS 2 nodes.')
    sub = parser.add_subparsers(dest='command', required=True)
    for module in dict.fromkeys(COMMANDS.values()):
        importlib.import_module(f'{__name__}.{module}').add_parser(sub)
    if commands is not None:
        commands.update(sub.choices)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``squeal``; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in NODE_COMMANDS:
        return run_node(argv[0], argv[1:]) or 0
    from squeal_ros.params import ParameterError
    command = argv[0] if argv else 'squeal'
    try:
        parsers: dict[str, argparse.ArgumentParser] = {}
        args, extra = _parser(parsers).parse_known_args(join_negative_values(argv))
        command = args.command
        if extra:
            print(f'squeal: error: {unknown_reason(command, parsers, extra)}', file=sys.stderr)
            return 2
        code = _module(command).run(args)
        sys.stdout.flush()          # a closed pipe shows here, not at interpreter exit
        return code
    except BrokenPipeError:         # squeal params | head: the reader had enough
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except ParameterError as err:
        print(f'squeal: error: {err}', file=sys.stderr)
        return 2
    except (OSError, ValueError) as err:
        print(f'squeal: error: {err}', file=sys.stderr)
        return 2
    except MemoryError:
        print(f'squeal: error: {command}: out of memory; allowed: a shorter run or '
              'record (simulate and analyze of .h5 files stream in bounded memory)',
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'squeal: {command}: interrupted (Ctrl-C)', file=sys.stderr)
        return 130


def entry() -> int:
    """The ``squeal`` console script: one BLAS thread, then :func:`main`.

    Set before numpy loads OpenBLAS: the command's work is sequential, its BLAS calls
    small (the growth fit's SVD), and after each one OpenBLAS's idle threads spin on
    the other core: 0.7 s of CPU in a 30 s ``squeal simulate`` (1.9 s in all).
    """
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    return main()
