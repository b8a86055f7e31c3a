"""The package imports, exposes its error hierarchy and the foundation entry points."""

from __future__ import annotations

import pytest

import urbanflight as uf


def test_error_hierarchy():
    assert issubclass(uf.InvalidInputError, uf.Error)
    assert issubclass(uf.InvalidInputError, ValueError)
    for cls in (uf.InfeasibleError, uf.NotConvergedError, uf.NumericalError):
        assert issubclass(cls, uf.Error)
        assert not issubclass(cls, ValueError)


def test_invalid_vehicle_raises_invalid_input_naming_field():
    v = uf.vehicles.s1000()
    v.mass_kg = -1.0
    with pytest.raises(uf.InvalidInputError, match="mass_kg"):
        v.validate()
