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


class UnusablePointError(NavigationError):
    """A start or goal that is inside furniture, off the navmesh or unreachable.

    `role` is "start" or "goal", `point` the (x, y) given, `nearest` the nearest reachable
    (x, y), so that a caller can offer to move the point there.
    """

    def __init__(self, message: str, role: str, point, nearest):
        super().__init__(message)
        self.role, self.point, self.nearest = role, tuple(point), tuple(nearest)


class ModelFileError(InputError):
    """A weights or body-model file is missing or malformed."""


class JobCancelled(DimosError):
    """The user cancelled a running job."""
