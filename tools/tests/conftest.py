"""pytest configuration of the reference-model tests."""

import pytest


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running test, run by make test-long")
