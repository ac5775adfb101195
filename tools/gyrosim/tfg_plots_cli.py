"""``python -m gyrosim tfg-plots``: Figure 5/7-like TFG plots (implemented in gyrosim.tfg_cli)."""

from __future__ import annotations

from gyrosim import tfg_cli


def main(argv: list[str]) -> int:
    return tfg_cli.quiet_broken_pipe(tfg_cli.cmd_plots, argv)
