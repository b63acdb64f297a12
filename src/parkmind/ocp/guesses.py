"""The initial-guess families by name, chosen by the vehicle's kinematic model.

``KinematicModel.guess_families`` names the families a model supports; this module maps them to
the code (:mod:`parkmind.ocp.guess` for the car's Dubins and Hermite paths,
:mod:`parkmind.ocp.guess_inplace` for models that turn in place). A model whose families are
all unknown here cannot be solved by the segment OCP (:class:`UnsupportedPlatformError`).
"""

from __future__ import annotations

from parkmind.errors import UnsupportedPlatformError
from parkmind.kinematics import model_for
from parkmind.ocp.guess import KnotGuess, PathGuess, knot_guess, path_candidates
from parkmind.ocp.guess_inplace import inplace_candidates, inplace_knot_guess

FAMILIES = ("dubins", "hermite", "rotate-translate-rotate")
INPLACE_KINDS = ("rotate-translate-rotate", "hermite-inplace")


def check_supported(vehicle) -> None:
    model = model_for(vehicle)
    if not set(model.guess_families) & set(FAMILIES):
        raise UnsupportedPlatformError(
            f"the segment OCP has no initial guess for kinematics {model.name!r} (families "
            f"{list(model.guess_families)}; known: {', '.join(FAMILIES)}); add one in parkmind.ocp.guesses"
        )


def candidates(scene, start, anchor, direction: int, factors=(1.0, 1.3, 1.8)) -> list[PathGuess]:
    """Guess paths from ``start`` to ``anchor`` for the scene vehicle's model, best first."""
    model = model_for(scene.vehicle)
    check_supported(scene.vehicle)
    if "rotate-translate-rotate" in model.guess_families:
        return inplace_candidates(scene, start, anchor, direction)
    if "dubins" in model.guess_families:
        return path_candidates(scene, start, anchor, direction, factors, hermite="hermite" in model.guess_families)
    return path_candidates(scene, start, anchor, direction, (), hermite=True)


def knots(path: PathGuess, N: int, x_init, vehicle, v_nominal: float, accel: float) -> KnotGuess:
    """``path`` resampled at ``N + 1`` knots uniform in time, in the model's state layout."""
    if path.kind in INPLACE_KINDS:
        return inplace_knot_guess(path, N, x_init, vehicle, v_nominal, accel)
    return knot_guess(path, N, x_init, vehicle, v_nominal, accel)
