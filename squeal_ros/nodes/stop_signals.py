"""Ctrl-C and SIGTERM of a node process: a clean stop at any moment, never a traceback.

rclpy's own handler (installed by ``rclpy.init``) shuts the context down at once,
under callbacks that are still running ("Failed to publish: publisher's context is
invalid"), and the KeyboardInterrupt of Python's default handler can land inside
rclpy's C++ message conversion, which turns it into "RuntimeError: Unable to
convert call argument".  Both gave tracebacks at random (test/system/test_ctrl_c.py).

So the nodes init rclpy without its handlers and take the signals here: a signal
only sets :func:`stop_requested` and ends the spin loop (:func:`spin_until_stopped`).
One during start-up lets the node finish starting and then stop: a KeyboardInterrupt
thrown into the start-up lands wherever it is (in a numba or rclpy callback, a
lock) and prints a traceback, is lost or hangs the process.  Two signals at once (a
terminal and a launcher) are one stop; the third during start-up exits at once.
Signal handlers run in the main thread only.
"""
from __future__ import annotations

import contextlib
import os
import signal
import threading
from typing import TYPE_CHECKING
from collections.abc import Iterator

if TYPE_CHECKING:                 # rclpy loads in spin_until_stopped: the console scripts
    from rclpy.node import Node   # install the handlers before the node's modules load

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _Stop:
    spinning = False
    requested = False
    count = 0
    previous: dict = {}
    guards: list = []             # guard conditions of spin_until_stopped, set by a signal
    wakeup: tuple | None = None   # (previous wakeup fd, write end of our pipe)


#: signals during start-up after which the process exits at once (a long first compile)
FORCE_AFTER = 3


def _on_stop_signal(signum, frame) -> None:
    _Stop.requested = True
    _Stop.count += 1
    if _Stop.count >= FORCE_AFTER and not _Stop.spinning:
        # asked three times while still starting: quit now.  Never by raising: an
        # exception thrown into the start-up can land in a lock or a callback and hang it
        os.write(2, b'squeal: stopped during start-up (signal received 3 times)\n')
        os._exit(130)


def _wake_executors(read_fd: int) -> None:
    # Python runs a signal's handler only once the main thread is back in the
    # interpreter, not while it waits in rcl; but the interpreter's C-level handler
    # writes a byte to the wakeup fd at once, and this thread then triggers the spin
    # loops' guard conditions: the wait ends, their callback runs, and so does the handler.
    try:
        while os.read(read_fd, 64):
            for guard in list(_Stop.guards):
                guard.trigger()
    finally:
        os.close(read_fd)


def install_stop_signals() -> None:
    """Take SIGINT and SIGTERM (main thread only; the previous handlers are kept).

    Once installed (e.g. by the console script, before the node's modules load), a
    second call keeps what arrived so far.
    """
    if threading.current_thread() is not threading.main_thread() or _Stop.previous:
        return
    _Stop.requested = False
    _Stop.count = 0
    for sig in _SIGNALS:
        _Stop.previous.setdefault(sig, signal.getsignal(sig))
        signal.signal(sig, _on_stop_signal)
    if _Stop.wakeup is None:
        read_fd, write_fd = os.pipe()
        os.set_blocking(write_fd, False)
        previous = signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)
        _Stop.wakeup = (previous, write_fd)
        threading.Thread(target=_wake_executors, args=(read_fd,), name='squeal-signal-wake',
                         daemon=True).start()


def restore_stop_signals() -> None:
    """Put back the handlers and the wakeup fd :func:`install_stop_signals` replaced
    (after a stop was requested: ignore the signals instead)."""
    if threading.current_thread() is not threading.main_thread():
        return
    for sig, handler in list(_Stop.previous.items()):
        # after a stop the process is ending: a further Ctrl-C (a terminal and a
        # launcher both sending one) is ignored rather than a traceback at exit
        signal.signal(sig, signal.SIG_IGN if _Stop.requested else handler)
    _Stop.previous.clear()
    if _Stop.wakeup is not None:
        previous, write_fd = _Stop.wakeup
        signal.set_wakeup_fd(previous)
        os.close(write_fd)            # the wake thread reads EOF and ends
        _Stop.wakeup = None


def stop_requested() -> bool:
    """True once Ctrl-C or SIGTERM arrived since :func:`install_stop_signals`."""
    return _Stop.requested


@contextlib.contextmanager
def ctrl_c_ends_spin() -> Iterator[None]:
    """Inside (spin loops, teardown) any number of signals only set :func:`stop_requested`;
    outside, the third exits the process (see :data:`FORCE_AFTER`)."""
    previous, _Stop.spinning = _Stop.spinning, True
    try:
        yield
    finally:
        _Stop.spinning = previous


def spin_until_stopped(node: Node) -> None:
    """Spin ``node`` until Ctrl-C, SIGTERM or an external shutdown of its context.

    A signal triggers the loop's guard condition (see :func:`install_stop_signals`),
    so ``spin_once`` needs no timeout: polling every 0.1 s measured 0.8-0.9 % of a core more on the
    wheel.  Without :func:`install_stop_signals` a signal waits for the next callback.
    """
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    # a callback to run when a signal came (a bare executor wake-up is waited out)
    guard = node.create_guard_condition(lambda: None)
    _Stop.guards.append(guard)
    try:
        with ctrl_c_ends_spin():
            while not _Stop.requested and node.context.ok():
                executor.spin_once()
    except ExternalShutdownException:
        pass
    finally:
        _Stop.guards.remove(guard)
        node.destroy_guard_condition(guard)
        executor.remove_node(node)
        executor.shutdown(timeout_sec=0)
