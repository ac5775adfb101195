"""User-facing errors of the gyrosim tools: reported as one line, never as a traceback."""


class UserError(Exception):
    """Bad arguments or input files. The CLI prints ``gyrosim <cmd>: <message>`` and exits 2."""
