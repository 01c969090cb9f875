"""CommandQueue without DDS: one result per command, the refusals, a reset before queued commands."""
import threading
import time

from push_msgs.msg import PushCommand, PushResult

from push_perception.command_queue import CommandQueue, result_for


class Clock:
    def __init__(self):
        self.ns = 10**12

    def now(self):
        return self

    @property
    def nanoseconds(self):
        return self.ns

    def to_msg(self):
        from builtin_interfaces.msg import Time
        return Time(sec=self.ns // 10**9, nanosec=self.ns % 10**9)


class Log:
    def __init__(self):
        self.lines = []

    def info(self, line):
        self.lines.append(line)


class FakeNode:
    def __init__(self):
        self.clock, self.log = Clock(), Log()

    def get_clock(self):
        return self.clock

    def get_logger(self):
        return self.log


def command(node, cid, age=0.0, frame='table'):
    msg = PushCommand(id=cid)
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(node.clock.ns - int(age * 1e9), 10**9)
    return msg


def test_refusals_failures_and_one_result_each():
    node, results, gate = FakeNode(), {}, threading.Event()

    def execute(msg):
        gate.wait(5.0)
        if msg.id == 4:
            raise RuntimeError('broken')
        return result_for(msg, PushResult.EXECUTED)
    q = CommandQueue(node, 1, 10.0, execute, lambda r: results.setdefault(r.id, []).append(r),
                     check=lambda m: 'too fast' if m.id == 3 else '')
    node.clock.ns += 60 * 10**9                   # the queue's start (a reset) lies a minute back
    worker = threading.Thread(target=q.run, daemon=True)
    worker.start()
    q.on_command(command(node, 1))                 # runs, held by the gate
    time.sleep(0.5)
    q.on_command(command(node, 2))                 # waits in the queue of 1
    q.on_command(command(node, 5))                 # the queue is full
    q.on_command(command(node, 3))                 # the driver's own check
    q.on_command(command(node, 6, age=20.0))       # stale
    q.on_command(command(node, 7, frame='map'))
    gate.set()
    deadline = time.monotonic() + 5.0
    while 2 not in results and time.monotonic() < deadline:     # the queue empty again
        time.sleep(0.05)
    q.on_command(command(node, 4))
    while len(results) < 7 and time.monotonic() < deadline:
        time.sleep(0.05)
    q.stop()
    worker.join(2.0)
    assert all(len(r) == 1 for r in results.values()) and len(results) == 7
    status = {cid: r[0].status for cid, r in results.items()}
    assert status == {1: PushResult.EXECUTED, 2: PushResult.EXECUTED, 3: PushResult.REJECTED,
                      4: PushResult.FAILED, 5: PushResult.REJECTED, 6: PushResult.REJECTED,
                      7: PushResult.REJECTED}
    assert 'command queue full (1 waiting)' in results[5][0].reason and results[3][0].reason == 'too fast'
    assert 'stale' in results[6][0].reason and 'RuntimeError: broken' in results[4][0].reason
    assert len(node.log.lines) == 7 and all(r[0].header.stamp.sec > 0 for r in results.values())


def test_a_reset_refuses_the_commands_waiting_behind_it():
    node, results, gate = FakeNode(), {}, threading.Event()

    def execute(msg):
        gate.wait(5.0)
        return result_for(msg, PushResult.EXECUTED)
    q = CommandQueue(node, 4, 10.0, execute, lambda r: results.setdefault(r.id, r))
    worker = threading.Thread(target=q.run, daemon=True)
    worker.start()
    q.on_command(command(node, 1))
    time.sleep(0.5)
    q.on_command(command(node, 2))
    node.clock.ns += 10**9
    done = threading.Event()

    def reset():
        with q.exclusive():                          # waits for push 1, goes before push 2
            q.mark_reset()
        done.set()
    threading.Thread(target=reset, daemon=True).start()
    time.sleep(0.3)
    gate.set()
    assert done.wait(5.0)
    deadline = time.monotonic() + 5.0
    while len(results) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    q.stop()
    assert results[1].status == PushResult.EXECUTED
    assert results[2].status == PushResult.REJECTED and results[2].world_reset
