"""Library code speaks in API terms: no command-line flag is named outside the CLIs."""

from __future__ import annotations

import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "armswing"


def is_cli(path: Path) -> bool:
    """The command-line modules, which alone may name their options."""
    return path.name.endswith("_cli.py") or path.name in ("cli.py", "cli_common.py")


def cli_flags() -> set[str]:
    """Every ``--option`` some armswing command line defines."""
    flags: set[str] = set()
    for path in PACKAGE.rglob("*.py"):
        if is_cli(path):
            text = path.read_text("utf-8")
            flags |= set(
                re.findall(r"""add_argument\(\s*(?:"-\w",\s*)?"(--[a-z][a-z0-9-]*)\"""", text)
            )
    return flags


def test_the_flag_list_is_the_commands_flags():
    flags = cli_flags()
    assert {"--force", "--resume", "--out", "--engine", "--steps"} <= flags


def test_no_library_module_names_a_cli_flag():
    flags = cli_flags()
    pattern = re.compile(r"(?<![\w-])(" + "|".join(map(re.escape, sorted(flags))) + r")(?![\w-])")
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if is_cli(path):
            continue
        for number, line in enumerate(path.read_text("utf-8").splitlines(), 1):
            for match in pattern.finditer(line):
                found.append(f"{path.relative_to(PACKAGE.parent)}:{number}: {match.group(1)}")
    assert not found, "library code names CLI flags:\n" + "\n".join(found)


def test_one_module_sets_the_openmp_thread_count():
    """``OMP_NUM_THREADS`` has one owner, :mod:`armswing.threads`; the rest call it."""
    owners = sorted(
        str(path.relative_to(PACKAGE.parent))
        for path in PACKAGE.rglob("*.py")
        if "OMP_NUM_THREADS" in path.read_text("utf-8")
    )
    assert owners == ["armswing/threads.py"]


def test_limit_openmp_threads_keeps_a_users_count_unless_forced():
    from armswing.threads import limit_openmp_threads

    assert limit_openmp_threads({})["OMP_NUM_THREADS"] == "1"
    assert limit_openmp_threads({"OMP_NUM_THREADS": "4"})["OMP_NUM_THREADS"] == "4"
    assert limit_openmp_threads({"OMP_NUM_THREADS": "4"}, force=True)["OMP_NUM_THREADS"] == "1"
