"""The layering is a contract: import-linter's contracts in pyproject.toml hold, and all of them were checked.

``make test`` runs ``lint-imports`` as its own step; this test runs the same tool so a bare ``pytest``
enforces the layering too, and it fails if a contract in pyproject.toml was not reported as kept (a typo in a
contract, or an import-linter that silently skipped one).
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")  # the venv's, beside its python


def run_lint_imports(config: Path) -> tuple[int, str]:
    """Run ``lint-imports --config CONFIG`` from the repository root; returns (exit code, its output)."""
    proc = subprocess.run(
        [str(LINT_IMPORTS), "--config", str(config), "--no-cache"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    return proc.returncode, proc.stdout + proc.stderr


def contract_names(config: Path) -> list[str]:
    """The names of the contracts an import-linter configuration declares."""
    table = tomllib.loads(config.read_text())["tool"]["importlinter"]
    return [str(c["name"]) for c in table["contracts"]]


def kept(output: str, name: str) -> bool:
    """True when lint-imports reported the contract ``name`` as kept."""
    # "NAME KEPT", or "NAME KEPT (7 ignored imports)" for a contract with declared exceptions
    return any(
        line.startswith(name) and re.search(r" KEPT( \(\d+ ignored imports?\))?$", line.rstrip())
        for line in output.splitlines()
    )


def test_every_import_contract_in_pyproject_is_checked_and_kept() -> None:
    config = ROOT / "pyproject.toml"
    names = contract_names(config)
    assert len(names) >= 4, names  # layers, and one forbidden contract each for firmware_py, sim, protocol
    code, output = run_lint_imports(config)
    assert code == 0, output
    assert all(kept(output, n) for n in names), output
    assert f"Contracts: {len(names)} kept, 0 broken." in output, output


def test_a_broken_contract_fails_the_check(tmp_path: Path) -> None:
    """The check above can fail: a contract the code breaks (tools imports hil) exits non-zero, not KEPT."""
    config = tmp_path / "broken.toml"
    config.write_text(
        "[tool.importlinter]\n"
        'root_packages = ["firmware_py", "sim", "protocol", "hil", "tools"]\n'
        "[[tool.importlinter.contracts]]\n"
        'name = "The host tools never import the harness (false on purpose)"\n'
        'type = "forbidden"\n'
        'source_modules = ["tools"]\n'
        'forbidden_modules = ["hil"]\n'
    )
    code, output = run_lint_imports(config)
    assert code != 0, output
    assert not kept(output, contract_names(config)[0]), output


def test_the_ground_station_imports_only_the_listed_flight_software() -> None:
    """The station's contract names its exceptions one by one: no tools.gcs module other than the lockstep
    rig imports firmware_py beyond them (a new import there must be added to the contract, with a reason)."""
    import ast

    table = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    (contract,) = [c for c in table["contracts"] if c["name"].startswith("The ground station")]
    allowed = {tuple(i.split(" -> ")) for i in contract["ignore_imports"]}
    found = set()
    for path in sorted((ROOT / "tools" / "gcs").glob("*.py")):
        module = f"tools.gcs.{path.stem}"
        for node in ast.walk(ast.parse(path.read_text())):
            names = [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            names += [a.name for a in node.names] if isinstance(node, ast.Import) else []
            found |= {(module, n) for n in names if n.split(".")[0] == "firmware_py"}
    unlisted = {(m, n) for m, n in found if (m, n) not in allowed and (m, "firmware_py.**") not in allowed}
    assert not unlisted, unlisted
    assert ("tools.gcs.logdl", "firmware_py.mavlink.endpoint") not in found  # its constants are protocol's


def test_wire_constants_match_the_dialect() -> None:
    """The log transfer's chunk is LOG_DATA.data's length in pymavlink's common dialect (not our codegen)."""
    from pymavlink.dialects.v20 import common

    from protocol.link import MAX_DATAGRAM_BYTES
    from protocol.mavlink.log_transfer import LOG_CHUNK_BYTES

    msg = common.MAVLink_log_data_message
    assert LOG_CHUNK_BYTES == msg.array_lengths[msg.fieldnames.index("data")] == 90
    assert MAX_DATAGRAM_BYTES == 2**16 - 1  # a UDP datagram's length field
