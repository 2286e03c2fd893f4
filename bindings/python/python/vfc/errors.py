"""The exceptions vfc raises."""


class VfcError(Exception):
    """Base class of vfc's errors; the message is the library's."""


class LoadError(VfcError):
    """A ``.vf`` file or text that did not load; nothing was changed.

    ``diagnostics`` holds every :class:`vfc.Diagnostic` of the check, in source
    order; ``str(error)`` renders them as ``vfc check`` does.
    """

    def __init__(self, message, diagnostics):
        super().__init__(message)
        self.diagnostics = list(diagnostics)
