"""Errors shown to the user by the command line."""


class UserError(Exception):
    """A problem with the user's input or machine, printed without a traceback.

    ``exit_code`` is 2 for bad input (the default) and 1 for a failed check.
    """

    def __init__(self, message: str, exit_code: int = 2):
        super().__init__(message)
        self.exit_code = exit_code
