"""The one error type the project raises for bad input or an impossible operation."""


class AirbagFoldError(ValueError):
    """Bad input or an operation that cannot be done; the message names the offending value."""
