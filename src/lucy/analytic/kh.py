"""The Kelvin-Helmholtz grid reference (McNally, Lyra & Passy 2012 set-up), as lucy's own
finite-volume solver made and stored it (``python -m lucy.verify.kh_reference``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

DATA = Path(__file__).parents[1] / "verify" / "data" / "kh_reference.csv"


def load_reference(path: str | Path | None = None) -> dict[str, np.ndarray]:
    """The stored reference: ``t``, ``M`` (finest grid), ``M_err`` (|finest - next finest|) and
    every ``M_<N>`` column."""
    path = Path(path) if path is not None else DATA
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    names = lines[0].split(",")
    table = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    out = {name: table[:, k] for k, name in enumerate(names)}
    sizes = sorted(int(k.split("_")[1]) for k in out if k.startswith("M_"))
    out["M"] = out[f"M_{sizes[-1]}"]
    out["M_err"] = (
        np.abs(out[f"M_{sizes[-1]}"] - out[f"M_{sizes[-2]}"])
        if len(sizes) > 1
        else np.zeros_like(out["M"])
    )
    out["sizes"] = np.array(sizes, dtype=float)
    return out
