"""Every default works with every other: a campaign of ``[campaign] name`` alone, and one per
table holding that table alone (at its defaults), pass every check that needs no simulation."""
import pytest

from robustqual.campaign import load_campaign
from robustqual.campaign.resolve import correlation_sources
from robustqual.campaign.schema import SCHEMA
from robustqual.cli.main import main


@pytest.mark.parametrize("table", [None, *[t for t in SCHEMA if t != "campaign"]])
def test_a_campaign_of_one_table_at_its_defaults_passes_the_checks(tmp_path, capsys, table):
    f = tmp_path / "c.toml"
    f.write_text('[campaign]\nname = "x"\n' + (f"[{table}]\n" if table else ""))
    assert main(["run", str(f), "--check", "--out", str(tmp_path / "run")]) == 0, \
        capsys.readouterr().err
    out = capsys.readouterr().out
    assert "every check passed; nothing was run" in out
    assert not (tmp_path / "run").exists()


def test_correlated_defaults_take_a_sobol_design_and_say_why_shapley_runs(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text('[campaign]\nname = "x"\n')
    c = load_campaign(f)
    # the test day's gas-law density-temperature correlation makes the inputs dependent,
    # so the unnamed method is a replicated Sobol' design (Saltelli needs independence)
    assert correlation_sources(c) and c.uncertainty.method == "sobol"
    assert main(["run", str(f), "--check"]) == 0
    out = capsys.readouterr().out
    assert "rows are Shapley effects, switched on by the correlated inputs" in out
    assert "sensitivity = 'none' turns them off" in out
    assert max(len(line) for line in out.splitlines()[:-1]) <= 100   # the last names the file
    # a method the file names is kept, and a clash is refused naming the key
    f.write_text('[campaign]\nname = "x"\n[uncertainty]\nmethod = "saltelli"\n')
    assert main(["run", str(f), "--check"]) == 2
    assert "density_temperature_correlation" in capsys.readouterr().err
    f.write_text('[campaign]\nname = "x"\n[atmosphere]\ndensity_temperature_correlation = 0.0\n')
    assert load_campaign(f).uncertainty.method == "saltelli"


def test_a_campaign_without_a_name_is_named_after_its_file(tmp_path):
    from robustqual.campaign import load_campaign
    from robustqual.jobs.main_job import default_out

    a, b = tmp_path / "drop_a.toml", tmp_path / "drop b.toml"
    for f in (a, b):
        f.write_text("[uncertainty]\nn = 512\n")
    ca, cb = load_campaign(a), load_campaign(b)
    assert (ca.name, cb.name) == ("drop_a", "drop b") and default_out(ca) != default_out(cb)
    bad = tmp_path / ".hidden.toml"             # no valid name: the schema's default
    bad.write_text("[uncertainty]\nn = 512\n")
    assert load_campaign(bad).name == "campaign"
    named = tmp_path / "x.toml"
    named.write_text('[campaign]\nname = "given"\n')
    assert load_campaign(named).name == "given" and load_campaign(None).name == "campaign"


def test_a_misspelt_table_or_key_gets_the_closest_name_and_booleans_read_as_toml(tmp_path):
    import pytest

    from robustqual.campaign import load_campaign
    from robustqual.config import ConfigError

    cases = {"[uncertanty]\nn = 512\n": "unknown table [uncertanty] (did you mean "
                                        "'uncertainty'?)",
             "[uncertainty]\nnn = 512\n": "unknown key 'nn' (did you mean 'n'?)",
             "[uncertainty]\nn = true\n": "n = true: expected an integer",
             "[uncertainty]\nzzz = 1\n": "unknown key 'zzz'; expected one of"}
    for text, words in cases.items():
        f = tmp_path / "c.toml"
        f.write_text(text)
        with pytest.raises(ConfigError) as e:
            load_campaign(f)
        assert words in str(e.value) and str(f) in str(e.value), (text, str(e.value))
