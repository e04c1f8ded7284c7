"""The model: parts (`Section`, `Attachment`, `Link`), the `Chain`, and its files.

``parts`` holds the validated building blocks, ``schema`` the plain-data form of
``docs/model-files.md`` (documents <-> parts), ``files`` the TOML text, ``chain`` the
`Chain` that puts them together. Conventions: ``docs/conventions.md``.
"""

from .chain import Chain
from .parts import Attachment, BaseKind, Hinge, Link, ModelError, Part, Section

__all__ = ["Attachment", "BaseKind", "Chain", "Hinge", "Link", "ModelError", "Part", "Section"]
