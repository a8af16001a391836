"""Exceptions shared across the package."""


class UserError(Exception):
    """An error in what the user asked for (a bad file, option or value).

    The command line prints it as one line naming the problem and exits with code 2.
    """
