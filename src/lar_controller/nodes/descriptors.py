"""ROS 2 parameter descriptors of the controller node, generated from the schemas.

Every gain of a controller's schema (:mod:`lar_controller.params`) becomes a ROS
parameter whose ``ParameterDescriptor`` carries the description with its unit, the
numeric range of its validator (``FloatingPointRange``) or its allowed values
(``additional_constraints``), so ``lar param describe controller`` and Foxglove's or
rqt's parameter panels show what a value means and which values the node accepts.
The node's own parameters (rate, geometry, noise streams…) get a fixed table here;
the ones fixed for a run say "read-only while running" in their constraints (not the
descriptor's ``read_only`` flag: before the start a by-hand user may still set them).
"""

from __future__ import annotations

import math

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor

from lar_controller.params import ParamSpec, bounds, choices

__all__ = ["NODE_PARAMS", "READ_ONLY", "node_descriptor", "schema_descriptor"]

#: The controller node's own parameters: name → (unit, description).
NODE_PARAMS: dict[str, tuple[str, str]] = {
    "controller": ("-", "active control law (registry name); settable: switches at the next tick"),
    "gains": ("-", "gain set (.npz path) of a model-based controller; settable with a switch"),
    "setpoint": ("m", "platform set point [x, y, z] in lar_world (ENU, origin at the centre)"),
    "rate_hz": ("Hz", "control rate (Table 6.2: 10 Hz field rig)"),
    "drive_rate_hz": ("Hz", "winch drive rate of the batches on /lar/winch/state"),
    "winch_positions": ("m", "ground winch positions, 3 numbers per tether (lar_world)"),
    "max_speed": ("m/s", "winch payout speed limit (Table 2.4)"),
    "max_accel": ("m/s^2", "winch payout acceleration limit"),
    "clock": ("-", "lockstep | realtime (see docs/graph.md)"),
    "noise_seed": ("-", "run seed of the encoder-noise stream"),
    "noise_stream": ("-", "index of the encoder-noise stream in the run's SeedSequence"),
    "payout_sigma_m": ("m", "encoder noise σ on the measured payouts"),
    "gps_lag_s": ("s", "age of the GPS fix used at a tick (the emulated GPS latency)"),
    "run_dir": ("-", "run folder; controller.npz is written there at the end"),
    "graph_roles": ("-", "roles present in the graph (readiness handshake)"),
    "autostart": ("-", "start without a launcher once every role is ready"),
    "graph_id": ("-", "id of the run's graph: handshakes of other graph ids are ignored"),
}

#: Fixed for a run: the node refuses to change them once it started.
READ_ONLY = ("rate_hz", "drive_rate_hz", "winch_positions", "max_speed", "max_accel",
             "clock", "noise_seed", "noise_stream", "payout_sigma_m", "gps_lag_s", "run_dir",
             "graph_roles", "autostart", "graph_id")


def schema_descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Descriptor of one schema row: description ``"... [unit]"``, range, choices."""
    d = ParameterDescriptor(name=spec.name, description=f"{spec.description} [{spec.unit}]")
    rng = bounds(spec.validator) if spec.type is float else None
    notes: list[str] = []
    if rng is not None:
        low, high, low_open = rng
        d.floating_point_range = [FloatingPointRange(from_value=low, to_value=high,
                                                     step=0.0)]
        if low_open:
            notes.append(f"> {low:g}")
        if math.isinf(high):
            notes.append("finite")
    allowed = choices(spec.validator)
    if allowed:
        notes.append("one of: " + ", ".join(allowed))
    if spec.type is object:
        notes.append("path of a .npz gain set ('' = none)")
    d.additional_constraints = "; ".join(notes)
    return d


def node_descriptor(name: str) -> ParameterDescriptor:
    """Descriptor of one of the node's own parameters (:data:`NODE_PARAMS`)."""
    unit, text = NODE_PARAMS.get(name, ("-", ""))
    return ParameterDescriptor(
        name=name, description=f"{text} [{unit}]",
        additional_constraints="read-only while running" if name in READ_ONLY else "")
