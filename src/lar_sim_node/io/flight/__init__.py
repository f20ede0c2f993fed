"""Flight data: the CSV schema and record (:mod:`~lar_sim_node.io.flight.schema`), CSV files
(:mod:`~lar_sim_node.io.flight.csv_file`), bag import/export
(:mod:`~lar_sim_node.io.flight.bag_io`) and records made from simulated runs
(:mod:`~lar_sim_node.io.flight.synthetic`)."""

from lar_sim_node.io.flight.bag_io import (
    FLIGHT_TOPICS,
    bag_to_flight,
    export_bag_csv,
    flight_to_bag,
    import_flight_csv,
)
from lar_sim_node.io.flight.csv_file import read_flight_csv, write_flight_csv
from lar_sim_node.io.flight.schema import FlightDataError, FlightRecord, leash_force
from lar_sim_node.io.flight.synthetic import flight_from_histories

__all__ = [
    "FLIGHT_TOPICS",
    "FlightDataError",
    "FlightRecord",
    "bag_to_flight",
    "export_bag_csv",
    "flight_from_histories",
    "flight_to_bag",
    "import_flight_csv",
    "leash_force",
    "read_flight_csv",
    "write_flight_csv",
]
