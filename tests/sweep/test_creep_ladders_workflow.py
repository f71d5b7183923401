"""``workflows/creep_law_ladders.py``: bad input and the bisection it relies on."""

from __future__ import annotations


def test_the_bisection_finds_the_first_derailing_step_of_a_monotone_line(workflow):
    wf = workflow("creep_law_ladders")
    calls = []

    def derails(a):
        calls.append(a)
        return a >= 4.3

    assert wf._limit(derails, 1.0, 14.0, 0.125) == 4.375
    assert len(calls) <= 8  # log2(105 steps) + the top
    assert wf._limit(lambda a: False, 1.0, 2.0, 0.5) is None


def test_an_unknown_law_is_one_line_exit_2(capsys, tmp_path, workflow):
    wf = workflow("creep_law_ladders")
    assert wf.main(["--laws", "she,nadal", "--json", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "valid laws are she, default, fastsim, polach" in err[0]
    assert not (tmp_path / "x.json").exists()
