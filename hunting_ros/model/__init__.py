"""Wheelset physics (seed sections 2-3): no ROS, no I/O beyond reading a config file."""

from .integrate import SimulationResult, Stepper, simulate
from .layout import Out, P, State
from .params import Config, ParameterError, load_config

__all__ = ["Config", "Out", "P", "ParameterError", "SimulationResult", "State", "Stepper",
           "load_config", "simulate"]
