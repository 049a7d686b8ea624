"""The one base class of user-input errors: the CLI prints them as one line, exit status 2."""


class InputError(ValueError):
    """Bad input (option, config key, file): the message names the field and what is allowed."""
