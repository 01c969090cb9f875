"""Console entry points that stop quietly on Ctrl-C, also while they are still importing.

A terminal's Ctrl-C reaches every process of bringup's graph at once, most of them still deep in
importing torch or numba, where Python prints a KeyboardInterrupt traceback per process.
`entry('pkg.module')` is a console script's callable whose SIGINT ends the process at once with
status 130, whatever it is doing: importing, constructing its node (where rclpy's own shutdown
would leave half-made publishers failing with tracebacks), or spinning. These nodes hold nothing
that a stop must save (the recorder, which must close its bag, keeps rclpy's shutdown); rclpy's
handler, installed by rclpy.init, hands the signal on to this one.
"""
import importlib
import os
import signal


def _exit_quietly(signum, _frame) -> None:
    os._exit(128 + signum)


def entry(module: str, function: str = 'main'):
    """A callable that runs `module`'s `function` with a quiet SIGINT."""
    def run():
        signal.signal(signal.SIGINT, _exit_quietly)
        return getattr(importlib.import_module(module), function)()
    run.__doc__ = f'{module}.{function}(), ended quietly by Ctrl-C'
    return run
