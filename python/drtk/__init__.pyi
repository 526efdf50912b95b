"""Type stubs of drtk's Python package (see drtk/__init__.py for the documentation)."""

from typing import Any, Dict, Iterable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
TABLE_II: Tuple[float, float, float]

ArrayLike = Union[Sequence[float], npt.NDArray[np.float64]]
MatrixLike = Union[Sequence[Sequence[float]], npt.NDArray[np.float64]]

class Roots:
    roots: npt.NDArray[np.complex128]
    multiplicity: npt.NDArray[np.int_]
    radius: npt.NDArray[np.float64]
    status: str
    count: int
    spectral_abscissa: Optional[float]
    complete_above: Optional[float]
    @property
    def raw(self) -> Dict[str, Any]: ...
    def all_roots(self) -> npt.NDArray[np.complex128]: ...

class Design:
    raw: Dict[str, Any]
    plant: Dict[str, float]
    wn: float
    zeta: float
    kd: float
    zeta_bar: float
    a: float
    d: float
    h: float
    h_bounds: Sequence[float]
    w_hat: float
    wd_interval: Sequence[float]
    wd: float
    b1: float
    b2: float
    g1: float
    g2: float
    boundary_b2_ends: Sequence[float]
    theorem_applies: bool
    admissibility: Dict[str, Any]
    def __getattr__(self, name: str) -> Any: ...
    def to_dict(self) -> Dict[str, Any]: ...

def roots(
    coefs: MatrixLike,
    delays: ArrayLike,
    region: Optional[Sequence[float]] = ...,
    above: Optional[float] = ...,
) -> Roots: ...
def roots_tds(
    A: Iterable[MatrixLike],
    hA: ArrayLike,
    H: Optional[Iterable[MatrixLike]] = ...,
    hH: Optional[ArrayLike] = ...,
    region: Optional[Sequence[float]] = ...,
    above: Optional[float] = ...,
) -> Roots: ...
def check(
    result: Union[Roots, Dict[str, Any], str],
    coefs: Optional[MatrixLike] = ...,
    delays: Optional[ArrayLike] = ...,
    A: Optional[Iterable[MatrixLike]] = ...,
    hA: Optional[ArrayLike] = ...,
    H: Optional[Iterable[MatrixLike]] = ...,
    hH: Optional[ArrayLike] = ...,
) -> Dict[str, Any]: ...
def roots_structure(
    M: MatrixLike,
    C: MatrixLike,
    K: MatrixLike,
    feedback: Sequence[dict] = ...,
    region: Optional[Sequence[float]] = ...,
    above: Optional[float] = ...,
) -> Roots: ...
def design(
    m: float, c: float, k: float, h: float, wd: float, kd: Optional[float] = ...
) -> Design: ...
def admissible_map(
    m: float,
    c: float,
    k: float,
    h: Union[float, ArrayLike],
    zeta_bar: Union[float, ArrayLike],
    wd: Union[float, ArrayLike],
    floor_factor: float = ...,
    band: Optional[Sequence[float]] = ...,
    max_g1: Optional[float] = ...,
    max_g2: Optional[float] = ...,
    as_frame: bool = ...,
) -> Any: ...
def simulate(
    design: Design,
    scenario: str = ...,
    t_end: float = ...,
    t_on: Optional[float] = ...,
    force: Optional[float] = ...,
    dt: float = ...,
    primary: Optional[Sequence[float]] = ...,
) -> Dict[str, npt.NDArray[np.float64]]: ...
def sensitivity(design: Design) -> Dict[str, npt.NDArray[Any]]: ...
def monte_carlo(
    design: Design,
    errors: Dict[str, float],
    n: int = ...,
    seed: int = ...,
    normal: bool = ...,
) -> Dict[str, Any]: ...
def delay_margin(
    system: Any,
    up_to: float,
    nominal: Optional[float] = ...,
    start: float = ...,
    w_max: Optional[float] = ...,
) -> Dict[str, Any]: ...
def optimise(
    system: Any,
    params: Dict[str, Sequence[float]],
    wd: Optional[float] = ...,
    starts: int = ...,
    seed: int = ...,
    max_evaluations: int = ...,
    tolerance: float = ...,
    sigma_min: float = ...,
) -> Dict[str, Any]: ...
def optimise_controller(
    A: Iterable[Any],
    hA: Optional[Any] = ...,
    B: Optional[Iterable[Any]] = ...,
    hB: Optional[Any] = ...,
    C: Optional[Iterable[Any]] = ...,
    hC: Optional[Any] = ...,
    order: int = ...,
    params: Optional[Dict[str, Sequence[float]]] = ...,
    gain_range: Sequence[float] = ...,
    starts: int = ...,
    seed: int = ...,
    max_evaluations: int = ...,
    tolerance: float = ...,
    sigma_min: float = ...,
) -> Dict[str, Any]: ...
def chart(
    system: Any,
    x: Tuple[str, float, float],
    y: Tuple[str, float, float],
    lines: int = ...,
    raster: int = ...,
    w_max: Optional[float] = ...,
) -> Dict[str, Any]: ...

def hinf(
    A: Optional[Iterable[Any]] = ...,
    hA: Optional[Any] = ...,
    B: Optional[Iterable[Any]] = ...,
    hB: Optional[Any] = ...,
    C: Optional[Iterable[Any]] = ...,
    hC: Optional[Any] = ...,
    D: Optional[Iterable[Any]] = ...,
    hD: Optional[Any] = ...,
    rtol: float = ...,
) -> Dict[str, Any]: ...
def distance_to_instability(
    A: Iterable[Any],
    hA: Optional[Any] = ...,
    weights: Optional[Any] = ...,
    rtol: float = ...,
) -> Dict[str, Any]: ...
def pseudospectral_abscissa(
    A: Iterable[Any],
    hA: Optional[Any] = ...,
    epsilon: float = ...,
    weights: Optional[Any] = ...,
    rtol: float = ...,
) -> Dict[str, Any]: ...
def stability(
    coefs: Any = ...,
    delays: Any = ...,
    A: Optional[Iterable[Any]] = ...,
    hA: Optional[Any] = ...,
    H: Optional[Iterable[Any]] = ...,
    hH: Optional[Any] = ...,
) -> Dict[str, Any]: ...
