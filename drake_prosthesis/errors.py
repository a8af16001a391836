"""Exceptions shared across the package."""


class UserError(ValueError):
    """An error in what the user asked for: a bad file, option or value.

    Library code raises it (or a subclass: ``DataFormatError``, ``GraspDatabaseError``,
    ``ObjectDatabaseError``) with a one-line message naming the problem; being a ``ValueError``,
    it is what a caller of the library expects for bad input. Only the command line turns it
    into one printed line and exit code 2.
    """
