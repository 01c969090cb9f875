"""The view's WebSocket server speaks the Foxglove protocol: a client (a minimal one on a raw socket,
no library) sees the channels advertised, subscribes one and receives what the view logs on it."""
import base64
import json
import math
import os
import socket
import struct
import time

from push_msgs.msg import PlannerStatus

from push_planner.view import model
from push_planner.view.model import ViewModel
from push_planner.view.sink import ViewSink

SUBPROTOCOL = 'foxglove.sdk.v1'


class Client:
    """Just enough of RFC 6455 for one test: the handshake, masked text frames out, frames in."""

    def __init__(self, port: int):
        self.sock = socket.create_connection(('127.0.0.1', port), timeout=5.0)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f'GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n'
                           f'Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n'
                           f'Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n').encode())
        head = b''
        while b'\r\n\r\n' not in head:
            head += self.sock.recv(1)
        assert head.startswith(b'HTTP/1.1 101'), head

    def _exact(self, n: int) -> bytes:
        out = b''
        while len(out) < n:
            chunk = self.sock.recv(n - len(out))
            assert chunk, 'the server closed the connection'
            out += chunk
        return out

    def frame(self) -> tuple[int, bytes]:
        first, second = self._exact(2)
        size = second & 0x7F
        if size == 126:
            size = struct.unpack('>H', self._exact(2))[0]
        elif size == 127:
            size = struct.unpack('>Q', self._exact(8))[0]
        return first & 0x0F, self._exact(size)

    def send_json(self, message: dict) -> None:
        data, mask = json.dumps(message).encode(), os.urandom(4)
        size = len(data)
        head = bytes([0x81]) + (bytes([0x80 | size]) if size < 126 else bytes([0xFE]) + struct.pack('>H', size))
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))


def test_a_client_subscribes_a_channel_and_receives_the_planner_status():
    sink = ViewSink(port=0)
    client = None
    try:
        client = Client(sink.port)
        channels, deadline = {}, time.monotonic() + 10
        while model.PLANNER not in channels and time.monotonic() < deadline:
            opcode, data = client.frame()
            if opcode == 1:
                message = json.loads(data)
                if message.get('op') == 'advertise':
                    channels.update({c['topic']: c for c in message['channels']})
        assert {model.SCENE, model.MASK, model.LOG, model.ERRORS, model.PLANNER} <= set(channels)
        assert channels[model.SCENE]['schemaName'] == 'foxglove.SceneUpdate'
        client.send_json({'op': 'subscribe', 'subscriptions': [{'id': 9, 'channelId': channels[model.PLANNER]['id']}]})
        status = PlannerStatus(goal_id=4, stage=PlannerStatus.STAGE_ORIENT, step=3, reason='pushing')
        status.header.frame_id, status.position_error, status.orientation_error = 'table', 0.02, math.nan
        received, deadline = None, time.monotonic() + 10
        while received is None and time.monotonic() < deadline:
            sink.write(ViewModel().on('/push/status', status, time.time_ns()))   # until the subscription is in
            try:
                client.sock.settimeout(0.3)
                opcode, data = client.frame()
            except socket.timeout:
                continue
            if opcode == 2 and data[0] == 0x01:
                subscription, _log_time = struct.unpack('<IQ', data[1:13])
                assert subscription == 9
                received = json.loads(data[13:])
        assert received == {'goal_id': 4, 'stage': 'stage 2 (orient)', 'outcome': 'running', 'cause': 0,
                            'reason': 'pushing', 'step': 3, 'total_steps': 0}
    finally:
        if client is not None:
            client.sock.close()
        sink.close()
