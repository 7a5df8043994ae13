"""The vehicle: a `SuspensionTemplate` file (JSON or TOML) built from an ADAMS/Car-style
hardpoint table and a properties file, its geometry checks and its plan/side-view plot.

- `hardpoints`: hardpoint CSV (`name,x,y,z` [mm]) + properties TOML -> SuspensionTemplate;
- `checks`: geometry rules a vehicle must meet before any work (`check_vehicle`);
- `load_vehicle`: read a vehicle file and check it (one-line `VehicleError`s).

See docs/vehicle.md.
"""

from __future__ import annotations

from twistbeam.vehicle.checks import VehicleError, check_vehicle, load_vehicle

__all__ = ["VehicleError", "check_vehicle", "load_vehicle"]
