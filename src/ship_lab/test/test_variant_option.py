"""compare_laws --plant: the plant variant of every run, refused when unknown."""

import pytest

from ship_lab.compare_laws import main, PLANT_VARIANTS


def test_variant_sets_the_plant_of_every_run(tmp_path, capsys):
    assert PLANT_VARIANTS == ('literal', 'consistent', 'mmg')
    assert main(['--scenarios', 'paper_straight', '--laws', 'los', '--plant', 'mmg',
                 '--out', str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert 'Overrides in every run: ship_sim.model_variant=mmg' in out
    assert (tmp_path / 'kpi.json').exists()


def test_unknown_variant_is_refused():
    with pytest.raises(SystemExit) as exc:
        main(['--plant', 'nope'])
    assert exc.value.code == 2
