"""Typical wing section with an actuated aileron (flutter damping augmentation; docs/models/flutter.md)."""

from models.flutter.flutter import Crossing, divergence_speed, flutter_speed
from models.flutter.section import (ACTUATORS, INPUTS, OUTPUTS, PARAMETERS, STATES, WING_STATES,
                                    Actuator, linear_matrices, locked_aileron_matrix, plant,
                                    structural_matrices, symbolic_model)

__all__ = ["ACTUATORS", "INPUTS", "OUTPUTS", "PARAMETERS", "STATES", "WING_STATES", "Actuator",
           "Crossing", "divergence_speed", "flutter_speed", "linear_matrices",
           "locked_aileron_matrix", "plant", "structural_matrices", "symbolic_model"]
