"""Reading a vehicle's parameters from YAML (configs/vehicles/), outside the
pure sim.physics.

* `load_vehicle(path)` - a VehicleParams from a YAML file; every problem is a
  `companion.core.errors.ConfigError` naming the file and the key.
* `default_vehicle()` - configs/vehicles/quad_x500.yaml (a Holybro X500-like
  2 kg quad, numbers from PX4's Gazebo x500 model; see the YAML).
"""

from __future__ import annotations

import logging
from pathlib import Path

from companion.configfiles.paths import REPO_CONFIGS
from companion.configfiles.reader import load_yaml
from sim.physics.vehicle import VehicleParams, vehicle_from_mapping

log = logging.getLogger(__name__)


def default_vehicle_path() -> Path:
    return REPO_CONFIGS / "vehicles" / "quad_x500.yaml"


def default_vehicle() -> VehicleParams:
    """The repository's X500-like quad."""
    return load_vehicle(default_vehicle_path())


def load_vehicle(path: str | Path) -> VehicleParams:
    """Read and validate a vehicle YAML file (see configs/vehicles/quad_x500.yaml)."""
    path = Path(path)
    params = vehicle_from_mapping(load_yaml(path), file=str(path))
    log.debug("loaded vehicle %s from %s", params.name, path)
    return params
