"""Errors that reach the user. Each one says which file, object or field is wrong and why,
so that the add-on and the command line can show the message as it is, without a traceback."""


class DimosError(Exception):
    """Base of every error meant for the user; str(error) is the whole message."""


class InputError(DimosError):
    """A file, object or field given by the user is unusable (unreadable, empty, absurd)."""


class SceneError(InputError):
    """The scene as a whole cannot be used (no floor, absurd scale, no objects)."""


class NavigationError(DimosError):
    """A goal or start cannot be reached on the navigation mesh."""


class ModelFileError(InputError):
    """A weights or body-model file is missing or malformed."""


class JobCancelled(DimosError):
    """The user cancelled a running job."""
