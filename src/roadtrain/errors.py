"""The project's own exception types.

Every validation failure raises :class:`RoadtrainValidationError` (a ``ValueError``) whose
message names *where* (file and field), *what* (the offending value) and *why* (the rule).
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = [
    "RoadtrainError",
    "RoadtrainValidationError",
    "RoadtrainOutputError",
    "MissingExtraError",
    "require_extra",
]


class RoadtrainError(Exception):
    """Base class of every error roadtrain raises on purpose."""


class RoadtrainValidationError(RoadtrainError, ValueError):
    """Bad input: names the field, the value and the rule it breaks.

    Parameters
    ----------
    field
        Dotted path of the offending field, e.g. ``"units[1].axles[0].position"``.
    value
        The value that was given.
    rule
        The rule it breaks, phrased as the requirement, e.g. ``"must be > 0"``.
    source
        Where the value came from (a file path), if anywhere.
    """

    def __init__(self, field: str, value: object, rule: str, source: str | None = None) -> None:
        self.field = field
        self.value = value
        self.rule = rule
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{field} = {value!r}: {rule}")


class RoadtrainOutputError(RoadtrainError, OSError):
    """A result file could not be written (the target is untouched, no partial file is left).

    Also an ``OSError``, so code that handles file-system errors keeps working.

    Parameters
    ----------
    path
        The file that was to be written.
    reason
        The operating system's reason (``"No space left on device"``).
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: cannot be written: {reason}")

    def __str__(self) -> str:
        return f"{self.path}: cannot be written: {self.reason}"


class MissingExtraError(RoadtrainError, ImportError):
    """An optional part of roadtrain was asked for but its extra is not installed.

    Also an ``ImportError``, so code that probes for optional packages keeps working.
    """


def require_extra(module: str, extra: str, purpose: str) -> ModuleType:
    """Import ``module`` (a dependency of the extra ``extra``) or say how to install it.

    Parameters
    ----------
    module
        Module to import, e.g. ``"matplotlib"``.
    extra
        roadtrain's extra that brings it, e.g. ``"plots"``.
    purpose
        What needed it, e.g. ``"roadtrain simulate --plot"``.

    Raises
    ------
    MissingExtraError
        Naming the module, what needed it and the install command.
    """
    try:
        return importlib.import_module(module)
    except ImportError as error:
        raise MissingExtraError(
            f"{purpose} needs {module}, which is not installed: pip install 'roadtrain[{extra}]'"
        ) from error
