"""Smoke tests of the command line: every verb runs, --help works, output is what solve() gives."""

import json
import subprocess
import sys

import numpy as np
import pytest

import drumseg
from drumseg import cli


def test_help_of_every_verb(capsys):
    for verb in cli.VERBS:
        with pytest.raises(SystemExit) as exc:
            cli.main([verb, "--help"])
        assert exc.value.code == 0
        assert verb in capsys.readouterr().out


def test_solve_json_equals_solve(capsys):
    assert cli.main(["solve", "percolation", "--p", "2", "--Phi", "0.3", "--fill", "0.2", "--points", "5",
                     "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    x = np.linspace(-1, 1, 7)[1:-1]
    ref = drumseg.solve(drumseg.Mixture.percolation(2), 0.3, drum=drumseg.Drum(0.2), x=x)
    assert out["index"] == ref.index and out["u0"] == ref.u0
    np.testing.assert_array_equal(out["profile"]["u_alpha"], ref.u_alpha)


def test_solve_table_and_flow(capsys):
    assert cli.main(["solve", "surface", "--s", "10", "--points", "3", "--g", "1", "--theta-r", "0.6",
                     "--mu", "0.3", "--lam", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "index" in out and "closed-form" in out and " v " in out.replace("v  ", " v ")


def test_solve_bad_input_is_a_clear_error(capsys):
    assert cli.main(["solve", "surface", "--s", "-1"]) == 2
    assert "s must be a finite number > 0" in capsys.readouterr().err
    assert cli.main(["solve", "surface"]) == 2
    assert "--s" in capsys.readouterr().err


def test_python_dash_m_runs():
    r = subprocess.run([sys.executable, "-m", "drumseg", "solve", "identical", "--points", "2"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "index" in r.stdout


def test_figures_verb_writes_files(tmp_path, capsys):
    assert cli.main(["figures", "--out", str(tmp_path), "--map-points", "0"]) == 0
    pngs = sorted(tmp_path.glob("*.png"))
    assert len(pngs) >= 9
    assert all(p.stat().st_size > 10_000 for p in pngs)
    assert str(tmp_path.resolve()) in capsys.readouterr().out
