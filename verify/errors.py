"""The one error the command line shows as a single line with exit status 2."""


class UsageError(Exception):
    """Bad input from the user: printed as ``error: <message>`` on stderr, exit 2."""
