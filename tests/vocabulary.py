"""The output vocabulary every result Dataset follows (DESIGN.md, Conventions).

* a coordinate whose name holds an angle word (theta, eta, beta, gamma, phi, incidence,
  tilt, angle, as one ``_``-separated part of the name) is in degrees: units "deg";
  so is a variable whose name starts with one;
* every ``units`` attr is CF style: no "/" or "^" ("N m-1", "m2 K W-1"), and a numeric
  quantity without a unit says "1", not "".
"""

import numpy as np
import xarray as xr

ANGLE_WORDS = {"theta", "eta", "beta", "gamma", "phi", "incidence", "tilt", "angle"}


def _is_angle(name: str, anywhere: bool) -> bool:
    parts = str(name).split("_")
    return bool(ANGLE_WORDS & set(parts)) if anywhere else parts[0] in ANGLE_WORDS


def vocabulary_errors(ds: xr.Dataset) -> list[str]:
    """Every breach of the output vocabulary in ``ds``, one line each (empty: none)."""
    errors = []
    for kind, items in (("coordinate", ds.coords.items()), ("variable", ds.data_vars.items())):
        for name, da in items:
            units = da.attrs.get("units")
            numeric = np.issubdtype(da.dtype, np.number) and da.dtype != bool
            if numeric and _is_angle(name, anywhere=kind == "coordinate") and units != "deg":
                errors.append(f"{kind} {name!r}: an angle with units {units!r}, not 'deg'")
            if units is None:
                continue
            if "/" in str(units) or "^" in str(units):
                errors.append(f"{kind} {name!r}: units {units!r} are not CF style")
            if units == "" and da.dtype.kind not in "OUS":
                errors.append(f"{kind} {name!r}: empty units (dimensionless is '1')")
    if "units" in ds.attrs and ("/" in str(ds.attrs["units"]) or "^" in str(ds.attrs["units"])):
        errors.append(f"Dataset attr units {ds.attrs['units']!r} are not CF style")
    return errors


def check_vocabulary(ds: xr.Dataset) -> None:
    errors = vocabulary_errors(ds)
    assert not errors, "\n".join(errors)
