"""The ``main()`` shared by every node executable (``ros2 run closed_chain_sim <node>``), and the
process rules shared with the runner: signals stop a run between executor steps, and a node
process started by the runner dies with it."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from types import FrameType, TracebackType
from typing import Any

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.spec.nodes import NodeDecl, help_lines

from .env import ensure_local_dds

#: environment variable naming the runner's pid in the node processes it starts
PARENT_PID_ENV = 'CLOSED_CHAIN_SIM_PARENT_PID'
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
ACK_TIMEOUT = 2.0  # [s] a node that ends waits at most this long per publisher for its last samples' acknowledgements


class StopSignals:
    """SIGINT and SIGTERM, while inside this context, only record the signal (:attr:`signum`).

    Nothing is raised in whatever Python code happens to run when the signal arrives (an executor
    callback, ``destroy_node``, a bag close): the loop that spins checks :attr:`signum` between
    steps and shuts down in order; a second signal during that shutdown changes nothing.  Outside
    the main thread (where Python cannot install handlers) the context does nothing.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}
        self._outer: StopSignals | None = None

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                self._previous[sig] = signal.signal(sig, self._record)
            outer = getattr(self._previous[signal.SIGINT], '__self__', None)
            if isinstance(outer, StopSignals):  # nested: a signal is seen by both contexts
                self._outer = outer
                self.signum = outer.signum
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
        self._previous.clear()
        self._outer = None

    def _record(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum
        if self._outer is not None:
            self._outer._record(signum, frame)

    @property
    def requested(self) -> bool:
        """A stop signal has arrived."""
        return self.signum is not None


def die_with_parent() -> None:
    """In a node process started by the runner (:data:`PARENT_PID_ENV` set): arm the Linux
    parent-death signal (``prctl(PR_SET_PDEATHSIG, SIGKILL)``), so the process dies with the runner
    whatever kills the runner (SIGKILL included), and exit at once if the runner is already gone.

    Done in the child rather than in a ``preexec_fn`` (not safe once DDS threads run in the
    runner).  The signal follows the runner thread that started the process: the runner starts and
    waits for its children from one thread.  Elsewhere than Linux this does nothing.
    """
    parent = os.environ.get(PARENT_PID_ENV)
    if not parent or not sys.platform.startswith('linux'):
        return
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
        err = ctypes.get_errno()
        print(f'warning: prctl(PR_SET_PDEATHSIG) failed: {os.strerror(err)}', file=sys.stderr)
    if os.getppid() != int(parent):  # the runner died before the signal was armed
        os._exit(1)


def die_with(parent: int | str) -> None:
    """Make this process die with ``parent`` (a pool worker of a sweep or of the demo, a sweep's
    graph child): :data:`PARENT_PID_ENV` set to it, then :func:`die_with_parent`."""
    os.environ[PARENT_PID_ENV] = str(parent)
    die_with_parent()


def wants_help(args: list[str] | None) -> bool:
    """True if the command line (``args``, else ``sys.argv``) asks for ``-h``/``--help`` before
    any ``--ros-args``."""
    argv = sys.argv[1:] if args is None else list(args)
    own = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    return '-h' in own or '--help' in own


def run_node(node_class: type, args: list[str] | None = None, *, until_done: bool = False,
             linger: float = 0.0, failed: Callable[[Any], bool] | None = None) -> int:
    """Create ``node_class`` and spin it until SIGINT/SIGTERM (or, with ``until_done``, until its
    ``done`` attribute turns true, then ``linger`` more seconds, and until every publisher's last
    samples are acknowledged by the readers matched then, at most :data:`ACK_TIMEOUT` each);
    destroying the node releases what it holds (e.g. closes a bag). ``--help`` (before any
    ``--ros-args``) prints the node's parameters, each with its help, unit, bounds and default,
    from its declaration (``node_class.DECL``), and starts nothing.

    Returns:
        0 on a normal end, a stop signal or ``--help``; 2 when the node refuses its parameters
        (the message names the parameter); 1 when ``failed(node)`` says the node ended in
        failure.  A process started by the runner (:data:`PARENT_PID_ENV` set) exits with that
        code at once, skipping the interpreter's finalisation.
    """
    decl = getattr(node_class, 'DECL', None)
    if isinstance(decl, NodeDecl) and wants_help(args):
        print('\n'.join(help_lines(decl)))
        return 0
    import rclpy
    from rclpy.duration import Duration
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    ensure_local_dds()
    die_with_parent()
    with StopSignals() as stop:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        try:
            node = node_class()
        except (ClosedChainError, ValueError) as err:
            name = getattr(node_class, 'NODE_NAME', node_class.__name__)
            print(f'{name}: error: {err}', file=sys.stderr)
            rclpy.try_shutdown()
            return 2
        # rclpy's C++ executor, stepped from this thread (docs/decisions/runtime-executor.md)
        executor = EventsExecutor()
        executor.add_node(node)
        try:
            while rclpy.ok() and not stop.requested and not (until_done and node.done):
                executor.spin_once(timeout_sec=0.1)
            end = time.monotonic() + (linger if until_done and not stop.requested else 0.0)
            while rclpy.ok() and not stop.requested and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.05)
            if until_done and not stop.requested:
                # the last samples of reliable writers reach the readers matched now, not a
                # packet short when the process ends (DDS acknowledges them on its own threads)
                for pub in node.publishers:
                    pub.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT))
        except ExternalShutdownException:
            pass
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown()
        code = 1 if failed is not None and failed(node) else 0
    if os.environ.get(PARENT_PID_ENV):
        # A node process of the runner: its endpoints are destroyed and its context shut down, so
        # end without the interpreter's final collection of every module's objects (~0.3 s a node,
        # the runner waits for them all).
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code
