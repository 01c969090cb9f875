"""Start ROS processes for integration tests with an isolated ROS_DOMAIN_ID, and clean them up."""
import os
import signal
import subprocess
import time


def ros_env(domain_id: int) -> dict:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env.pop('ROS_LOCALHOST_ONLY', None)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


class Processes:
    """Context manager owning subprocesses; every one is stopped (SIGINT, then SIGKILL) on exit."""

    def __init__(self, domain_id: int):
        self.domain_id = domain_id
        self._procs: list[subprocess.Popen] = []

    @property
    def env(self) -> dict:
        """The current environment with this test's ROS domain."""
        return ros_env(self.domain_id)

    def start(self, args, log=None, **kwargs) -> subprocess.Popen:
        """Start `args`; its output goes to a pipe read by output_of(), or to the file `log` (for
        chatty processes: a full pipe would block them)."""
        out = subprocess.PIPE if log is None else open(log, 'w')
        proc = subprocess.Popen(args, env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                text=True, start_new_session=True, **kwargs)
        if log is not None:
            out.close()
        self._procs.append(proc)
        return proc

    def run(self, args, timeout: float = 30.0, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run(args, env=self.env, capture_output=True, text=True, timeout=timeout,
                              **kwargs)

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        for proc in self._procs:
            stop(proc)


def stop(proc: subprocess.Popen, timeout: float = 5.0) -> int:
    """SIGINT the process group, wait, then SIGKILL; returns the exit code."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        deadline = time.monotonic() + timeout
        while proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
    return proc.returncode


def output_of(proc: subprocess.Popen) -> str:
    """Everything the (stopped) process printed."""
    return proc.stdout.read() if proc.stdout else ''
