"""The ``--article | --model FILE`` choice shared by ``export`` and ``validate``."""

from __future__ import annotations

from .common import UsageError, non_negative


def add_model_arguments(parser) -> None:
    """Add ``--article | --model FILE`` (one required) and ``--axial-inertia J``."""
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--article", action="store_true", help="the article's two-link leg")
    source.add_argument("--model", metavar="FILE", help="a model file (TOML)")
    parser.add_argument("--axial-inertia", type=non_negative, default=0.0, metavar="J",
                        help="axial moment of inertia added to every section [kg*m^2] (default 0)")


def load_chain(args):
    """The chain the arguments name (`UsageError` when a model file cannot be read)."""
    from ..model import Chain

    if args.article:
        from ..article import article_chain

        chain = article_chain()
    elif not hasattr(Chain, "from_toml"):
        raise UsageError(
            f"--model {args.model!r}: model files are not available yet; use --article")
    else:
        try:
            chain = Chain.from_toml(args.model)
        except OSError as exc:
            raise UsageError(f"--model {args.model!r}: {exc.strerror or exc}") from None
    return chain.with_axial_inertia(args.axial_inertia) if args.axial_inertia else chain
