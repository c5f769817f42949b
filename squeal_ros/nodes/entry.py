"""The one entry-point pattern of every node (Jazzy shutdown, clean Ctrl-C, strict start).

Before rclpy sees the command line, :func:`check_node_args` answers ``--help``,
refuses arguments outside ``--ros-args`` (rcl would ignore them and the node
would run on its defaults) and checks ``-p`` rules and params files (rcl would
answer a broken one with a traceback).  After the node is built,
:func:`warn_unused_params_files` says when a params file set nothing for it.
Names that no squeal_ros node has are refused by the node itself when it
declares its parameters (:func:`squeal_ros.nodes.ros_params.refuse_unknown_overrides`).
"""
from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from squeal_ros.params import SPEC_BY_NAME, ParameterError
from squeal_ros.params.rosargs import (check_ros_args, outside_hint, split_ros_args,
                                       unused_file_warning)
from .dds_profile import use_loopback_profile
from .rclpy_compat import RCLError
from .ros_params import declared_names
from .stop_signals import (ctrl_c_ends_spin, install_stop_signals, restore_stop_signals,
                           spin_until_stopped)

#: the parameter groups each node declares (for --help)
NODE_GROUPS = {'wheel': ('model', 'wheel'), 'spectrum': ('spectrum',),
               'controller': ('controller',), 'demo': ('model', 'wheel'), 'record': (),
               'route': ('route',), 'view': ('view',)}


#: the nodes that read config/wheel.yaml's parameters (the others warn that it sets none)
WHEEL_FILE_NODES = ('wheel', 'spectrum', 'demo')


class StartError(Exception):
    """The command line cannot start the node: ``str`` is the one line to print."""


def _program(argv: Sequence[str], label: str) -> str:
    first = os.path.basename(argv[0]) if argv else label
    return first if first.startswith('squeal') else label


def help_text(label: str, summary: str, extra: Iterable[tuple[str, str, str]] = ()) -> str:
    """``--help`` of a node: usage, what it does, its parameters (from the schema)."""
    groups = NODE_GROUPS.get(label, ())
    example = 'config/wheel.yaml' if label in WHEEL_FILE_NODES else 'FILE.yaml'
    lines = [f'usage: squeal {label} [--help] [--ros-args [--params-file F]... '
             '[-p NAME:=VALUE]... [-r __ns:=/NS]]', '', summary.strip(), '',
             'ROS arguments come after --ros-args, e.g. '
             f'squeal {label} --ros-args --params-file {example} -p NAME:=VALUE',
             '(same as ros2 run squeal_ros ' + label + ' --ros-args ...).', '']
    rows = [(s.name, str(s.default), s.unit, s.range_text())
            for s in SPEC_BY_NAME.values() if s.group in groups]
    rows += [(name, default, '', text) for name, default, text in extra]
    if label == 'spectrum':
        lines.append('Also the modal parameters of the model (disc.*, modes.*, contact.*, '
                     'observers.*; squeal params --group model) and diagnostics_period.')
    if rows:
        lines.append('parameters (name, default, unit, allowed; squeal params --yaml gives a '
                     'params-file template):')
        lines += [f'  {n:<32} {d:<22} {u:<9} {a}' for n, d, u, a in rows]
    return '\n'.join(lines)


def check_node_args(argv: Sequence[str], label: str, summary: str = '',
                    extra_params: Iterable[tuple[str, str, str]] = (),
                    own_args: bool = False) -> tuple[list[str], list[str]]:
    """Check a node's argv (program name first); return (params files, other arguments).

    Prints help and raises SystemExit(0) for ``--help``/``-h`` outside
    ``--ros-args``.  ``own_args``: the caller parses the other arguments itself
    (the demo's argparse options); else any is refused.

    Raises
    ------
    StartError
        One line: an argument outside ``--ros-args``, a bad ``-p`` rule or params file.
    """
    ros, other = split_ros_args(list(argv)[1:])
    program = _program(argv, label)
    if not own_args and any(a in ('-h', '--help') for a in other):
        try:
            print(help_text(label, summary, extra_params), flush=True)
        except BrokenPipeError:       # squeal wheel --help | head
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        raise SystemExit(0)
    if other and not own_args:
        raise StartError(f'{label}: {outside_hint(program, other)}')
    if own_args:   # a ROS flag among the caller's options gets the same hint
        flags = [a for a in other if a in ('-p', '--param', '--params-file')]
        if flags:
            i = other.index(flags[0])
            raise StartError(f'{label}: {outside_hint(program, other[i:i + 2])}')
    try:
        files = check_ros_args(ros)
    except ParameterError as err:
        raise StartError(f'{label}: invalid parameter: {err}') from None
    return files, other


def init_rclpy(argv: Sequence[str], label: str) -> None:
    """``rclpy.init(args=argv)``; an rcl refusal becomes a one-line StartError.

    The Fast DDS loopback profile is set first
    (:func:`~squeal_ros.nodes.dds_profile.use_loopback_profile`, unless a profile is
    set).  rclpy's signal handlers are left out: Ctrl-C and SIGTERM are this process's own
    (:func:`~squeal_ros.nodes.stop_signals.install_stop_signals`, called first).
    """
    use_loopback_profile()       # before the first participant: user data over UDP loopback
    try:
        rclpy.init(args=list(argv), signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as err:
        text = str(err).replace('failed to initialize rcl: ', '')
        text = text.split(', at /')[0].split('. Error:')[0]
        raise StartError(f'{label}: cannot start: {text}') from None


def warn_unused_params_files(node: Node, files: Iterable[str]) -> None:
    """Log one warning per params file that sets no parameter of ``node``."""
    declared = declared_names(node)
    for path in files:
        text = unused_file_warning(path, node.get_fully_qualified_name(), declared)
        if text:
            node.get_logger().warning(text)


def spin_node(make_node: Callable[[], Node], label: str, args: list[str] | None,
              extra_params: Iterable[tuple[str, str, str]] = ()) -> int:
    """Init rclpy with ``args`` (a full argv), spin the node ``make_node()`` builds, shut down.

    Ctrl-C and an external shutdown end it with status 0; an invalid parameter or
    argument prints one line and gives status 2; ``--help`` prints the node's help.
    ``rclpy.init`` returns None in Jazzy, so there is no context manager: the node
    is destroyed and rclpy shut down with ``try_shutdown`` in ``finally``.
    """
    argv = list(sys.argv if args is None else args)
    module = sys.modules.get(getattr(make_node, '__module__', ''), None)
    summary = (getattr(module, '__doc__', '') or '').split('\n\n')[0].replace('``', '')
    try:
        files, _ = check_node_args(argv, label, summary, extra_params)
        install_stop_signals()
        init_rclpy(argv, label)
    except StartError as err:
        restore_stop_signals()
        print(err, file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        node = make_node()
        warn_unused_params_files(node, files)
        spin_until_stopped(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterError as err:
        print(f'{label}: invalid parameter: {err}', file=sys.stderr)
        code = 2
    finally:
        with ctrl_c_ends_spin():      # a second Ctrl-C must not cut the teardown short
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        restore_stop_signals()
    return code
