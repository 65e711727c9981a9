"""
sim_node on the bogie and the car (issues 34, 35; DESIGN.md section 4): what a vehicle adds
to a published instant beyond its leading wheelset (which the wheelset's topics carry).

- each further wheelset (the bogie's trailing one; on the car also the trailing bogie's
  two): its snapshot (``outputs.snapshot`` at its ``WheelsetSlots``) and running safety
  (its own ``safety.SafetyMonitor``) on its rows (``trailing/``, ``rear_bogie/``,
  ``rear_bogie/trailing/``);
- each frame: ``frame/state``, its two IMUs (``frame/imu_leading``, ``frame/imu_trailing``,
  the plant's ``frame_samples``, each stamped with its measured instant) and EN 14363's
  frame criterion (``safety.FrameMonitor``) fed with exactly the samples published, on
  ``running_safety/frame_acceleration_rms``, ``/diagnostics`` and the alarm (the car's
  trailing bogie: the same under ``rear_bogie/``);
- the car body's ``car_body/state``;
- flange contact of any wheel (which one: ``/diagnostics``).

The node builds one :class:`BogieLink` when ``model`` is ``bogie`` or ``car``, a
:class:`Wheelset` (which adds nothing) otherwise (:func:`vehicle_link`); everything here
runs on the node's executor thread.
"""

from __future__ import annotations

from ..model.safety import FrameMonitor, SafetyMonitor
from ..model.vehicles.outputs import (
    body_snapshot,
    evaluation_lists,
    frame_snapshot,
    rear_bogie_slots,
    snapshot,
    trailing_slots,
)
from ..recording.topics import BY_NAME, REAR_PREFIX
from . import messages

FRAME_IMU_TOPICS = ("frame/imu_leading", "frame/imu_trailing")


class Wheelset:
    """A wheelset model's link: nothing beyond the wheelset's topics."""

    exceeded: tuple[str, ...] = ()

    def instant(self, time: float):
        return None

    def publish_imu(self) -> None:
        pass

    def operating_point(self, speed: float, axle_load: float, load_changed: bool) -> None:
        pass

    def reset(self) -> None:
        pass

    def flange(self, leading) -> tuple[bool, str]:
        """(the wheelset's flange contact, its side)."""
        return leading.health.flange_contact, leading.health.flange_side

    def hold_reason(self) -> str:
        return ""

    def pairs(self) -> dict[str, str]:
        return {}


def vehicle_link(node, plant, sample_dt: float):
    """The link of the node's model: :class:`BogieLink` on the bogie and the car, else a
    :class:`Wheelset`.
    """
    model = node.config.options.model
    if model in ("bogie", "car"):
        return BogieLink(node, plant, sample_dt, car=model == "car")
    return Wheelset()


class _Axle:
    """A wheelset beyond the leading one: its snapshot and running safety now."""

    def __init__(self, name: str, key: str, monitor: SafetyMonitor, slots) -> None:
        self.name, self.key = name, key  # "trailing" (the messages), "trailing_" (keys)
        self.safety, self.slots = monitor, slots
        self.snap = None
        self.sample = None

    def update(self, time: float, s, lists) -> None:
        self.snap = snapshot(time, s.p, s.state, s.work[0], s.out, self.slots, lists)
        self.sample = self.safety.update(self.snap)


class _Frame:
    """A bogie frame: its criterion, IMU topics and where its IMUs' columns are."""

    def __init__(self, key: str, monitor: FrameMonitor, bogie: int, topics: tuple[str, ...],
                 first: int) -> None:
        self.key, self.monitor, self.bogie, self.topics = key, monitor, bogie, topics
        self.columns = slice(first, first + len(topics))  # of the plant's frame samples
        self.snap = None
        self.sample = monitor.sample()


class BogieLink:
    """The bogie's trailing wheelset, frame, frame IMUs and frame criterion in the node; on
    the car the same of both bogies (the trailing bogie's leading wheelset too) and the car
    body.
    """

    def __init__(self, node, plant, sample_dt: float, car: bool = False) -> None:
        self.node, self.plant, self.car = node, plant, car
        stepper = plant.stepper
        config, p = node.config, stepper.p

        def safety():
            return SafetyMonitor(config, sample_dt, stepper.speed, stepper.axle_load)

        def frame():
            return FrameMonitor(config, stepper.speed, stepper.axle_load)

        self.axles = [_Axle("trailing", "trailing_", safety(), trailing_slots(p))]
        self.frames = [_Frame("", frame(), 0, FRAME_IMU_TOPICS, 0)]
        if car:
            lead, trail = rear_bogie_slots(p)
            self.axles += [_Axle("rear bogie leading", "rear_leading_", safety(), lead),
                           _Axle("rear bogie trailing", "rear_trailing_", safety(), trail)]
            self.frames.append(_Frame("rear_", frame(), 1,
                                      tuple(REAR_PREFIX + t for t in FRAME_IMU_TOPICS), 2))
        spec = plant.imu.spec
        self._variances = ((spec.accel.noise_density ** 2) * spec.rate,
                           (spec.gyro.noise_density ** 2) * spec.rate)
        self._imu = {t: messages.Built(BY_NAME[t]) for f in self.frames for t in f.topics}
        self.body = None  # the car body's snapshot of the last instant

    def instant(self, time: float):
        """The vehicle's part of the instant now (the stepper's last evaluation): a
        ``messages.BogieInstant``, on the car a ``messages.CarInstant``.
        """
        s = self.plant.stepper
        lists = evaluation_lists(s.state, s.work[0], s.out)  # once for every body
        for axle in self.axles:
            axle.update(time, s, lists)
        for f in self.frames:
            f.snap = frame_snapshot(s.p, lists[2], f.bogie)
            f.sample = f.monitor.sample()
        t, fr = self.axles[0], self.frames[0]
        front = (t.snap, t.sample, fr.snap, fr.sample)
        if not self.car:
            return messages.BogieInstant(front)
        lead, trail = self.axles[1:]
        rear = self.frames[1]
        self.body = body_snapshot(s.p, lists[2])
        return messages.CarInstant(front + (lead.snap, lead.sample, trail.snap, trail.sample,
                                            rear.snap, rear.sample, self.body))

    def publish_imu(self) -> None:
        """The frame IMUs' new outputs: through the frame criteria, then on their topics."""
        outputs = self.plant.take_frame_samples()
        if not outputs:
            return
        node = self.node
        accel, gyro = self._variances
        pacer = node.pacer
        for f in self.frames:
            mine = [o[f.columns] for o in outputs]
            f.monitor.take(mine)
            for which, topic in enumerate(f.topics):
                pub = node.pubs[topic]
                if not node.fanout.wanted(pub):
                    continue
                built = self._imu[topic]
                for pair in mine:
                    sample = pair[which]
                    step = int(round(sample.time / node.dt))
                    ns = pacer.origin_ns + step * pacer.dt_ns + pacer.stamp_offset_ns
                    node.fanout.send(pub, built.encode(messages.Instant(
                        None, None, imu=messages.ImuReading(sample, accel, gyro)), ns))

    def operating_point(self, speed: float, axle_load: float, load_changed: bool) -> None:
        """Follow a new speed or load (as the leading wheelset's monitor does)."""
        for axle in self.axles:
            axle.safety.operating_point(speed, axle_load, load_changed)
        for f in self.frames:
            f.monitor.operating_point(speed, axle_load)

    def reset(self) -> None:
        """Forget the histories (the run was reset)."""
        for axle in self.axles:
            axle.safety.reset()
        for f in self.frames:
            f.monitor.reset()

    @property
    def exceeded(self) -> tuple[str, ...]:
        """The further wheelsets' and the frames' limits exceeded now."""
        names: tuple[str, ...] = ()
        for axle in self.axles:
            if axle.sample is not None:
                names += tuple(axle.key + n for n in axle.sample.exceeded)
        for f in self.frames:
            names += tuple(f.key + n for n in f.sample.exceeded)
        return names

    def flange(self, leading) -> tuple[bool, str]:
        """(any wheel in flange contact, which: "leading left", "trailing right", ...)."""
        touching = [f"{name} {snap.health.flange_side}" for name, snap in
                    [("leading", leading)] + [(a.name, a.snap) for a in self.axles]
                    if snap is not None and snap.health.flange_contact]
        return bool(touching), ", ".join(touching) or "none"

    def hold_reason(self) -> str:
        """Why the run must be held for a further wheelset ('' to go on)."""
        for axle in self.axles:
            if axle.sample is None:
                continue
            reason = axle.safety.hold_reason(axle.sample)
            if reason:
                return f"{axle.name} wheelset: {reason}"
        return ""

    def pairs(self) -> dict[str, str]:
        """/diagnostics key-values."""
        out = {}
        for f in self.frames:
            fs, k = f.sample, f.key
            out.update({f"{k}frame_rms_limit_mps2": f"{fs.rms_limit:.4g}",
                        f"{k}frame_rms_leading_mps2": f"{fs.rms[0]:.4g}",
                        f"{k}frame_rms_trailing_mps2": f"{fs.rms[1]:.4g}",
                        f"{k}frame_peak_limit_mps2": f"{fs.peak_limit:.4g}",
                        f"{k}frame_peaks_leading": str(fs.peaks[0]),
                        f"{k}frame_peaks_trailing": str(fs.peaks[1]),
                        f"{k}frame_instability_frequency_hz":
                            f"{f.monitor.criterion.frequency:.3f}"})
        for axle in self.axles:
            if axle.snap is None:
                continue
            t, s, k = axle.snap, axle.sample, axle.key
            out.update({f"{k}lateral_displacement_m": f"{t.lateral_displacement:.6g}",
                        f"{k}flange_side": t.health.flange_side,
                        f"{k}y_over_q_left": f"{s.y_over_q[0]:.4g}",
                        f"{k}y_over_q_right": f"{s.y_over_q[1]:.4g}",
                        f"{k}instability_rms_n": f"{s.instability_rms:.6g}"})
        if self.body is not None:
            body = self.body
            out.update({"car_body_lateral_displacement_m": f"{body.position[0]:.6g}",
                        "car_body_yaw_rad": f"{body.position[1]:.6g}",
                        "car_body_roll_rad": f"{body.position[2]:.6g}"})
        return out
