"""The JSON record of one closed-loop run: what ``parkmind simulate --out`` and the ``simulation``
key of a planning result hold (world frame)."""

from __future__ import annotations

from parkmind.control.disturbances import Disturbances
from parkmind.control.params import ControllerParams
from parkmind.control.result import SimulationResult
from parkmind.scene.scene import Scene


def simulation_record(scene: Scene, sim: SimulationResult, params: ControllerParams,
                      disturbances: Disturbances) -> dict:
    """``SimulationResult.to_dict`` in world coordinates plus the controller settings and the
    disturbances the run was made with."""
    d = sim.to_dict(scene.origin)
    d["controller"] = params.to_dict()
    d["disturbances"] = disturbances.to_dict()
    return d
