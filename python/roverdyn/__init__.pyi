# Type stubs of the roverdyn package (PEP 561; `py.typed` beside this file). Units are in the
# docstrings of roverdyn/__init__.py: SI throughout, angles of the tower in degrees.
import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__all__ = ["Modal", "Model", "RoverdynError", "RoverdynWarning", "sweep"]

PathLike = Union[str, "os.PathLike[str]"]
Array = npt.NDArray[np.float64]

class RoverdynError(ValueError): ...
class RoverdynWarning(UserWarning): ...

class Modal(dict[str, Any]):
    def _repr_html_(self) -> str: ...

class Model:
    @classmethod
    def from_toml(cls, path: PathLike) -> "Model": ...
    @classmethod
    def from_dict(cls, tables: Mapping[str, Any]) -> "Model": ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self, path: PathLike) -> None: ...
    @property
    def dof(self) -> list[str]: ...
    @property
    def path(self) -> str: ...
    def get(self, key: str) -> float: ...
    def params(self, pattern: str) -> list[str]: ...
    def parameters(self) -> dict[str, float]: ...
    def with_values(self, values: Mapping[str, float]) -> "Model": ...
    def matrices(
        self, azimuth_deg: Optional[float] = None, elevation_deg: Optional[float] = None
    ) -> dict[str, Array]: ...
    def modal(
        self,
        azimuth_deg: Optional[float] = None,
        elevation_deg: Optional[float] = None,
        azimuth_rate: Optional[float] = None,
    ) -> Modal: ...
    def simulate(
        self,
        duration: float,
        dt: float,
        method: Optional[str] = None,
        initial: Optional[Mapping[str, float]] = None,
        initial_velocity: Optional[Mapping[str, float]] = None,
        road: Optional[str] = None,
        output: Optional[PathLike] = None,
        **options: Any,
    ) -> Any: ...
    def frf(
        self,
        from_: float = 0.1,
        to: float = 100.0,
        points: int = 2000,
        suspension: int = 1,
        azimuth: Optional[float] = None,
        elevation: Optional[float] = None,
    ) -> Tuple[list[str], Array]: ...
    def comfort(
        self,
        road_class: str,
        speed: float,
        correlation: float = 0.0,
        point: Optional[Sequence[float]] = None,
        body: Optional[str] = None,
        frequencies: int = 2000,
        azimuth: Optional[float] = None,
        elevation: Optional[float] = None,
    ) -> dict[str, Any]: ...
    def state_space(
        self,
        azimuth_deg: Optional[float] = None,
        elevation_deg: Optional[float] = None,
        point: Optional[Sequence[float]] = None,
        body: Optional[str] = None,
    ) -> dict[str, Any]: ...
    def check(self, limits: Union[None, PathLike, Mapping[str, Any]] = None) -> dict[str, Any]: ...
    def map(
        self,
        azimuth: Union[Sequence[float], float, None] = None,
        elevation: Union[Sequence[float], float, None] = None,
    ) -> dict[str, Array]: ...
    def limits(
        self, limits: Union[PathLike, Mapping[str, Any], None] = None
    ) -> dict[str, Any]: ...
    def tune(
        self,
        limits: Union[PathLike, Mapping[str, Any], None],
        free: Union[PathLike, Mapping[str, Any]],
    ) -> Tuple[Model, dict[str, Any]]: ...
    def sensitivity(self) -> dict[str, Any]: ...
    def __eq__(self, other: object) -> bool: ...
    def _repr_html_(self) -> str: ...

def sweep(
    path_or_model: Union[PathLike, Model],
    vary: Mapping[str, Union[Sequence[float], float]],
    what: str = "modal",
    shard: Optional[Tuple[int, int]] = None,
    design: str = "grid",
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    jobs: Optional[int] = None,
    road_class: Optional[str] = None,
    speed: Optional[float] = None,
    limits: Union[PathLike, Mapping[str, Any], None] = None,
) -> dict[str, npt.NDArray[Any]]: ...
