"""pytest plugin (scripts/test-all loads it with -p pytest_skip_log): a skipped test is also written
to $TRACKSUIT_SKIP_LOG (when set), so the test command can list everything it skipped at the end."""

import os


def pytest_runtest_logreport(report):
    log = os.environ.get("TRACKSUIT_SKIP_LOG")
    if not log or not report.skipped:
        return
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    with open(log, "a", encoding="utf-8") as f:
        f.write(f"pytest {report.nodeid}: {reason.removeprefix('Skipped: ')}\n")
