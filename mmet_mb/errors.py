"""Exceptions with one-line messages meant for users (the CLI prints them without a traceback)."""


class MmetError(Exception):
    """Base class of every error mmet_mb raises on purpose."""


class ParameterError(MmetError, ValueError):
    """A parameter is missing, unknown, of the wrong type or out of its allowed range."""


class SimulationDiverged(MmetError, RuntimeError):
    """The integration produced non-finite or unphysical states.

    ``partial`` holds the results up to the last good sample (a :class:`mmet_mb.results.Results`),
    so nothing already computed is lost.
    """

    def __init__(self, message: str, partial=None):
        super().__init__(message)
        self.partial = partial
