"""The examples in the docstrings run and print what they say (doctest)."""

import doctest
import importlib

import pytest

MODULES = ["engine.scene", "analysis.theory.squirmer", "analysis.theory.fluid", "analysis.statistics"]


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_of_the_module_hold(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no example to run"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed (output above)"
