"""Shared Hypothesis strategies for geometry invariants (as xarray.testing.strategies)."""

import numpy as np
from hypothesis import strategies as st

lengths = st.floats(0.005, 2.0)
gammas = st.floats(np.deg2rad(1.0), np.deg2rad(89.0))
thetas = st.one_of(
    st.floats(1e-9, np.pi / 2),
    st.sampled_from([0.0, 1e-9, 1e-6, np.pi / 2 - 1e-6, np.pi / 2 - 1e-9, np.pi / 2]),
)
# eta away from the exactly singular 0 and pi (where the symmetric solution is
# one member of a family), but with samples right next to 0, pi/2 and pi
etas = st.one_of(
    st.floats(1e-4, np.pi - 1e-4),
    st.sampled_from([1e-4, 1e-3, np.pi / 2 - 1e-6, np.pi / 2, np.pi / 2 + 1e-6,
                     np.pi - 1e-3, np.pi - 1e-4]),
)
