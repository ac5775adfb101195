"""pytest configuration of the C-vs-reference and CLI tests."""

import sys
from pathlib import Path

# Test helpers (gkpaths) live beside the tests; importlib import mode does not add this folder.
sys.path.insert(0, str(Path(__file__).resolve().parent))


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running test, run by make test-long")
    config.addinivalue_line("markers", "report: builds/opens the validation report in headless "
                            "Chromium (GK_REPORT_BROWSER=1)")
