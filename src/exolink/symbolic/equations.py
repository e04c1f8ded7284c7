"""`Equations`: the derived equations of motion of a chain, complete on construction."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import sympy as sp

from ..names import kind_of

if TYPE_CHECKING:
    from ..model import Chain
    from .codegen import NumericEquations

__all__ = ["ARTICLE_MATRICES", "Equations"]

#: The article's eq. (5): the name of each block and the coordinate kinds it couples.
#: One kind: a block of ``M`` (accelerations); two kinds: a block of Christoffel
#: symbols (velocity products; a cross block appears twice in the sum, the article's
#: factor 2). ``"S"`` (xi-xi) is not in the article's (5), rightly: it vanishes
#: identically, since the lengths ``xi`` do not change any direction, so that
#: ``d^2 r / dxi_i dxi_j = 0`` for every point (kept here as a check).
ARTICLE_MATRICES: dict[str, tuple[str, ...]] = {
    "A": ("alpha",), "B": ("beta",), "C": ("gamma",), "D": ("xi",),
    "E": ("alpha", "alpha"), "F": ("beta", "beta"), "G": ("gamma", "gamma"),
    "H": ("alpha", "xi"), "K": ("beta", "xi"), "L": ("gamma", "xi"),
    "N": ("alpha", "beta"), "P": ("alpha", "gamma"), "Q": ("beta", "gamma"),
    "S": ("xi", "xi"),
}

KINDS = ("alpha", "beta", "gamma", "xi")


@dataclass(frozen=True, eq=False)
class Equations:
    """Lagrange's equations ``M(q) qdd + sum_ij Gamma_kij qd_i qd_j + g R(q) = Q``.

    Parameters
    ----------
    n_links : int
    coordinates : tuple of str
        Names of the generalized coordinates (``docs/conventions.md``), the order of every axis.
    q, qd, qdd : tuple of sympy.Symbol
        Coordinates [rad, m], velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2].
    Q : tuple of sympy.Symbol
        Generalized forces ``M_alpha_1, ..., F_n`` [N*m, N].
    parameters : tuple of sympy.Symbol
        The symbolic parameters (empty when derived from a `Chain`, whose numbers are
        substituted): ``l_ij`` [m], ``m_ij`` [kg], ``I_ij``, ``J_ij`` [kg*m^2], ``c_ij``
        [m], ``g`` [m/s^2].
    g : sympy.Expr
        Gravitational acceleration (a symbol or a number) [m/s^2].
    T, Pi : sympy.Expr
        Kinetic and potential energy [J].
    M : sympy.ImmutableMatrix, shape (dof, dof)
        Mass matrix ``d^2 T / d qd^2``.
    Gamma : sympy.ImmutableDenseNDimArray, shape (dof, dof, dof)
        Christoffel symbols of the first kind, ``Gamma[k, i, j]`` (symmetric in i, j).
    R : sympy.ImmutableMatrix, shape (dof, 1)
        Gravity vector, ``dPi/dq / g``.
    simplified : bool
        Whether the entries were simplified for reading.
    seconds : float
        Time the derivation took [s].
    from_cache : bool
        True when loaded from the disk cache.
    """

    n_links: int
    coordinates: tuple[str, ...]
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    Q: tuple[sp.Symbol, ...]
    parameters: tuple[sp.Symbol, ...]
    g: sp.Expr
    T: sp.Expr
    Pi: sp.Expr
    M: sp.ImmutableMatrix
    Gamma: sp.ImmutableDenseNDimArray
    R: sp.ImmutableMatrix
    simplified: bool
    seconds: float
    from_cache: bool = field(default=False)

    @property
    def dof(self) -> int:
        """The number of free coordinates (a count)."""
        return len(self.coordinates)

    def __repr__(self) -> str:
        source = "symbolic parameters" if self.parameters else "a chain's numbers"
        state = "simplified" if self.simplified else "not simplified"
        return (f"Equations(n_links={self.n_links}, coordinates={self.coordinates!r}, "
                f"{source}, {state}{', from cache' if self.from_cache else ''})")

    @cached_property
    def bias(self) -> sp.ImmutableMatrix:
        """``h = sum_ij Gamma_kij qd_i qd_j + g R_k``, shape (dof, 1) [N*m, N]."""
        return sp.ImmutableMatrix([self.velocity_terms(k) + self.g * self.R[k]
                                   for k in range(self.dof)])

    def velocity_terms(self, k: int) -> sp.Expr:
        """``sum_ij Gamma_kij qd_i qd_j`` of equation ``k`` (each pair once, doubled).

        Parameters
        ----------
        k : int
            The equation's index, 0 to ``dof - 1`` (that of coordinate ``coordinates[k]``).
        """
        qd, n = self.qd, self.dof
        terms = []
        for i in range(n):
            for j in range(i, n):
                c = self.Gamma[k, i, j]
                if c != 0:
                    terms.append((c if i == j else 2 * c) * qd[i] * qd[j])
        return sp.Add(*terms)

    @cached_property
    def lhs(self) -> sp.ImmutableMatrix:
        """The left-hand sides ``M qdd + sum Gamma qd qd + g R``, shape (dof, 1)."""
        acc = self.M * sp.Matrix(self.qdd)
        return sp.ImmutableMatrix([acc[k] + self.bias[k] for k in range(self.dof)])

    @cached_property
    def lagrange_lhs(self) -> sp.ImmutableMatrix:
        """The same left-hand sides straight from the energies, shape (dof, 1).

        ``d/dt dT/dqd_k - dT/dq_k + dPi/dq_k``.

        The gradients of ``T`` and ``Pi`` are taken by reverse accumulation and the
        time derivative forward, so the terms share their subexpressions: this is the
        compact form the generated code uses.
        """
        from .calculus import Differentiator, gradient

        d = Differentiator()
        rates = dict(zip(self.q, self.qd, strict=True)) | dict(zip(self.qd, self.qdd, strict=True))
        momentum = gradient(self.T, self.qd)
        dT = gradient(self.T, self.q)
        dPi = gradient(self.Pi, self.q)
        return sp.ImmutableMatrix([d.along(momentum[k], rates) - dT[k] + dPi[k]
                                   for k in range(self.dof)])

    @property
    def equations(self) -> list[sp.Eq]:
        """``lhs_k = Q_k`` for every coordinate, as SymPy equalities."""
        return [sp.Eq(self.lhs[k], self.Q[k], evaluate=False) for k in range(self.dof)]

    def article_matrices(self) -> dict[str, dict[str, sp.ImmutableMatrix | sp.Array]]:
        """The blocks of the article's eq. (5), per equation kind ``kappa``.

        Returns
        -------
        dict
            ``{kappa: {name: block}}`` with ``kappa`` in ``alpha, beta, gamma, xi`` (the
            rows: the equations of that kind) and ``name`` from `ARTICLE_MATRICES`. A
            one-kind block is a matrix ``M[rows, cols]`` (coefficients of the
            accelerations of that kind); a two-kind block is an array
            ``Gamma[rows, i, j]`` over the coordinates of the two kinds, such that
            (5)'s term is ``sum_ij block[r, i, j] qd_i qd_j``, times 2 for a cross
            block. ``R`` is the gravity vector of the rows. Blocks of a kind the chain
            does not have (``gamma`` for one link) are left out.
        """
        index = {k: [i for i, c in enumerate(self.coordinates) if kind_of(c) == k]
                 for k in KINDS}
        out = {}
        for kappa in KINDS:
            rows = index[kappa]
            if not rows:
                continue
            blocks: dict[str, sp.ImmutableMatrix | sp.Array] = {}
            for name, kinds in ARTICLE_MATRICES.items():
                cols = [index[k] for k in kinds]
                if not all(cols):
                    continue
                if len(kinds) == 1:
                    blocks[name] = sp.ImmutableMatrix(
                        [[self.M[r, c] for c in cols[0]] for r in rows])
                else:
                    blocks[name] = sp.Array(
                        [[[self.Gamma[r, i, j] for j in cols[1]] for i in cols[0]]
                         for r in rows])
            blocks["R"] = sp.ImmutableMatrix([self.R[r] for r in rows])
            out[kappa] = blocks
        return out

    # --- output ----------------------------------------------------------------------

    def to_latex(self, *, document: bool = True) -> str:
        """The equations as LaTeX (a complete ``article`` document, or its body).

        Parameters
        ----------
        document : bool
            True: a complete ``article`` document; False: only its body.
        """
        from .render import latex

        return latex(self, document=document)

    def to_markdown(self) -> str:
        """The equations as Markdown with ``$...$`` mathematics."""
        from .render import markdown

        return markdown(self)

    def to_json(self) -> str:
        """The equations as JSON: names, and every expression as SymPy text."""
        from .render import json_text

        return json_text(self)

    def to_python(self, form: str = "lagrange") -> str:
        """Source of a NumPy module computing ``Q``, ``M`` and the bias (see `numeric`).

        Parameters
        ----------
        form : {"lagrange", "christoffel"}
            The expressions of ``Q``, as in `numeric`.
        """
        from .codegen import python_source

        return python_source(self, form)

    def numeric(self, chain: Chain | None = None, form: str = "lagrange") -> NumericEquations:
        """Batched NumPy functions of the equations (common subexpressions eliminated).

        Parameters
        ----------
        chain : Chain or None
            The numbers for the symbolic parameters (a chain of ``n_links`` plain
            links); must be None when the equations were derived from a chain.
        form : {"lagrange", "christoffel"}
            The expressions of ``Q``: `lagrange_lhs` (compact, the default) or `lhs`
            (``M qdd + sum Gamma qd qd + g R``). Both are Lagrange's equations; the
            tests compare them.

        Returns
        -------
        NumericEquations
            ``.inverse_dynamics(q, qd, qdd)``, ``.mass_matrix(q)``, ``.bias(q, qd)``.
        """
        from .codegen import NumericEquations

        return NumericEquations(self, chain, form)
