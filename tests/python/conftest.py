"""pytest configuration and fixtures of the RingTire FMU acceptance suite.

Run with ``cd <repo> && .venv/bin/python -m pytest tests/python -q``.
The helpers themselves live in ``ringtire_fmu.py`` next to this file.
"""

from __future__ import annotations

import pytest
from fmpy import extract, read_model_description

from ringtire_fmu import FmuFactory, require_cli, require_fmu, ringtire_modes


def pytest_sessionfinish(session, exitstatus):
    """An empty collection must not pass silently.

    pytest exits with status 5 (NO_TESTS_COLLECTED) when it collects no test, e.g. after a
    rename that breaks the ``test_*`` pattern, an import-time skip of every module, or a ``-k``
    expression that matches nothing.  A CI script that only checks for "no failures" would
    then report success without having tested anything, so status 5 is turned into 1
    (TESTS_FAILED) here.
    """
    if exitstatus == pytest.ExitCode.NO_TESTS_COLLECTED:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        if reporter is not None:
            reporter.write_line(
                "ERROR: no tests collected from the RingTire acceptance suite; the run counts "
                "as failed (exit status 5 -> 1, see tests/python/conftest.py)",
                red=True,
            )


@pytest.fixture(scope="session")
def fmu_path():
    return require_fmu()


@pytest.fixture(scope="session")
def cli_path():
    return require_cli()


@pytest.fixture(scope="session")
def unzip_dir(fmu_path, tmp_path_factory):
    """The FMU extracted once per session (all instances load the same shared library)."""
    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("RingTire.fmu")))


@pytest.fixture(scope="session")
def model_description(unzip_dir):
    return read_model_description(unzip_dir)


@pytest.fixture
def fmus(unzip_dir, model_description):
    """Factory of log-capturing FMU instances, all freed when the test ends."""
    factory = FmuFactory(unzip_dir, model_description)
    yield factory
    factory.close()


@pytest.fixture(scope="module")
def module_fmus(unzip_dir, model_description):
    """Same as ``fmus`` but shared by the tests of a module (for expensive simulations)."""
    factory = FmuFactory(unzip_dir, model_description)
    yield factory
    factory.close()


@pytest.fixture(scope="session")
def modes(cli_path):
    """``ringtire modes --json --count 20`` for the default (paper's) load case."""
    return ringtire_modes(20)


@pytest.fixture(scope="session")
def start_values(model_description):
    return {v.name: v.start for v in model_description.modelVariables if v.start is not None}


@pytest.fixture(scope="session")
def load(start_values):
    return float(start_values["load"])
