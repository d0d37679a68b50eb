"""Decks from Python (issue 34, test 2): a bad key, a bad value and a NaN each raise DeckError
naming the key, with the message of ``--set``, and leave the deck as it was."""

from __future__ import annotations

import math

import pytest

import ldem
from conftest import DEMO


def test_bad_keys_and_values_raise_deck_error_naming_the_key() -> None:
    deck = ldem.Deck.from_file(DEMO)
    before = deck.to_toml()
    cases = [
        ("material.poisson_ration", 0.2, "did you mean `poisson_ratio`"),
        ("material.poisson_ratio", 0.7, "material.poisson_ratio"),
        ("material.young_modulus", math.nan, "material.young_modulus"),
        ("solver.duration", "long", "solver.duration"),
    ]
    for key, value, needle in cases:
        with pytest.raises(ldem.DeckError, match=needle.replace(".", r"\.")):
            deck.set(key, value)
        assert deck.to_toml() == before, key
    assert issubclass(ldem.DeckError, ValueError)


def test_set_takes_the_values_set_takes_and_check_gives_model_json() -> None:
    deck = ldem.Deck.preset("demo")
    deck.set("solver.duration", 2e-4).set("material.fracture_energy", 60).set("title", "short")
    model = deck.check()
    assert model["title"] == "short"
    assert model["format_version"] == "1.1"
    assert 'fracture_energy = 60' in deck.to_toml()
    assert deck.overrides == ["solver.duration=0.0002", "material.fracture_energy=60", 'title="short"']
    with pytest.raises(ldem.DeckError, match="no preset named"):
        ldem.Deck.preset("nothing")
