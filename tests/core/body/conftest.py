"""Fixtures of the body tests."""
import pytest

from core.body.model import BodyModel


@pytest.fixture(scope="module")
def body():
    """The default body model (mannequin-x), loaded once per test module."""
    return BodyModel.load()
