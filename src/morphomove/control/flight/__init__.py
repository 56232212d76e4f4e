"""Flight control of the hexacopter: rotor allocation, the path reference, the cascaded controller.

* :mod:`~morphomove.control.flight.allocation`: the mixer and prioritised thrust allocation;
* :mod:`~morphomove.control.flight.reference`: a stop-at-every-corner reference along a polyline;
* :mod:`~morphomove.control.flight.cascaded`: the geometric position/attitude controller,
  registered as flight controller ``cascaded``;
* :mod:`~morphomove.control.flight.dynamics`: the flight dynamics model (the limbs' centre of
  mass and inertia, rotor wrench, motor lag), one CasADi function for prediction and numbers;
* :mod:`~morphomove.control.flight.mpc`: the NMPC on that model (Gauss-Newton real-time
  iteration, HPIPM), registered as flight controller ``mpc``.
"""

from morphomove.control.base import FlightState
from morphomove.control.flight.allocation import Allocation, RotorLayout, allocate, mixer_matrix
from morphomove.control.flight.cascaded import (
    CascadedFlightController,
    FlightGains,
    FlightOutput,
    VehicleParams,
)
from morphomove.control.flight.dynamics import FlightModel
from morphomove.control.flight.mpc import FlightMPC, FlightMPCConfig
from morphomove.control.flight.reference import (
    PolylineReference,
    ReferenceLimits,
    RefPoint,
    polyline_reference,
)
from morphomove.vehicle import MassModel

__all__ = [
    "Allocation",
    "CascadedFlightController",
    "FlightGains",
    "FlightMPC",
    "FlightMPCConfig",
    "FlightModel",
    "FlightOutput",
    "FlightState",
    "MassModel",
    "PolylineReference",
    "RefPoint",
    "ReferenceLimits",
    "RotorLayout",
    "VehicleParams",
    "allocate",
    "mixer_matrix",
    "polyline_reference",
]
