"""The ``duv`` command line: one error line and exit 2 on bad input."""

from __future__ import annotations

import pytest

from tools.cli import main


def test_unknown_subcommand_is_one_line_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["no-such-command"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err


def test_bench_rejects_unknown_group(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--only", "nonsense"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("duv: error: --only: field 'nonsense'")
