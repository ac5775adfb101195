"""The validation report (``gyrosim report``): one self-contained web page computed
from live runs of the harness's subcommands, the C command-line tool, the benchmark scripts,
the Cortex-M reports, a short fuzz run and the adversarial tests (gyrosim.report.build)."""
