"""Type stubs of sphstab (docs/python.md)."""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Progress = Optional[Callable[[int, Optional[int]], Any]]
Report = dict[str, Any]

class Kernel:
    @property
    def name(self) -> str: ...
    @property
    def dim(self) -> int: ...
    @property
    def support(self) -> float: ...
    @property
    def normalisation(self) -> str: ...
    @property
    def normalisation_f64(self) -> float: ...
    @property
    def pieces(self) -> str: ...
    def summary(self) -> Report: ...
    def report(self) -> Report: ...
    def w(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def dw(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def d2w(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...

def kernels(dim: Optional[int] = None) -> list[Report]: ...
def kernel(name: Optional[str] = None, dim: int = 1, *, kernel_file: Optional[str] = None) -> Kernel: ...
def dispersion(
    k: ArrayLike,
    *,
    spacing: float,
    kernel: Optional[str] = None,
    lattice: str = "chain",
    stress: float = 0.0,
    kernel_file: Optional[str] = None,
    form: str = "symmetric",
    density: str = "summation",
    dt: Optional[float] = None,
    integrator: str = "kick-drift-kick",
    viscosity: Optional[float] = None,
    method: Optional[str] = None,
    scheme: str = "sph",
    artificial_stress: Optional[Tuple[float, Optional[int]]] = None,
    potential: Optional[str] = None,
    density_diffusion: Optional[float] = None,
    diffusion_form: str = "antuono",
    transport_velocity: Optional[float] = None,
    smoothing: str = "fixed",
    hourglass: Optional[float] = None,
    constitutive: Optional[str] = None,
    poisson_ratio: Optional[float] = None,
) -> Report: ...
def onset(
    kernel: Optional[str] = None,
    *,
    spacing: Optional[ArrayLike] = None,
    interval: Optional[Tuple[float, float]] = None,
    lattice: str = "chain",
    kernel_file: Optional[str] = None,
) -> Report: ...
def growth_map(
    kernels: Union[str, Sequence[str]],
    *,
    spacing: ArrayLike,
    stress: ArrayLike,
    lattice: str = "chain",
    k_samples: int = 64,
    branch: str = "all",
    progress: Progress = None,
) -> Report: ...
def modes(
    positions: ArrayLike,
    masses: ArrayLike,
    densities: ArrayLike,
    stresses: ArrayLike,
    *,
    kernel: Optional[str] = None,
    h: Union[float, ArrayLike, None] = None,
    sound_speed: float = 1.0,
    scheme: Optional[str] = None,
    top: int = 5,
    path: str = "auto",
    kernel_file: Optional[str] = None,
    progress: Progress = None,
) -> Report: ...
def confirm(kernel: Optional[str] = None, *, spacing: float, **options: Any) -> Report: ...
def simulate(
    scene: Union[str, PathLike[str], Mapping[str, Any]],
    *,
    out: Union[str, PathLike[str], None] = None,
    coarse: bool = False,
    max_steps: Optional[int] = None,
    progress: Progress = None,
) -> Report: ...
def read_snapshot(
    path: Union[str, PathLike[str]],
    fields: Optional[Mapping[str, str]] = None,
    *,
    particles: Optional[str] = None,
) -> Report: ...
