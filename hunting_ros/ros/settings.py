"""Settings of sim_node that are not model parameters (DESIGN.md section 4)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..model.params import ParameterError


def check_real_time_factor(value: object) -> float:
    """Return a valid ``real_time_factor`` (0 = as fast as possible) or raise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or not 0.0 <= value <= 1000.0:
        raise ParameterError(f"`real_time_factor` must be in [0, 1000], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class NodeSettings:
    """How sim_node runs the model (not what it simulates)."""

    publish_rate: float = 100.0  # output rate in sim time [Hz]
    real_time_factor: float = 1.0  # sim s per wall s; 0 = as fast as possible
    publish_clock: bool = False  # publish sim time on /clock
    derailment_limit: float = 0.03  # |y| beyond which the state is invalid [m]
    diagnostics_rate: float = 1.0  # /diagnostics rate [Hz]
    record: bool = False  # record every output and accepted command to an MCAP bag
    record_path: str = ""  # bag folder; "" = runs/sim_<UTC time> in the working directory
    record_split_size: float = 0.0  # start a new bag file after this many MB (0: never)
    record_split_duration: float = 0.0  # start a new bag file after this many sim s (0: never)

    def __post_init__(self) -> None:
        for name, lo, hi in (("publish_rate", 0.1, 10000.0), ("derailment_limit", 0.0, 1.0),
                             ("diagnostics_rate", 0.01, 100.0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or not lo < value <= hi:
                raise ParameterError(f"`{name}` must be in ({lo:g}, {hi:g}], got {value!r}")
        check_real_time_factor(self.real_time_factor)
        if not isinstance(self.record, bool):
            raise ParameterError(f"`record` must be true or false, got {self.record!r}")
        for name in ("record_split_size", "record_split_duration"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0:
                raise ParameterError(f"`{name}` must be a non-negative number, got {value!r}")
        if not isinstance(self.record_path, str):
            raise ParameterError(f"`record_path` must be a string, got {self.record_path!r}")
        if not isinstance(self.publish_clock, bool):
            raise ParameterError(f"`publish_clock` must be true or false, "
                                 f"got {self.publish_clock!r}")
