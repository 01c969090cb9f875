"""Where the view's records go: a Foxglove WebSocket server (the app connects to ws://host:port)
and/or an MCAP file, through the Foxglove SDK.

Two SDK contexts with the same channels: every record goes to both, a `refresh()` (the current
scene again, for a client that connected late) to the server's only, so the file holds each
message once."""
from __future__ import annotations

import foxglove
from foxglove.mcap import MCAPCompression, MCAPWriteOptions
from foxglove.channels import (CameraCalibrationChannel, FrameTransformChannel, JointStatesChannel,
                               LogChannel, RawImageChannel, SceneUpdateChannel)

from push_planner.view import model

CHANNELS = {
    model.SCENE: SceneUpdateChannel, model.MASK: RawImageChannel, model.COLOUR: RawImageChannel,
    model.CALIBRATION: CameraCalibrationChannel, model.TF: FrameTransformChannel,
    model.JOINTS: JointStatesChannel, model.LOG: LogChannel,
}
JSON_CHANNELS = {
    model.ERRORS: {'title': 'push_view.Errors', 'type': 'object', 'properties': {
        'goal_id': {'type': 'integer'}, 'stage': {'type': 'integer'}, 'step': {'type': 'integer'},
        'total_steps': {'type': 'integer'}, 'position_error_m': {'type': ['number', 'null']},
        'position_error_cm': {'type': ['number', 'null']},
        'orientation_error_deg': {'type': ['number', 'null']}}},
    model.PCOM_ERROR: {'title': 'push_view.PcomError', 'type': 'object', 'properties': {
        'stamp_ns': {'type': 'integer'}, 'pcom_error_m': {'type': 'number'},
        'pcom_error_mm': {'type': 'number'}}},
    model.PLANNER: {'title': 'push_view.Planner', 'type': 'object', 'properties': {
        'goal_id': {'type': 'integer'}, 'stage': {'type': 'string'}, 'outcome': {'type': 'string'},
        'cause': {'type': 'integer'}, 'reason': {'type': 'string'}, 'step': {'type': 'integer'},
        'total_steps': {'type': 'integer'}}},
}


# LZ4 on the writer's own thread: cheap, so that the view takes little CPU from the graph
WRITE_OPTIONS = MCAPWriteOptions(compression=MCAPCompression.Lz4, compression_threads=0)


def _channels(context) -> dict:
    out = {name: cls(name, context=context) for name, cls in CHANNELS.items()}
    out.update({name: foxglove.Channel(name, schema=schema, context=context)
                for name, schema in JSON_CHANNELS.items()})
    return out


class ViewSink:
    """`port` None: no server; `save` None: no file. The server binds `host` (localhost by default:
    nothing outside the machine sees the graph unless asked)."""

    def __init__(self, port: int | None = 8765, host: str = '127.0.0.1', save: str | None = None,
                 overwrite: bool = False):
        self.server = self._writer = None
        self._live = self._file = None
        self._contexts = (foxglove.Context(), foxglove.Context())    # kept: a dropped one closes its channels
        if port is not None:
            self._live = _channels(self._contexts[0])
            self.server = foxglove.start_server(name='push_planner view', host=host, port=port,
                                                context=self._contexts[0])
        if save is not None:
            self._file = _channels(self._contexts[1])
            self._writer = foxglove.open_mcap(save, allow_overwrite=overwrite, context=self._contexts[1],
                                              writer_options=WRITE_OPTIONS)
        self.written = 0

    @property
    def port(self) -> int | None:
        return self.server.port if self.server is not None else None

    def write(self, records) -> None:
        for r in records:
            for channels in (self._live, self._file):
                if channels is not None:
                    channels[r.channel].log(r.message, log_time=r.log_time_ns)
            self.written += 1

    def refresh(self, records) -> None:
        """Records for the server only (the state a late client lacks)."""
        if self._live is not None:
            for r in records:
                self._live[r.channel].log(r.message, log_time=r.log_time_ns)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self.server is not None:
            self.server.stop()
            self.server = None
