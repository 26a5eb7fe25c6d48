"""``validate --check`` is a gate: exit 1 when a target is missed; plain ``validate`` reports."""
import robustqual.studies.validate as validate
from robustqual.cli.main import main


def test_validate_check_fails_on_a_missed_target_and_plain_validate_does_not(capsys):
    assert main(["validate", "--model-set", "paper_fit"]) == 0
    out = capsys.readouterr().out
    assert "MISSED" in out                     # paper_fit misses Table 2 by a few percent
    assert max(len(x) for x in out.splitlines()) <= 100        # fits 100 columns
    assert main(["validate", "--check", "--model-set", "paper_fit"]) == 1
    err = capsys.readouterr().err
    assert "robustqual validate --check: 2 of 3 targets missed (table2, " \
        "table3_apparent_mass) with model set 'paper_fit'" in err


def test_validate_check_passes_when_every_target_is_met(monkeypatch, capsys):
    real = validate.validation_report

    def all_met(model_set, table4=False):
        rep = real(model_set, table4)
        for t in rep["targets"].values():
            t.update(met=True, missed_by=0.0)
            t.pop("why", None)
        return rep

    monkeypatch.setattr(validate, "validation_report", all_met)
    assert main(["validate", "--check", "--model-set", "paper_fit"]) == 0
    assert "MISSED" not in capsys.readouterr().out
