"""Registry of ``python -m gyrosim`` subcommands.

Each entry maps a command name to (module, one-line help). The module defines
``main(argv: list[str]) -> int``.
"""

COMMANDS: dict[str, tuple[str, str]] = {
    "info": ("gyrosim.info_cli", "show the package, the C library it binds and their real types"),
}
