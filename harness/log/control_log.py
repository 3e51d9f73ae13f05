"""The part of a trial's MCAP log both backends share: events and the framework's telemetry.

Nothing is written when ``recording.enabled`` is false; the log's footer is
written on exit however the trial ends (:class:`~harness.log.recorder.McapRecorder`).

The MPC's horizon (:data:`HORIZON`: references, ZMP bounds and predictions over
the whole preview, most of ``/control``'s bytes) is written in single precision:
seven significant digits, under a micrometre on a metre. Everything else is
written in double precision. The references and predicted outputs, (2, N_p, p) in
:class:`~walking.framework.Telemetry`, are written per plane and output,
(2, p, N_p): ``references[plane][output]`` is one output's reference over the
horizon (``output`` indexes the model's ``output_names``). One list of N_p numbers
per output encodes faster than N_p lists of p numbers (twice as fast for the
LIPM's one output).
"""

from pathlib import Path

import numpy as np

from harness.config.schema import Experiment
from harness.log.recorder import McapRecorder

#: The telemetry's horizon-long arrays, written as float32.
HORIZON = ("references", "zmp_lower", "zmp_upper", "predicted_outputs")


class ControlLog:
    """An MCAP log shared by both backends, or nothing when ``recording.enabled`` is
    false: events, and the framework's telemetry on /control with phase changes."""

    def __init__(self, exp: Experiment, path: Path):
        """Open the log (unless recording is disabled)."""
        self._recorder = (McapRecorder(path, exp.recording.flush_every_s)
                          if exp.recording.enabled else None)
        self._visual = self._recorder is not None and exp.recording.visual
        self._last_state = None

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        if self._recorder is not None:
            self._recorder.finish()

    def start_tape(self) -> None:
        """Keep every record from now on (:meth:`McapRecorder.start_tape`)."""
        if self._recorder is not None:
            self._recorder.start_tape()

    def tape(self) -> list[tuple]:
        """The records kept since :meth:`start_tape` (none when not recording), and
        keep no more."""
        if self._recorder is None:
            return []
        tape = self._recorder.tape()
        self._recorder.stop_tape()
        return tape

    def take_over(self, other: "ControlLog", tape: list[tuple],
                  attachments: dict[str, bytes]) -> None:
        """Write into ``other``'s file from now on, after ``tape``'s records (an
        earlier trial's, ``attachments`` replacing those named): this log's state
        (what it last wrote, the scene it draws) goes on in another trial's file."""
        self._recorder = other._recorder
        if self._recorder is not None:
            self._recorder.replay(tape, attachments)

    def event(self, time_s: float, text: str, level: str = "info") -> None:
        """An event on /events."""
        if self._recorder is not None:
            self._recorder.event(time_s, text, level)

    def control(self, tel) -> None:
        """The cycle's telemetry on /control, and an event when the phase changes."""
        rec = self._recorder
        if rec is None:
            return
        if tel.state != self._last_state:
            rec.event(tel.time, f"{tel.state.name} (step {tel.step})")
            self._last_state = tel.state
        message = dict(vars(tel))  # its fields, in their order
        for name in HORIZON:
            if name in message:
                value = message[name]
                if value.ndim == 3:  # (plane, step, output) -> (plane, output, step)
                    value = value.swapaxes(1, 2)
                message[name] = np.ascontiguousarray(value, dtype=np.float32)
        rec.log("/control", tel.time, message)
