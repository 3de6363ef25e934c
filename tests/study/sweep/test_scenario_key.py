"""The canonical scenario text of the sweep's resume keys is frozen (study/sweep/scenario_key.py):
the keys of rows and folders already written stay valid whatever the TOML writer's layout."""

from __future__ import annotations

import hashlib
import tomllib

import pytest

from dualarm.scenario import dumps_scenario, load_scenario, parse_scenario
from dualarm.study.sweep.scenario_key import scenario_key_text

# sha256 (first 16 hex digits) of each built-in's key text, as dualarm 0.1.0 wrote it
FROZEN = {
    "paper": "366e590a32b03ea0",
    "realistic": "50e77e8980c24b87",
    "uncertain": "4bdf31b5a0ee84c8",
}


@pytest.mark.parametrize("name", sorted(FROZEN))
def test_key_text_is_frozen(name):
    text = scenario_key_text(load_scenario(name))
    assert hashlib.sha256(text.encode()).hexdigest()[:16] == FROZEN[name]
    # the same data as the scenario's TOML file form, in another layout
    sc = load_scenario(name)
    assert tomllib.loads(text) == tomllib.loads(dumps_scenario(sc)) == sc.to_dict()
    assert parse_scenario(tomllib.loads(text), sc.source) == sc
