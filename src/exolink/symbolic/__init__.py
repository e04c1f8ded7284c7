"""Symbolic equations of motion: Lagrange's equations, LaTeX, Markdown and NumPy code.

Lagrange's equations from the kinetic and potential energy of the kinematics of
``docs/conventions.md``, the article's eq. (5) blocks, LaTeX, Markdown and generated
NumPy code.

    >>> from exolink.symbolic import derive
    >>> eqs = derive(1, cache=False)
    >>> eqs.coordinates
    ('alpha_1', 'beta_1', 'xi_1')
"""

from .derive import derive
from .equations import ARTICLE_MATRICES, Equations
from .parameters import parameter_values

__all__ = ["ARTICLE_MATRICES", "Equations", "derive", "parameter_values"]
