"""Weak-form coefficients: region labels outside PML / air / the scene's media are an error."""

from types import SimpleNamespace

import numpy as np
import pytest

from acoustics.forms import coefficients
from acoustics.mesh import REGION_AIR, REGION_PML


def _mesh(region, n_media=1):
    return SimpleNamespace(region=np.asarray(region, dtype=np.int64), pml_thickness=0.0,
                           scene=SimpleNamespace(media=[None] * n_media))


@pytest.mark.parametrize("label", [REGION_PML - 1, 1, 7])
def test_unknown_region_label_is_a_value_error(label):
    x = np.zeros((2, 3, 4))
    with pytest.raises(ValueError, match="SceneMesh.region holds labels"):
        coefficients(_mesh([REGION_AIR, label, REGION_AIR]), x, beta0=1.0)


def test_air_only_gives_unit_coefficients():
    c = coefficients(_mesh([REGION_AIR, REGION_AIR], n_media=0), np.zeros((2, 2, 3)), beta0=1.0)
    assert np.all(c["a11"] == 1) and np.all(c["a22"] == 1) and np.all(c["a12"] == 0)
    assert np.all(c["m"] == 1)
