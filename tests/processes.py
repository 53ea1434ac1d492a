"""The processes of this machine, for the tests that check that nothing outlives a command."""

from pathlib import Path


def processes_naming(marker: str) -> list[int]:
    """PIDs of the processes whose command line contains ``marker`` (read from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if marker in (entry / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(entry.name))
            except OSError:
                pass
    return found
