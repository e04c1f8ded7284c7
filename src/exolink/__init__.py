"""exolink: dynamics of exoskeletons whose links change length.

Conventions (frames, angles, names, units) are those of ``MODEL.md``: angles in
radians between the links, lengths in metres, SI throughout.
"""

from ._version import __version__ as __version__
from .dynamics import (
    bias_forces,
    gravity_forces,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    potential_energy,
)
from .errors import (
    ArgumentError,
    ExolinkError,
    ExpressionError,
    FileWriteError,
    ModelError,
    MotionError,
    SingularConfigurationError,
    TableError,
)
from .forward import forward_dynamics
from .inputs import TrackingController
from .kinematics import frame_poses, points
from .model import Attachment, Chain, Hinge, Link, Part, Section
from .simulation import Simulation, Status, simulate

__all__ = [
    "ArgumentError",
    "Attachment",
    "Chain",
    "ExolinkError",
    "ExpressionError",
    "FileWriteError",
    "Hinge",
    "Link",
    "ModelError",
    "MotionError",
    "Part",
    "Section",
    "Simulation",
    "SingularConfigurationError",
    "Status",
    "TableError",
    "TrackingController",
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
