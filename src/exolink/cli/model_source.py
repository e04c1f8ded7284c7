"""The model a subcommand works on: ``--article | --model FILE`` and ``--axial-inertia``."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from .common import add_axial_inertia

if TYPE_CHECKING:
    from ..model import Chain


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--article | --model FILE`` (one required) and ``--axial-inertia J``."""
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--article", action="store_true", help="the article's two-link leg")
    source.add_argument("--model", metavar="FILE", help="a model file (TOML)")
    add_axial_inertia(parser)


def load_chain(args: argparse.Namespace) -> Chain:
    """The chain the arguments name, with ``--axial-inertia`` added to every section.

    ``--article`` (for commands that offer it) or ``--model FILE``; a file that cannot
    be read or is invalid raises `exolink.model.ModelError` (a ``ValueError`` naming
    the file: exit code 2).
    """
    if getattr(args, "article", False):
        from ..article import article_chain

        chain = article_chain()
    else:
        from ..model import Chain

        chain = Chain.from_toml(args.model)
    return chain.with_axial_inertia(args.axial_inertia) if args.axial_inertia else chain
