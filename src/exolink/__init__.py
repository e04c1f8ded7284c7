"""exolink: dynamics of exoskeletons whose links change length.

Conventions (frames, angles, names, units) are those of ``MODEL.md``: angles in
radians between the links, lengths in metres, SI throughout.
"""

from ._version import __version__ as __version__
from .drives import TrackingController
from .dynamics import (
    base_reaction,
    bias_forces,
    gravity_forces,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    potential_energy,
)
from .forward import SingularConfigurationError, forward_dynamics
from .kinematics import frame_poses, points
from .loads import BaseMotion, Load
from .model import Attachment, Chain, Hinge, Link, ModelError, Section
from .simulation import Simulation, simulate

__all__ = [
    "Attachment",
    "BaseMotion",
    "Chain",
    "Hinge",
    "Link",
    "Load",
    "ModelError",
    "Section",
    "Simulation",
    "SingularConfigurationError",
    "TrackingController",
    "base_reaction",
    "bias_forces",
    "forward_dynamics",
    "frame_poses",
    "gravity_forces",
    "inverse_dynamics",
    "kinetic_energy",
    "mass_matrix",
    "points",
    "potential_energy",
    "simulate",
]
