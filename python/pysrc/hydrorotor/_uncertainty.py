"""Monte-Carlo robustness of the closed loop under actuator-parameter uncertainty.

``uncertainty(...)`` draws N actuator parameter sets — from an ``identify`` report (the Gaussian
it states in log-parameters, with its correlations) or from ranges — and runs per sample the
closed-loop analyses of ``system uncertainty``: stability margin over a speed grid, MIMO disk
margin at chosen speeds, unbalance peaks at a node. Sample ``i`` draws from its own random
stream seeded by ``(seed, i)``, so splitting the samples into Dask tasks gives results
bit-identical to the local run.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _hydrorotor as _native


@dataclass
class UncertaintyResult:
    """Outcome of a sweep.

    - ``summary``: the keys of ``system uncertainty --summary`` (samples, unstable,
      p_unstable with its Wilson 95 % interval ``p_unstable_ci95``, metric quantiles with the
      indices of the worst samples);
    - ``samples``: one row per sample, the columns of ``system uncertainty --out``.
    """

    summary: Dict[str, Any]
    samples: Dict[str, np.ndarray]


def _chunk(rotor, actuator, spec: Dict[str, Any], start: int, stop: int) -> str:
    """One task: samples ``start..stop`` (module level, so Dask can pickle it)."""
    return _native.uncertainty_chunk(
        rotor._r,
        actuator._a,
        spec["samples"],
        spec["seed"],
        spec["speeds_hz"],
        start,
        stop,
        spec["report_json"],
        spec["ranges_toml"],
        spec["gain"],
        spec["margin_speeds_hz"],
        spec["node"],
    )


def _text(x: Union[None, str, "os.PathLike[str]", Dict[str, Any]], kind: str) -> Optional[str]:
    if x is None:
        return None
    if isinstance(x, dict):
        if kind == "report":
            return json.dumps(x, default=lambda o: None)
        raise ValueError("ranges: give a TOML file path or TOML text")
    s = os.fspath(x)
    if kind == "report" and s.lstrip().startswith("{"):
        return s
    if kind == "ranges" and "[uncertainty]" in s:
        return s
    try:
        with open(s, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise ValueError(f"{s}: {e.strerror}") from None


def uncertainty(
    system,
    speeds_hz: Sequence[float],
    *,
    gain: Any = None,
    report: Any = None,
    ranges: Any = None,
    samples: int = 1000,
    seed: int = 1,
    margin_speeds_hz: Optional[Sequence[float]] = None,
    node: Optional[int] = None,
    client: Any = None,
    chunk_size: Optional[int] = None,
) -> UncertaintyResult:
    """Closed-loop analyses over ``samples`` parameter sets.

    ``system`` is a :class:`hydrorotor.System` (its actuator is the nominal one for ``ranges``;
    with ``report`` the report's fitted actuator is). ``report`` is an ``identify --report``
    file, its JSON text, or the dict :func:`hydrorotor.identify` returns; ``ranges`` a TOML file
    (or text) with an ``[uncertainty]`` table. ``client``: a ``dask.distributed.Client``; the
    samples are split into tasks of ``chunk_size`` (default: about 4 tasks per worker thread).
    Without a client the sweep runs here, in parallel over the machine's cores.
    """
    from . import Gain, _f64, _gain  # local: the package imports this module at its end

    if isinstance(report, dict):
        report = {k: v for k, v in report.items() if k != "actuator"}
    spec = {
        "samples": int(samples),
        "seed": int(seed),
        "speeds_hz": _f64(speeds_hz, "speeds_hz"),
        "report_json": _text(report, "report"),
        "ranges_toml": _text(ranges, "ranges"),
        "gain": _gain(gain),
        "margin_speeds_hz": None if margin_speeds_hz is None else _f64(margin_speeds_hz, "margin_speeds_hz"),
        "node": node,
    }
    if spec["samples"] < 1:
        raise ValueError(f"samples: {samples} must be at least 1")
    n = spec["samples"]
    if client is None:
        parts = [_chunk(system.rotor, system.actuator, spec, 0, n)]
    else:
        if chunk_size is None:
            threads = sum(client.nthreads().values()) or 1
            chunk_size = max(1, -(-n // (4 * threads)))
        bounds = [(i, min(n, i + chunk_size)) for i in range(0, n, chunk_size)]
        rotor_f = client.scatter(system.rotor, broadcast=True)
        act_f = client.scatter(system.actuator, broadcast=True)
        spec_f = client.scatter(spec, broadcast=True)
        futures = [
            client.submit(_chunk, rotor_f, act_f, spec_f, a, b, pure=False) for a, b in bounds
        ]
        parts = client.gather(futures)
    outcomes = "[" + ",".join(p[1:-1] for p in parts if p != "[]") + "]"
    summary, table = _native.uncertainty_summary(
        outcomes, system.actuator._a, spec["report_json"], spec["ranges_toml"]
    )
    _ = Gain  # re-exported type for users of the result
    return UncertaintyResult(json.loads(summary), table)
