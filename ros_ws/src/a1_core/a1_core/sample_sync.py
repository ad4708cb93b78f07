"""Which sensor samples reach the state filters, and when a control step is complete (no ROS imports).

The estimator node's inputs come as four topics (joint states, IMU, foot contacts, odometry; each message
stamped) or as batches of whole samples (a1_msgs/SensorSamples, from the simulator). A sample is complete when all four
inputs with one stamp are in; odometry, an external source, may instead be the latest one up to
`odom_hold_ns` old once the driver has moved on. Samples reach the filters on a grid at the filter rate anchored
at the episode's first sample, so a late or lost sample shifts neither the filter nor the phase clock; the
samples of a control period are filtered one by one, in stamp order, so batched and per-topic delivery give
the same numbers. A period's samples that came one by one go through the filters once the sample before its
control instant is in, so the instant, which the policy waits for, filters one sample; a batch that holds
the instant goes through in one call. A new episode (simulator reset) starts
the filters again from its first sample; a re-sent sample (the simulator did not hear the answer) asks for the
last answer again. message_filters' synchronisers are the model; this one also holds the sample grid.

The node hands in decoders, so only samples that can be used are decoded, and two callbacks: `on_step(stamp)`
after the estimator has taken a control instant (publish its states), `on_resend()` for a re-sent sample.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from a1_core.estimator import FeedbackEstimator
from a1_core.messages import MessageError, SensorParts, assemble_parts, raw_sensors_from_parts
from a1_core.sensors import RawSensors

INPUTS = ("joint_states", "imu", "foot_contacts", "odom")
Decoder = Callable[[str, Any], "tuple | None"]  # (input, payload) -> its fields, stamp first; None if unusable


class SampleSync:
    def __init__(
        self,
        estimator: FeedbackEstimator,
        tolerance_ns: int,
        odom_hold_ns: int,
        decode: Decoder,
        on_step: Callable[[int], None],
        on_resend: Callable[[], None],
        log_error: Callable[[str], None],
        log_warning: Callable[[str], None] | None = None,
    ) -> None:
        self.estimator = estimator
        config = estimator.config
        self.period_ns = int(round(1e9 / config.control_rate_hz))  # control steps
        self.filter_period_ns = int(round(1e9 / config.filter_rate_hz))  # filtered samples
        self.tolerance_ns = tolerance_ns  # how early a stamp may be and still count as the sample due
        self.odom_hold_ns = odom_hold_ns
        self._decode = decode
        self._on_step = on_step
        self._on_resend = on_resend
        self._log_error = log_error
        self._log_warning = log_warning or log_error
        self._period_taken = 0  # samples filtered for the control step under way (its instant included)
        self.samples_missed = 0  # samples the filters should have had and did not, over the run
        self._last_missed = (-1, 0)  # (stamp, samples missed) of the last control step closed short
        self._latest_odom: tuple[int, Any] | None = None
        self._waiting_for_odom: int | None = None
        self._pending: dict[int, dict[str, tuple]] = {}
        self._queue: list[RawSensors] = []  # this control period's samples so far, oldest first
        self.batched = False  # samples come in batches: the per-topic copies are ignored
        self._next_sample_ns: int | None = None  # next control instant
        self._next_filter_ns: int | None = None  # next sample the filters take
        self._last_taken_ns: int | None = None
        self._episode_start_ns: int | None = None
        self.last_sample_ns: int | None = None  # the last control instant taken
        self._last_raw: tuple[int, RawSensors] | None = None

    # ------------------------------------------------------------------ inputs
    def episode(self, start_ns: int) -> None:
        """A new episode (simulator reset): the next sample at or after its start initialises."""
        if self._episode_start_ns == start_ns:
            return
        self._episode_start_ns = start_ns
        self._pending = {k: v for k, v in self._pending.items() if k >= start_ns}
        last = self._last_raw
        if last is not None and last[0] >= start_ns:
            # its first sample arrived before this notice and was taken as a continuation: redo it (a step of the
            # cut episode it closed short was never one, so its missed samples are not counted)
            if self._last_missed[0] == last[0]:
                self.samples_missed -= self._last_missed[1]
            self._start(*last)
        else:
            self.last_sample_ns = None

    def samples(self, parts: Sequence[SensorParts], episode_start_ns: int | None = None) -> None:
        """A batch of whole samples (a control period's in lockstep, one in realtime): each goes through the same
        path as one assembled from topics. A batch that names a later episode start than the current one starts
        that episode first (its notice, on another topic, has not come yet); a late batch of an earlier episode
        never moves the start back, and its samples, older than the start, are dropped below."""
        self.batched = True
        if episode_start_ns is not None and (
            self._episode_start_ns is None or episode_start_ns > self._episode_start_ns
        ):
            self.episode(episode_start_ns)
        if parts and parts[-1].stamp_ns == self.last_sample_ns:  # the simulator re-sent: re-send the answer
            self._on_resend()
            return
        for part in parts:
            stamp = part.stamp_ns
            if self._episode_start_ns is not None and stamp < self._episode_start_ns:
                continue
            if self.last_sample_ns is not None and (not self._due(stamp) or stamp <= self._grid(self._last_taken_ns)):
                continue
            try:
                raw = raw_sensors_from_parts(part)
            except MessageError as err:
                self._log_error(f"dropped sample at {stamp} ns: {err}")
                break
            self._take(stamp, raw)
        self._filter_ahead()

    def message(self, key: str, stamp: int, payload: Any) -> None:
        """One input message (`key` in INPUTS) with its header stamp; `payload` is decoded only if usable."""
        if self.batched:
            return
        if key == "odom" and (self._latest_odom is None or stamp >= self._latest_odom[0]):
            self._latest_odom = (stamp, payload)
        elif key == "joint_states" and self._waiting_for_odom is not None and stamp > self._waiting_for_odom:
            self._sample_with_held_odom()
        if stamp == self.last_sample_ns or self._due(stamp):
            fields = self._decode(key, payload)
            if fields is not None:
                self._on_input(key, fields)
                self._filter_ahead()

    # ------------------------------------------------------------------ assembly
    def _due(self, stamp: int) -> bool:
        """Whether a sample with this stamp is the next one the filters take."""
        return self.last_sample_ns is None or stamp >= self._grid(self._next_filter_ns) - self.tolerance_ns

    def _on_input(self, key: str, fields: tuple) -> None:
        stamp = fields[0]
        if self._episode_start_ns is not None and stamp < self._episode_start_ns:
            return
        if self.last_sample_ns is not None and stamp == self.last_sample_ns:
            if key == "joint_states":  # the simulator re-sent a sample: re-send our answer to it
                self._on_resend()
            return
        self._pending.setdefault(stamp, {})[key] = fields
        self._try_sample(stamp)

    def _sample_with_held_odom(self) -> None:
        """The driver moved on without this sample's odometry: use the latest one if it is recent enough."""
        stamp, self._waiting_for_odom = self._waiting_for_odom, None
        if stamp is None:
            return
        sample = self._pending.get(stamp)
        held = self._latest_odom
        if sample is None or held is None or held[0] > stamp or stamp - held[0] > self.odom_hold_ns:
            return
        odom = self._decode("odom", held[1])
        if odom is not None:
            sample["odom"] = odom
            self._try_sample(stamp)

    def _try_sample(self, stamp: int) -> None:
        sample = self._pending.get(stamp)
        if sample is None or len(sample) < len(INPUTS):
            if sample is not None and len(sample) == len(INPUTS) - 1 and "odom" not in sample:
                self._waiting_for_odom = stamp
            return
        if self._waiting_for_odom == stamp:
            self._waiting_for_odom = None
        for old in [k for k in self._pending if k <= stamp]:
            del self._pending[old]
        first = self.last_sample_ns is None
        if not first and (
            stamp <= self._grid(self._last_taken_ns) or stamp < self._grid(self._next_filter_ns) - self.tolerance_ns
        ):
            return  # between the samples the filters take, or already taken
        try:
            raw = raw_sensors_from_parts(assemble_parts(*(sample[k] for k in INPUTS)))
        except MessageError as err:
            self._log_error(f"dropped sample at {stamp} ns: {err}")
            return
        self._take(stamp, raw)

    # ------------------------------------------------------------------ the grid
    @staticmethod
    def _grid(ns: int | None) -> int:
        """A sample-grid time: `_start` sets all of them with the episode's first sample, before any is read."""
        if ns is None:
            raise RuntimeError("the sample grid is read before the first sample set it")
        return ns

    @staticmethod
    def _next_on_grid(grid_ns: int, period_ns: int, stamp: int, tolerance_ns: int) -> int:
        """The first grid point after `stamp`."""
        grid_ns += period_ns
        while grid_ns <= stamp + tolerance_ns:
            grid_ns += period_ns
        return grid_ns

    def _start(self, stamp: int, raw: RawSensors) -> None:
        """The episode's first sample: the filters start from it, and it is control step 0."""
        self.estimator.reset(raw)
        self._queue = []
        self._period_taken = 0
        self._last_raw = (stamp, raw)
        self.last_sample_ns = self._last_taken_ns = stamp
        self._next_filter_ns = self._next_on_grid(stamp, self.filter_period_ns, stamp, self.tolerance_ns)
        self._next_sample_ns = self._next_on_grid(stamp, self.period_ns, stamp, self.tolerance_ns)
        self._on_step(stamp)

    def _filter_ahead(self) -> None:
        """After an input: if the next sample due is the control instant, the period's samples so far go
        through the filters now (realtime), not while the policy waits for the instant's states."""
        if (
            self._queue
            and self._next_filter_ns is not None
            and self._next_filter_ns >= self._grid(self._next_sample_ns) - self.tolerance_ns
        ):
            self.estimator.prefilter(self._queue)
            self._queue = []

    def _count_missed(self, stamp: int) -> None:
        """A step filtered from fewer samples than its period holds (lost samples, or a source slower than the
        filter rate) gives states the policy never saw in training: counted, and reported each time."""
        taken, self._period_taken = self._period_taken, 0
        expected = self.estimator.config.samples_per_control
        if taken >= expected:
            return
        self.samples_missed += expected - taken
        self._last_missed = (stamp, expected - taken)
        rate = self.estimator.config.filter_rate_hz
        self._log_warning(
            f"the control step at {stamp / 1e9:.3f} s filtered {taken} of {expected} samples "
            f"({self.samples_missed} missed so far): samples are lost, or the sensors run slower than the policy's "
            f"{rate:g} Hz filter rate (a simulator's publish_rate_hz must be {rate:g})"
        )

    def _take(self, stamp: int, raw: RawSensors) -> None:
        """One complete sample, in stamp order, due for the filters; at a control instant, the step's states."""
        if self.last_sample_ns is None:
            self._start(stamp, raw)
            return
        self._queue.append(raw)
        self._period_taken += 1
        self._last_raw = (stamp, raw)
        self._last_taken_ns = stamp
        self._next_filter_ns = self._next_on_grid(
            self._grid(self._next_filter_ns), self.filter_period_ns, stamp, self.tolerance_ns
        )
        if stamp < self._grid(self._next_sample_ns) - self.tolerance_ns:
            return
        self.estimator.update(self._queue)
        self._queue = []
        self._count_missed(stamp)
        self.last_sample_ns = stamp
        self._next_sample_ns = self._next_on_grid(
            self._grid(self._next_sample_ns), self.period_ns, stamp, self.tolerance_ns
        )
        self._on_step(stamp)
