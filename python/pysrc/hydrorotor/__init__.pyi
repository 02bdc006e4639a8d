"""Type stubs of the hydrorotor package (see the module docstring of hydrorotor/__init__.py)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from ._uncertainty import UncertaintyResult as UncertaintyResult

Table = Dict[str, np.ndarray]
_Path = Union[str, PathLike[str]]
_GainLike = Union[None, "Gain", _Path, np.ndarray, Sequence[Sequence[float]]]

__version__: str

class Actuator:
    @classmethod
    def fig6(cls) -> Actuator: ...
    @classmethod
    def from_toml(cls, path: _Path) -> Actuator: ...
    @classmethod
    def with_fields(cls, **fields: float) -> Actuator: ...
    def params(self) -> Dict[str, float]: ...
    def to_toml(self) -> str: ...
    def info(self) -> Dict[str, float]: ...
    def bode(self, freqs_hz: Sequence[float], model: str = ...) -> Table: ...
    def state_space(self, model: str = ..., sample_rate_hz: Optional[float] = ...) -> Any: ...
    def simulate(
        self,
        input: str,
        *,
        amplitude_v: Optional[float] = ...,
        freq_hz: Optional[float] = ...,
        f0_hz: Optional[float] = ...,
        f1_hz: Optional[float] = ...,
        sweep: str = ...,
        duration_s: Optional[float] = ...,
        sample_hz: float = ...,
        seed: int = ...,
        rtol: float = ...,
        model: str = ...,
        t_s: Optional[Sequence[float]] = ...,
        u_v: Optional[Sequence[float]] = ...,
    ) -> Table: ...
    def simulate_with_report(self, input: str, **kw: Any) -> tuple[Table, Dict[str, Any]]: ...

class Rotor:
    @classmethod
    def from_file(cls, path: _Path) -> Rotor: ...
    @classmethod
    def from_arrays(
        cls,
        m: Any,
        d: Any,
        g: Any,
        k: Any,
        j_l: Any,
        unbalance: Optional[Sequence[complex]] = ...,
        dof_names: Optional[Sequence[str]] = ...,
    ) -> Rotor: ...
    @property
    def n_dof(self) -> int: ...
    @property
    def dof_names(self) -> List[str]: ...
    def matrices(self, speed_hz: float = ...) -> Dict[str, np.ndarray]: ...
    def modal(self, speed_hz: float = ..., modes: int = ...) -> List[Dict[str, Any]]: ...
    def campbell(self, speeds_hz: Sequence[float], modes: int = ...) -> Table: ...
    def critical_speeds(self, speeds_hz: Sequence[float], modes: int = ...) -> List[Dict[str, Any]]: ...
    def unbalance(self, node: Union[int, str], speeds_hz: Sequence[float]) -> Table: ...
    def to_matrix_toml(self) -> str: ...

class Gain:
    k: np.ndarray
    design_speed_hz: Optional[float]
    toml: Optional[str]
    def __init__(self, k: Any, design_speed_hz: Optional[float] = ..., toml: Optional[str] = ...) -> None: ...
    @classmethod
    def load(cls, path: _Path) -> Gain: ...
    def save(self, path: _Path) -> None: ...

class System:
    rotor: Rotor
    actuator: Actuator
    def __init__(self, rotor: Rotor, actuator: Optional[Actuator] = ...) -> None: ...
    @classmethod
    def example(cls, full: bool = ..., actuator: Optional[Actuator] = ...) -> System: ...
    def modal(self, speed_hz: float, gain: _GainLike = ...) -> Table: ...
    def unbalance(
        self,
        speeds_hz: Sequence[float],
        node: Optional[int] = ...,
        coordinate: Optional[int] = ...,
        gain: _GainLike = ...,
    ) -> Table: ...
    def design(
        self,
        speed_hz: float = ...,
        weights: Optional[_Path] = ...,
        structure: Optional[str] = ...,
        start: _GainLike = ...,
    ) -> Gain: ...
    def margins(self, speed_hz: float, gain: _GainLike) -> Dict[str, Any]: ...
    def runup(
        self,
        to_hz: float,
        duration_s: float,
        from_hz: float = ...,
        gain: _GainLike = ...,
        voltage_limit_v: Optional[float] = ...,
        samples_per_rev: int = ...,
        node: Optional[int] = ...,
        actuator_model: str = ...,
    ) -> Table: ...
    def state_space(
        self,
        speed_hz: float,
        gain: _GainLike = ...,
        node: Optional[int] = ...,
        sample_rate_hz: Optional[float] = ...,
    ) -> Any: ...

def identify(
    data: Optional[_Path] = ...,
    frf: Optional[_Path] = ...,
    params: Optional[Actuator] = ...,
    **options: Any,
) -> Dict[str, Any]: ...
def membrane(design: _Path) -> Dict[str, Any]: ...
def uncertainty(
    system: System,
    speeds_hz: Sequence[float],
    *,
    gain: _GainLike = ...,
    report: Any = ...,
    ranges: Any = ...,
    samples: int = ...,
    seed: int = ...,
    margin_speeds_hz: Optional[Sequence[float]] = ...,
    node: Optional[int] = ...,
    client: Any = ...,
    chunk_size: Optional[int] = ...,
) -> UncertaintyResult: ...
