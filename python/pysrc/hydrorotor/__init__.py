"""hydrorotor: the electrohydraulic active chamber actuator and the rotor it controls.

Python face of the Rust library (https://…/hydrorotor; the paper's eq. 1–30 and Fig. 6–10 are its
vocabulary). Every call runs the same library function as the CLI command of the same name,
with the same defaults, and returns

- tables as ``dict[str, numpy.ndarray]`` keyed by the CLI's CSV column names
  (``pandas.DataFrame(result)`` turns one into a frame);
- reports as plain dicts with the keys of the CLI's ``--json`` output.

SI units everywhere; frequencies and speeds in Hz where the argument name says ``_hz``.
Bad input raises ``ValueError`` with the CLI's one-line message. Long calls release the GIL, so
threads (and Dask's threaded workers) run them in parallel.

Example::

    import numpy as np, hydrorotor as hr
    act = hr.Actuator.fig6()
    print(act.info()["f_beta_hz"])                      # 110.04 Hz (eq. 21)
    fr = act.bode(np.logspace(-1, 3, 400))             # dict of arrays
    rotor = hr.Rotor.from_file("example")              # the built-in Fig. 9 rotor
    sys = hr.System(rotor, act)
    gain = sys.design(speed_hz=100.0)                  # the paper's constant controller
    ub = sys.unbalance(np.linspace(1, 250, 500), node=2, gain=gain)
    print(sys.margins(100.0, gain)["mimo_disk_margin"])
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _hydrorotor as _native

__version__ = _native.__version__

Table = Dict[str, np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]

__all__ = [
    "Actuator",
    "Rotor",
    "System",
    "Gain",
    "identify",
    "membrane",
    "uncertainty",
    "UncertaintyResult",
]


def _f64(a: Any, name: str) -> np.ndarray:
    try:
        arr = np.ascontiguousarray(np.atleast_1d(np.asarray(a, dtype=np.float64)))
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not an array of numbers ({e})") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {arr.shape}")
    return arr


def _m64(a: Any, name: str) -> np.ndarray:
    try:
        arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not a matrix of numbers ({e})") from None
    if arr.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D array, got shape {arr.shape}")
    return arr


def _parse_csv(text: str) -> Table:
    """CSV text of the library (header, then rows) as a dict of arrays: numeric columns as
    float64, text columns (such as ``whirl``) as str."""
    lines = [l for l in text.splitlines() if l]
    header = lines[0].split(",")
    cells = [l.split(",") for l in lines[1:]]
    out: Table = {}
    for j, name in enumerate(header):
        col = [r[j] for r in cells]
        try:
            out[name] = np.array([float(v) for v in col], dtype=np.float64)
        except ValueError:
            out[name] = np.array(col, dtype=str)
    return out


def _path(p: PathLike) -> str:
    return os.fspath(p)


def _state_space(d: Dict[str, Any]):
    """A ``control.StateSpace`` when python-control is installed, else the dict of arrays."""
    try:
        import control  # type: ignore
    except ImportError:
        return d
    sys = control.ss(
        d["a"],
        d["b"],
        d["c"],
        d["d"],
        d["dt"] if d["dt"] > 0 else 0,
        inputs=d["inputs"],
        outputs=d["outputs"],
        states=d["states"],
    )
    return sys


class Actuator:
    """One actuator axis (servo valve + two chambers, paper §3, Fig. 6 data by default).

    Build it with :meth:`fig6`, :meth:`from_toml` (an ``[actuator]`` TOML file, optionally with a
    ``[nonlinear]`` table for the nonlinear valve) or :meth:`with_fields`.
    """

    def __init__(self, _native_actuator: Any = None):
        self._a = _native_actuator if _native_actuator is not None else _native.Actuator.fig6()

    @classmethod
    def fig6(cls) -> "Actuator":
        """The paper's Fig. 6 data."""
        return cls(_native.Actuator.fig6())

    @classmethod
    def from_toml(cls, path: PathLike) -> "Actuator":
        """Read an actuator file (``[actuator]``, optional ``[nonlinear]``)."""
        return cls(_native.Actuator.from_toml(_path(path)))

    @classmethod
    def with_fields(cls, **fields: float) -> "Actuator":
        """Fig. 6 data with some fields replaced (TOML names, SI): ``c_l_n_per_m=1.7e6``."""
        return cls(_native.Actuator.with_fields(**fields))

    def params(self) -> Dict[str, float]:
        """The parameters (TOML field names, SI units)."""
        return json.loads(self._a.params())

    def to_toml(self) -> str:
        """The parameters as TOML text, loadable by every CLI command."""
        return self._a.to_toml()

    def info(self) -> Dict[str, float]:
        """Derived constants: the keys of ``hydrorotor actuator info --json`` (eq. 10–21)."""
        return json.loads(self._a.info_json())

    def bode(self, freqs_hz: Sequence[float], model: str = "full") -> Table:
        """Frequency response x_L/U_V and ΔP_V/U_V (eq. 16–17): the columns of
        ``actuator bode``. ``model`` is ``"full"`` (eq. 13) or ``"simplified"`` (eq. 14)."""
        return self._a.bode(_f64(freqs_hz, "freqs_hz"), model)

    def state_space(self, model: str = "full", sample_rate_hz: Optional[float] = None):
        """The state space of ``actuator ss``: a ``control.StateSpace`` when python-control is
        installed, else a dict with ``a, b, c, d, dt`` and the signal names."""
        return _state_space(self._a.state_space(model, sample_rate_hz))

    def simulate(
        self,
        input: str,
        *,
        amplitude_v: Optional[float] = None,
        freq_hz: Optional[float] = None,
        f0_hz: Optional[float] = None,
        f1_hz: Optional[float] = None,
        sweep: str = "linear",
        duration_s: Optional[float] = None,
        sample_hz: float = 10000.0,
        seed: int = 1,
        rtol: float = 1e-8,
        model: str = "nonlinear",
        t_s: Optional[Sequence[float]] = None,
        u_v: Optional[Sequence[float]] = None,
    ) -> Table:
        """Time-domain run as ``actuator simulate`` (``input`` step, sine, chirp, noise, or
        ``"samples"`` with arrays ``t_s``, ``u_v``). Returns its columns; the validity report
        (``actuator simulate --report``) is in the attribute ``report`` of the returned dict's
        companion: use :meth:`simulate_with_report` to get both."""
        return self.simulate_with_report(
            input,
            amplitude_v=amplitude_v,
            freq_hz=freq_hz,
            f0_hz=f0_hz,
            f1_hz=f1_hz,
            sweep=sweep,
            duration_s=duration_s,
            sample_hz=sample_hz,
            seed=seed,
            rtol=rtol,
            model=model,
            t_s=t_s,
            u_v=u_v,
        )[0]

    def simulate_with_report(self, input: str, **kw: Any):
        """As :meth:`simulate`, returning ``(table, report)``; ``report`` has the keys of
        ``actuator simulate --report``."""
        for k in ("t_s", "u_v"):
            if kw.get(k) is not None:
                kw[k] = _f64(kw[k], k)
        table, report = self._a.simulate(input, **kw)
        return table, json.loads(report)

    def __repr__(self) -> str:
        return repr(self._a)

    def __reduce__(self):
        return (_actuator_from_toml_str, (self._a.to_toml(),))


def _actuator_from_toml_str(text: str) -> Actuator:
    return Actuator(_native.Actuator.from_toml_str(text))


class Rotor:
    """A rotor model (eq. 22). :meth:`from_file` reads every rotor file form the CLI reads
    (FE, matrix; ``"example"`` and ``"example-full"`` are the built-in Fig. 9 rotor);
    :meth:`from_arrays` takes M, D, G, K and J_L."""

    def __init__(self, _native_rotor: Any):
        self._r = _native_rotor
        self._source: Optional[str] = None

    @classmethod
    def from_file(cls, path: PathLike) -> "Rotor":
        """Read a rotor file, or ``"example"`` / ``"example-full"``."""
        r = cls(_native.Rotor.from_file(_path(path)))
        r._source = _path(path)
        return r

    @classmethod
    def from_arrays(
        cls,
        m: Any,
        d: Any,
        g: Any,
        k: Any,
        j_l: Any,
        unbalance: Optional[Sequence[complex]] = None,
        dof_names: Optional[Sequence[str]] = None,
    ) -> "Rotor":
        """From matrices (SI): M, D, G (gyroscopic per rad/s of spin), K (f×f), J_L (2×f,
        the actuator bearing's translation, eq. 24); unbalance u (kg·m, complex, f entries)."""
        ure = uim = None
        if unbalance is not None:
            u = np.asarray(unbalance, dtype=np.complex128)
            ure, uim = _f64(u.real, "unbalance"), _f64(u.imag, "unbalance")
        return cls(
            _native.Rotor.from_arrays(
                _m64(m, "m"),
                _m64(d, "d"),
                _m64(g, "g"),
                _m64(k, "k"),
                _m64(j_l, "j_l"),
                ure,
                uim,
                list(dof_names) if dof_names is not None else None,
            )
        )

    @property
    def n_dof(self) -> int:
        """Number of generalised coordinates."""
        return self._r.n_dof

    @property
    def dof_names(self) -> List[str]:
        """Coordinate names (``x3``, ``beta3``, ``mode1``, …)."""
        return self._r.dof_names

    def matrices(self, speed_hz: float = 0.0) -> Dict[str, np.ndarray]:
        """M, D(Ω), G, K(Ω), J_L at a speed (bearing tables evaluated there)."""
        return self._r.matrices(speed_hz)

    def modal(self, speed_hz: float = 0.0, modes: int = 10) -> List[Dict[str, Any]]:
        """Damped modes at a speed: the ``modes`` list of ``rotor modal --json``."""
        return json.loads(self._r.modal_json(speed_hz, modes))["modes"]

    def campbell(self, speeds_hz: Sequence[float], modes: int = 6) -> Table:
        """Campbell diagram: the columns of ``rotor campbell`` (``whirl`` as strings). The
        critical speeds are in :meth:`critical_speeds`."""
        return _parse_csv(self._r.campbell(_f64(speeds_hz, "speeds_hz"), modes)[0])

    def critical_speeds(self, speeds_hz: Sequence[float], modes: int = 6) -> List[Dict[str, Any]]:
        """Critical speeds (1× crossings of the tracked modes) over ``speeds_hz``, refined by
        Brent's method on the exact eigenvalues (``speed_hz``; ``grid_speed_hz`` is the grid's
        linear interpolation, ``bracket_hz`` the final bracket), as ``rotor campbell
        --critical-out``."""
        return json.loads(self._r.campbell(_f64(speeds_hz, "speeds_hz"), modes)[1])

    def unbalance(self, node: Union[int, str], speeds_hz: Sequence[float]) -> Table:
        """Unbalance response at a node (or ``"bearing"``): the columns of
        ``rotor unbalance``."""
        return self._r.unbalance(str(node), _f64(speeds_hz, "speeds_hz"))

    def to_matrix_toml(self) -> str:
        """The model as matrix-form TOML."""
        return self._r.to_matrix_toml()

    def __repr__(self) -> str:
        return repr(self._r)

    def __reduce__(self):
        if self._source in ("example", "example-full"):
            return (Rotor.from_file, (self._source,))
        return (_rotor_from_toml_text, (self._r.to_matrix_toml(),))


def _rotor_from_toml_text(text: str) -> Rotor:
    import tempfile

    fd, p = tempfile.mkstemp(suffix=".toml")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        return Rotor(_native.Rotor.from_file(p))
    finally:
        os.unlink(p)


class Gain:
    """A static output-feedback gain K (2×6, u_V = −K y; columns x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx,
    ΔP_Vy). ``toml`` is the gain file text (``system design --out``)."""

    def __init__(self, k: Any, design_speed_hz: Optional[float] = None, toml: Optional[str] = None):
        self.k = _m64(k, "gain")
        self.design_speed_hz = design_speed_hz
        self.toml = toml

    @classmethod
    def load(cls, path: PathLike) -> "Gain":
        """Read a gain file."""
        text = open(_path(path), encoding="utf-8").read()
        k, s = _native.load_gain(_path(path))
        return cls(k, s, text)

    def save(self, path: PathLike) -> None:
        """Write the gain file (atomically: temporary file, then rename)."""
        if self.toml is None:
            rows = ",\n    ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in self.k)
            self.toml = f"gain = [\n    {rows},\n]\n"
        p = _path(path)
        tmp = f"{p}.tmp-{os.getpid()}"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(self.toml)
        os.replace(tmp, p)

    def __array__(self, dtype=None, copy=None):
        return self.k if dtype is None else self.k.astype(dtype)

    def __repr__(self) -> str:
        return f"Gain(design_speed_hz={self.design_speed_hz}, k={self.k.tolist()})"


def _gain(g: Union[None, Gain, Any]) -> Optional[np.ndarray]:
    if g is None:
        return None
    if isinstance(g, Gain):
        return g.k
    if isinstance(g, (str, os.PathLike)):
        return Gain.load(g).k
    return _m64(g, "gain")


class System:
    """The rotor with the active chamber system (eq. 23–30): x and y actuators of the same
    parameters at the rotor's actuator bearing."""

    def __init__(self, rotor: Rotor, actuator: Optional[Actuator] = None):
        self.rotor = rotor
        self.actuator = actuator if actuator is not None else Actuator.fig6()

    @classmethod
    def example(cls, full: bool = False, actuator: Optional[Actuator] = None) -> "System":
        """The built-in rotor of Fig. 9 (two-mode, or its 10-coordinate model)."""
        return cls(Rotor.from_file("example-full" if full else "example"), actuator)

    def modal(self, speed_hz: float, gain: Any = None) -> Table:
        """Eigenvalues at a speed (``system modal``), open loop or closed with ``gain``."""
        return _native.system_modal(self.rotor._r, self.actuator._a, speed_hz, _gain(gain))

    def unbalance(
        self,
        speeds_hz: Sequence[float],
        node: Optional[int] = None,
        coordinate: Optional[int] = None,
        gain: Any = None,
    ) -> Table:
        """Steady unbalance response (``system unbalance``) at a node or a coordinate."""
        return _native.system_unbalance(
            self.rotor._r,
            self.actuator._a,
            _f64(speeds_hz, "speeds_hz"),
            node,
            coordinate,
            _gain(gain),
        )

    def design(
        self,
        speed_hz: float = 100.0,
        weights: Optional[PathLike] = None,
        structure: Optional[str] = None,
        start: Any = None,
    ) -> Gain:
        """Static output-feedback design at a speed (``system design``, LQ cost)."""
        text = _native.system_design(
            self.rotor._r,
            self.actuator._a,
            speed_hz,
            _path(weights) if weights is not None else None,
            structure,
            _gain(start),
        )
        k, s = _native.gain_from_toml(text)
        return Gain(k, s, text)

    def margins(self, speed_hz: float, gain: Any) -> Dict[str, Any]:
        """Gain, phase and disk margins at the valve inputs (``system margins --json``)."""
        g = _gain(gain)
        if g is None:
            raise ValueError("margins: a gain is needed (the loop must be closed)")
        return json.loads(_native.system_margins_json(self.rotor._r, self.actuator._a, g, speed_hz))

    def runup(
        self,
        to_hz: float,
        duration_s: float,
        from_hz: float = 0.0,
        gain: Any = None,
        voltage_limit_v: Optional[float] = None,
        samples_per_rev: int = 16,
        node: Optional[int] = None,
        actuator_model: str = "nonlinear",
    ) -> Table:
        """Run-up time simulation (``system runup``): its columns."""
        return _native.system_runup(
            self.rotor._r,
            self.actuator._a,
            to_hz,
            duration_s,
            from_hz,
            _gain(gain),
            voltage_limit_v,
            samples_per_rev,
            node,
            actuator_model,
        )

    def state_space(
        self,
        speed_hz: float,
        gain: Any = None,
        node: Optional[int] = None,
        sample_rate_hz: Optional[float] = None,
    ):
        """The coupled plant at a speed (``system ss``): a ``control.StateSpace`` when
        python-control is installed, else a dict of arrays and names."""
        return _state_space(
            _native.system_state_space(
                self.rotor._r, self.actuator._a, speed_hz, _gain(gain), node, sample_rate_hz
            )
        )


def identify(
    data: Optional[PathLike] = None,
    frf: Optional[PathLike] = None,
    params: Optional[Actuator] = None,
    **options: Any,
) -> Dict[str, Any]:
    """Fit actuator parameters (``hydrorotor identify``) from a time record CSV (``data``) or a
    measured FRF CSV (``frf``). Options as the CLI's flags in snake_case (``free``,
    ``columns``, ``model``, ``residual``, ``fmin_hz``, ``fmax_hz``, ``starts``, ``zoh_input``,
    ``sample_rate_hz``, ``segment``, ``overlap``, ``window``, ``detrend``,
    ``no_coherence_weighting``). Returns the report (the keys of ``identify --report``) with the
    fitted actuator under ``"actuator"``."""
    toml, report = _native.identify(
        _path(data) if data is not None else None,
        _path(frf) if frf is not None else None,
        params._a if params is not None else None,
        **options,
    )
    rep = json.loads(report)
    rep["actuator"] = _actuator_from_toml_str(toml)
    return rep


def membrane(design: PathLike) -> Dict[str, Any]:
    """Membrane design report (``hydrorotor membrane --design F --json``)."""
    return json.loads(_native.membrane_json(_path(design)))


from ._uncertainty import UncertaintyResult, uncertainty  # noqa: E402
