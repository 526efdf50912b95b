"""drtk from Python: certified characteristic roots of quasipolynomials and matrix time-delay
systems, the delayed resonator's design, admissible maps, sensitivity and simulation.

A thin layer over drtk's Rust library (the extension ``drtk._drtk``): numbers in, numpy arrays
out, the same numbers as the command line's ``--json`` output to the last bit.

>>> import drtk
>>> r = drtk.roots([[0.0, 1.0], [1.0, 0.0]], [0.0, 1.0], region=(-10, 2, 0, 30))  # s + e^-s
>>> r.status, r.count
('verified', 5)
"""

from __future__ import annotations

import json
import math
from typing import Any, Dict, Iterable, Optional, Sequence

import numpy as np

from . import _drtk

__all__ = [
    "Roots",
    "Design",
    "roots",
    "roots_tds",
    "roots_structure",
    "check",
    "design",
    "design_law",
    "admissible_map",
    "simulate",
    "TABLE_II",
    "sensitivity",
    "monte_carlo",
    "delay_margin",
    "chart",
    "hinf",
    "distance_to_instability",
    "pseudospectral_abscissa",
    "stability",
    "optimise",
    "optimise_controller",
]
__version__ = _drtk.__version__

#: The paper's primary structure, Table II: ``(m, c, k)`` in kg, N s/m, N/m (``data/paper.toml``);
#: the default of the absorber scenarios.
TABLE_II = (2.793, 4.325, 763.8)


def _region(region: Optional[Sequence[float]]) -> Optional[list]:
    if region is None:
        return None
    r = [float(x) for x in region]
    if len(r) != 4:
        raise ValueError(f"region: expected (re_min, re_max, im_min, im_max), got {len(r)} numbers")
    return r


def _vector(name: str, v: Any) -> list:
    """A 1-D sequence of floats (list, tuple or array)."""
    if isinstance(v, (list, tuple)):
        try:
            return [float(x) for x in v]
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}: entries must be numbers ({e})") from None
    return [float(x) for x in np.ravel(np.asarray(v, dtype=float))]


def _qp_input(coefs: Any, delays: Any) -> tuple:
    """A quasipolynomial's rows and delays as lists, of equal lengths."""
    rows = _matrix_rows("coefs", coefs)
    d = _vector("delays", delays)
    if len(d) != len(rows):
        raise ValueError(f"coefs has {len(rows)} rows but delays has {len(d)} entries")
    return rows, d


def _tds_input(A: Any, hA: Any, H: Any, hH: Any) -> tuple:
    """A matrix system's lists in tdcpy's layout (``H``, ``hH`` may be None)."""
    a = [_matrix_rows(f"A[{i}]", m) for i, m in enumerate(A)]
    ha = [float(x) for x in np.ravel(np.asarray(hA, dtype=float))]
    h = None if H is None else [_matrix_rows(f"H[{i}]", m) for i, m in enumerate(H)]
    hh = None if hH is None else [float(x) for x in np.ravel(np.asarray(hH, dtype=float))]
    return a, ha, h, hh


def _matrix_rows(name: str, a: Any) -> list:
    """A 2-D array of floats as a list of equal rows, or ValueError naming ``name``."""
    rows = [list(r) for r in a] if not isinstance(a, np.ndarray) else a.tolist()
    if not rows:
        raise ValueError(f"{name}: no rows")
    widths = {len(r) if isinstance(r, (list, tuple)) else -1 for r in rows}
    if -1 in widths:
        raise ValueError(f"{name}: expected a 2-D array (a list of rows)")
    if len(widths) != 1:
        raise ValueError(f"{name}: ragged rows of lengths {[len(r) for r in rows]}")
    try:
        return [[float(x) for x in r] for r in rows]
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: entries must be numbers ({e})") from None


class Roots:
    """Roots in the upper half-plane (and on the real axis), as ``drtk roots`` reports them.

    Attributes: ``roots`` (complex ndarray), ``multiplicity`` (int ndarray), ``radius`` (certified
    enclosure radii, NaN for a root no enclosure was proved for), ``status`` (``"verified"``,
    ``"count_mismatch"``, ``"not_converged"``, ``"unenclosed"``), ``count`` (the certified number of roots in the verification region,
    conjugates included), ``raw`` (the whole JSON object of ``drtk roots --json``).
    """

    def __init__(self, out: tuple):
        text, status, count, abscissa, above, re, im, multiplicity, radius, listed = out
        self._text = text
        self._raw: Optional[Dict[str, Any]] = None
        self._listed_conjugates = listed
        roots = np.empty(len(re), dtype=complex)
        roots.real = re
        roots.imag = im
        self.roots = roots
        self.multiplicity = np.array(multiplicity, dtype=int)
        self.radius = np.array(radius, dtype=float)
        self.status: str = status
        self.count: int = count
        self.spectral_abscissa: Optional[float] = abscissa
        self.complete_above: Optional[float] = above

    @property
    def raw(self) -> Dict[str, Any]:
        """The whole JSON object of ``drtk roots --json`` (parsed on first use)."""
        if self._raw is None:
            self._raw = json.loads(self._text)
        return self._raw

    def all_roots(self) -> np.ndarray:
        """Every root with the conjugates of the non-real ones, in the command line's order (the
        upper half first, then the conjugates it lists when the region starts at ``Im s = 0``;
        the rightmost search lists none, so they are added here)."""
        if self._listed_conjugates:
            return np.array([complex(r["re"], r["im"]) for r in self.raw["roots"]], dtype=complex)
        upper = self.roots
        return np.concatenate([upper, np.conj(upper[upper.imag > 0])])

    def __repr__(self) -> str:
        return f"Roots(status={self.status!r}, count={self.count}, {len(self.roots)} in the upper half-plane)"


class Design:
    """A DR design: every field of ``drtk design --json`` as an attribute (``g1``, ``g2``, ``kd``,
    ``h``, ``wd``, ``w_hat``, ``b1``, ``b2``, ``plant``, ``admissibility``, ...)."""

    def __init__(self, raw: Dict[str, Any]):
        self.raw = raw

    def __getattr__(self, name: str) -> Any:
        try:
            return self.raw[name]
        except KeyError:
            raise AttributeError(name) from None

    def to_dict(self) -> Dict[str, Any]:
        """The JSON object of ``drtk design --json``."""
        return dict(self.raw)

    def __repr__(self) -> str:
        return f"Design(wd={self.wd}, h={self.h}, g1={self.g1!r}, g2={self.g2!r}, kd={self.kd!r})"


def roots(
    coefs: Any,
    delays: Any,
    region: Optional[Sequence[float]] = None,
    above: Optional[float] = None,
) -> Roots:
    """Certified roots of ``q(s) = sum_i P_i(s) exp(-delays[i] s)`` in qpmr's layout: row ``i`` of
    ``coefs`` holds the ascending coefficients of ``P_i``.

    ``region = (re_min, re_max, im_min, im_max)``: the roots in it; ``above = sigma``: every root
    with ``Re s >= sigma``; neither: the rightmost roots. The count is verified by the argument
    principle with certified steps (``status == "verified"``).
    """
    rows, d = _qp_input(coefs, delays)
    return Roots(_drtk.roots_json(rows, d, _region(region), above))


def roots_tds(
    A: Iterable[Any],
    hA: Any,
    H: Optional[Iterable[Any]] = None,
    hH: Optional[Any] = None,
    region: Optional[Sequence[float]] = None,
    above: Optional[float] = None,
) -> Roots:
    """Certified roots of ``x'(t) + sum_k H_k x'(t - hH_k) = sum_i A_i x(t - hA_i)`` in tdcpy's
    layout (lists of 2-D arrays and their delays): ``det M(s)`` without expansion."""
    return Roots(_drtk.roots_tds_json(*_tds_input(A, hA, H, hH), _region(region), above))


def _io_system(A, hA, B, hB, C, hC, D, hD) -> dict:
    """The JSON form of an input-output system (``drtk hinf``'s file) from arrays."""
    out: dict = {}
    for name, mats, hname, delays in [
        ("A", A, "hA", hA),
        ("B", B, "hB", hB),
        ("C", C, "hC", hC),
        ("D", D, "hD", hD),
    ]:
        if mats is None:
            if delays is not None:
                raise ValueError(f"{hname} given without {name}")
            continue
        if isinstance(mats, np.ndarray) and mats.ndim == 2:
            mats = [mats]
        rows = [_matrix_rows(f"{name}[{k}]", x) for k, x in enumerate(mats)]
        out[name] = rows
        if delays is not None:
            out[hname] = _vector(hname, delays)
    return out


def hinf(
    A: Optional[Iterable[Any]] = None,
    hA: Optional[Any] = None,
    B: Optional[Iterable[Any]] = None,
    hB: Optional[Any] = None,
    C: Optional[Iterable[Any]] = None,
    hC: Optional[Any] = None,
    D: Optional[Iterable[Any]] = None,
    hD: Optional[Any] = None,
    rtol: float = 1e-9,
    *,
    E: Optional[Any] = None,
    H: Optional[Iterable[Any]] = None,
    hH: Optional[Any] = None,
) -> Dict[str, Any]:
    """The H-infinity norm of ``x' = sum A_i x(t - hA_i) + sum B_j u(t - hB_j)``, ``y = sum C_k
    x(t - hC_k) + sum D_l u(t - hD_l)`` (TDS-CONTROL's layout; lists of matrices, delays 0 where
    not given), certified as ``drtk hinf``: ``{"norm", "frequency", "lower", "upper", "strong",
    "strong_upper", "feedthrough", "stability", "evaluations", "status"}``. An unstable system
    has ``norm`` infinite and ``status`` ``"unstable"``. ``E`` (``E x' = ...``, possibly singular
    as ``[E11 0; 0 0]``: a delay-differential-algebraic system) and neutral terms ``H``, ``hH``
    (``+ sum H_k x'(t - hH_k)`` on the left) belong to the state equation (theory 17.9).
    """
    system = _io_system(A, hA, B, hB, C, hC, D, hD)
    if E is not None:
        if A is None:
            raise ValueError("E given without A")
        system["E"] = _matrix_rows("E", E)
    if H is not None:
        if isinstance(H, np.ndarray) and H.ndim == 2:
            H = [H]
        system["H"] = [_matrix_rows(f"H[{k}]", x) for k, x in enumerate(H)]
        if hH is not None:
            system["hH"] = _vector("hH", hH)
    elif hH is not None:
        raise ValueError("hH given without H")
    out = json.loads(_drtk.hinf_json(json.dumps(system), float(rtol), False))
    if out.get("status") == "unstable":
        return {"norm": float("inf"), "status": "unstable", "stability": out["stability"]}
    return out["hinf"]


def _state_equation(A: Iterable[Any], hA: Optional[Any], weights: Optional[Any]) -> Any:
    """The state equation ``x' = sum A_i x(t - hA_i)`` as an input-output file (with a zero
    input and output, which the distance and the pseudospectrum do not use) and the weights."""
    system = _io_system(A, hA, None, None, None, None, None, None)
    n = len(system["A"][0])
    system["B"] = [[[0.0] for _ in range(n)]]
    system["C"] = [[[0.0] * n]]
    return system, None if weights is None else _vector("weights", weights)


def distance_to_instability(
    A: Iterable[Any],
    hA: Optional[Any] = None,
    weights: Optional[Any] = None,
    rtol: float = 1e-9,
) -> Dict[str, Any]:
    """The distance to instability of ``x' = sum A_i x(t - hA_i)``: ``min_w sigma_min(i w I -
    A(i w)) / sum_i weights_i`` (weights on the ``A_i``, default 1 each), certified as ``drtk
    hinf --distance``: ``{"distance", "frequency", "lower", "upper", "stability", "evaluations",
    "status"}``; 0 with ``status`` ``"unstable"`` for an unstable system.
    """
    system, w = _state_equation(A, hA, weights)
    out = json.loads(_drtk.hinf_json(json.dumps(system), float(rtol), True, w))
    if out.get("status") == "unstable":
        return {"distance": 0.0, "status": "unstable", "stability": out["stability"]}
    return out["distance"]


def pseudospectral_abscissa(
    A: Iterable[Any],
    hA: Optional[Any] = None,
    epsilon: float = 0.1,
    weights: Optional[Any] = None,
    rtol: float = 1e-9,
) -> Dict[str, Any]:
    """The ``epsilon``-pseudospectral abscissa of ``x' = sum A_i x(t - hA_i)``: the rightmost
    real part that perturbations ``||dA_i|| <= epsilon weights_i`` (default 1 each) can give a
    root, bracketed with proof as ``drtk hinf --pseudospectral``: ``{"epsilon", "abscissa",
    "frequency", "upper", "spectral_abscissa", "evaluations", "status"}`` (``abscissa`` a real
    part that holds a point of the set, ``upper`` one that nothing passes).
    """
    system, w = _state_equation(A, hA, weights)
    return json.loads(
        _drtk.pseudospectral_json(json.dumps(system), float(epsilon), float(rtol), w)
    )


def stability(
    coefs: Any = None,
    delays: Any = None,
    A: Optional[Iterable[Any]] = None,
    hA: Optional[Any] = None,
    H: Optional[Iterable[Any]] = None,
    hH: Optional[Any] = None,
) -> Dict[str, Any]:
    """Stable, strongly stable, stable only for exact delays, or unstable (``drtk stability``)
    for a quasipolynomial (``coefs``, ``delays`` in qpmr's layout, as :func:`roots`) or a matrix
    system (``A``, ``hA``, ``H``, ``hH``, as :func:`roots_tds`): ``{"verdict", "kind",
    "spectral_abscissa", "floor", "status", "strong_abscissa", "strong_exact", "exact_chains",
    "gamma_0"}``.
    """
    if coefs is not None:
        if A is not None:
            raise ValueError("give coefs and delays, or A and hA, not both")
        rows, d = _qp_input(coefs, delays)
        return json.loads(_drtk.stability_json(coefs=rows, delays=d))
    if A is None or hA is None:
        raise ValueError("give coefs and delays, or A and hA")
    a, ha, h, hh = _tds_input(A, hA, H, hH)
    return json.loads(_drtk.stability_json(a=a, ha=ha, h=h, hh=hh))


def check(
    result: Any,
    coefs: Any = None,
    delays: Any = None,
    A: Optional[Iterable[Any]] = None,
    hA: Optional[Any] = None,
    H: Optional[Iterable[Any]] = None,
    hH: Optional[Any] = None,
) -> Dict[str, Any]:
    """Re-prove a saved result of :func:`roots` (``coefs``, ``delays``) or :func:`roots_tds`
    (``A``, ``hA``, ``H``, ``hH``) from the same input, without the root finder: every enclosure,
    their disjointness and the count on the verification region's contour (``drtk check``).

    ``result``: a :class:`Roots`, its ``raw`` dict or the JSON text. Returns ``{"status":
    "proved" | "not_proved", "counted", "claimed", "failures"}``.
    """
    if isinstance(result, Roots):
        text = result._text
    elif isinstance(result, dict):
        text = json.dumps(result)
    else:
        text = str(result)
    if coefs is not None:
        if A is not None:
            raise ValueError("give coefs and delays, or A and hA, not both")
        return json.loads(_drtk.check_json(text, *_qp_input(coefs, delays)))
    if A is None or hA is None:
        raise ValueError("give the input: coefs and delays, or A and hA")
    return json.loads(_drtk.check_tds_json(text, *_tds_input(A, hA, H, hH)))


def roots_structure(
    M: Any,
    C: Any,
    K: Any,
    feedback: Sequence[dict] = (),
    region: Optional[Sequence[float]] = None,
    above: Optional[float] = None,
) -> Roots:
    """Certified roots of ``M q'' + C q' + K q = -sum_j (P_j q(t - tau_j) + V_j q'(t - tau_j))``,
    ``feedback`` a list of ``{"delay": tau, "position": P, "velocity": V}`` (2-D arrays, each
    optional). A structure whose damping follows its undamped modes goes through them (up to
    1,000 degrees of freedom, ``raw["method"] == "second-order-modal"``), any other through the
    first-order determinant (up to 100)."""
    terms = []
    for j, f in enumerate(feedback):
        term = {"delay": float(f["delay"])}
        for key in ("position", "velocity"):
            if f.get(key) is not None:
                term[key] = _matrix_rows(f"feedback[{j}].{key}", f[key])
        terms.append(term)
    return Roots(
        _drtk.roots_mechanical_json(
            _matrix_rows("M", M),
            _matrix_rows("C", C),
            _matrix_rows("K", K),
            json.dumps(terms),
            _region(region),
            above,
        )
    )


def design(m: float, c: float, k: float, h: float, wd: float, kd: Optional[float] = None) -> Design:
    """The paper's tuning algorithm for the plant ``(m, c, k)``, delay ``h`` and frequency ``wd``;
    ``kd`` the virtual damping (default: the minimal ``(1 - 2 zeta) m wn``)."""
    return Design(json.loads(_drtk.design_json(m, c, k, h, wd, kd)))


def design_law(
    m: float,
    c: float,
    k: float,
    wd: float,
    law: str,
    window: Optional[float] = None,
    branches: int = 5,
) -> dict:
    """A DR with the acceleration law (``law="acceleration"``, ``u = g x''(t - tau)``) or the
    distributed-delay law (``law="distributed"``, averaging ``window`` seconds), tuned on every
    delay branch and certified by its roots (``docs/theory.md`` section 14): the object of
    ``drtk design --law ... --json`` (``law``, ``status``, ``strongly_stable``,
    ``min_frequency``, ``branches``, ...)."""
    return json.loads(_drtk.design_law_json(m, c, k, wd, law, window, branches))


def _axis(name: str, v: Any) -> list:
    a = np.atleast_1d(np.asarray(v, dtype=float))
    if a.ndim != 1:
        raise ValueError(f"{name}: expected a number or a 1-D array")
    return [float(x) for x in a]


def admissible_map(
    m: float,
    c: float,
    k: float,
    h: Any,
    zeta_bar: Any,
    wd: Any,
    floor_factor: float = 5.0,
    band: Optional[Sequence[float]] = None,
    max_g1: Optional[float] = None,
    max_g2: Optional[float] = None,
    as_frame: bool = True,
):
    """The admissible map over the grid ``h x zeta_bar x wd`` (each a number or a 1-D array):
    one entry per point, the columns of ``drtk map``'s CSV, as a pandas DataFrame when pandas is
    installed (and ``as_frame``), else a dict of numpy arrays. Ctrl-C interrupts it."""
    b = None if band is None else [float(x) for x in band]
    points = json.loads(
        _drtk.admissible_map_json(
            m, c, k, _axis("h", h), _axis("zeta_bar", zeta_bar), _axis("wd", wd),
            floor_factor, b, max_g1, max_g2,
        )
    )
    columns: Dict[str, Any] = {}
    if points:
        for key in points[0]:
            vals = [p[key] for p in points]
            if all(isinstance(x, bool) for x in vals):
                columns[key] = np.array(vals, dtype=bool)
            elif all(isinstance(x, (int, float)) or x is None for x in vals) and not all(
                isinstance(x, bool) for x in vals
            ):
                columns[key] = np.array([math.nan if x is None else x for x in vals], dtype=float)
            else:
                columns[key] = np.array(vals, dtype=object)
    if as_frame:
        try:
            import pandas as pd  # noqa: F401
        except ImportError:
            return columns
        return pd.DataFrame(columns)
    return columns


def _design_text(d: Design) -> str:
    if not isinstance(d, Design):
        raise ValueError("design: expected a drtk.Design (from drtk.design)")
    return json.dumps(d.raw)


def simulate(
    design: Design,
    scenario: str = "sdof",
    t_end: float = 20.0,
    t_on: Optional[float] = None,
    force: Optional[float] = None,
    dt: float = 1e-4,
    primary: Optional[Sequence[float]] = None,
) -> Dict[str, np.ndarray]:
    """The paper's experiments, simulated (RK4, step ``dt``, which must divide the delay):
    ``"sdof"`` (a step ``force``, default 5 N, until ``t_on``, default 3 s, then the DR),
    ``"absorber"`` (the DR cart on the primary ``(m, c, k)``, default :data:`TABLE_II`, driven
    by ``force sin(wd t)``, default 4 N, the DR on at ``t_on``, default 5 s), ``"passive"`` (the
    same with the passive absorber throughout) or ``"primary"`` (the primary alone). Returns
    ``t``, the state columns (``x, v`` or ``xp, vp, xa, va``), the force ``f`` and the control
    force ``u`` (not for ``"primary"``), as ``drtk simulate`` writes them."""
    sdof = scenario == "sdof"
    t_on = (3.0 if sdof else 5.0) if t_on is None else t_on
    force = (5.0 if sdof else 4.0) if force is None else force
    p = tuple(float(x) for x in (TABLE_II if primary is None else primary))
    columns, data = _drtk.simulate_rows(_design_text(design), scenario, t_end, t_on, force, dt, p)
    rows = np.frombuffer(data, dtype=np.float64).reshape(-1, len(columns))
    return {name: rows[:, i].copy() for i, name in enumerate(columns)}


def sensitivity(design: Design) -> Dict[str, np.ndarray]:
    """First-order sensitivity of the designed root ``i wd`` to each loop parameter: columns
    ``parameter``, ``value``, ``d_re``, ``d_im``, ``d_re_per_percent``, ``d_im_per_percent``."""
    rows = json.loads(_drtk.sensitivity_json(_design_text(design)))
    return {key: np.array([r[key] for r in rows]) for key in rows[0]} if rows else {}


def monte_carlo(
    design: Design,
    errors: Dict[str, float],
    n: int = 1000,
    seed: int = 1,
    normal: bool = False,
) -> Dict[str, Any]:
    """A Monte Carlo batch of the design under parameter errors: ``errors`` maps ``m``, ``c``,
    ``k``, ``h``, ``g1``, ``g2``, ``kd`` to a percentage (uniform half-width, or the standard
    deviation with ``normal``). Returns the summary (quantiles of the growth rate, frequency,
    decay margin, probability of growth), the per-sample records under ``sample`` and the drawn
    relative errors as an ``(n, len(errors))`` array under ``errors``."""
    pairs = [(str(k), float(v)) for k, v in errors.items()]
    r = json.loads(_drtk.monte_carlo_json(_design_text(design), pairs, int(n), int(seed), normal))
    r["errors"] = np.array([s["errors"] for s in r["sample"]], dtype=float)
    return r


def _lists(system: Any) -> tuple:
    """What a system function returned, as plain lists, and whether it is a matrix system: a
    quasipolynomial is ``(coefs, delays)`` (qpmr's layout, as ``roots``) or a dict with those
    keys, a matrix system a dict with ``A``, ``hA`` and optionally ``H``, ``hH`` (as
    ``roots_tds``)."""
    if isinstance(system, dict) and "A" in system:
        a = [_matrix_rows(f"A[{i}]", m) for i, m in enumerate(system["A"])]
        ha = [float(x) for x in np.ravel(np.asarray(system["hA"], dtype=float))]
        H = system.get("H")
        h = None if H is None else [_matrix_rows(f"H[{i}]", m) for i, m in enumerate(H)]
        hH = system.get("hH")
        hh = None if hH is None else [float(x) for x in np.ravel(np.asarray(hH, dtype=float))]
        return (a, ha, h, hh), True
    if isinstance(system, dict):
        coefs, delays = system["coefs"], system["delays"]
    else:
        coefs, delays = system
    rows = _matrix_rows("coefs", coefs)
    d = _vector("delays", delays)
    if len(d) != len(rows):
        raise ValueError(f"coefs has {len(rows)} rows but delays has {len(d)} entries")
    return (rows, d), False


def _family(system: Any, at: Sequence[float]) -> tuple:
    """The callable the extension calls (parameter values in, plain lists out) and whether it
    returns matrix systems, decided by one call at ``at``."""
    matrix = _lists(system(*at))[1]

    def f(p: list) -> tuple:
        lists, is_matrix = _lists(system(*p))
        if is_matrix != matrix:
            raise ValueError("the system function must return the same kind of system everywhere")
        return lists

    return f, matrix


def delay_margin(
    system: Any,
    up_to: float,
    nominal: Optional[float] = None,
    start: float = 0.0,
    w_max: Optional[float] = None,
) -> Dict[str, Any]:
    """Every crossing of the imaginary axis of ``system(t)`` for ``t`` in ``[start, up_to]``
    (``system`` returns a quasipolynomial ``(coefs, delays)`` or a matrix system ``{"A": ...,
    "hA": ...}`` at each ``t``: a delay, a gain, any parameter), the intervals between crossings
    with certified right-half-plane counts, and the margin: the first loss of stability above
    ``nominal`` (default ``start``). The same object as ``drtk margin --json``; ``status ==
    "verified"`` is the proof that no crossing was missed (docs/theory.md section 15.3).

    >>> m = drtk.delay_margin(lambda t: ([[1, 1], [2, 0]], [0, t]), up_to=5)  # s + 1 + 2 e^{-t s}
    >>> round(m["margin"], 12), m["status"]
    (1.209199576156, 'verified')
    """
    nominal = start if nominal is None else nominal
    f, matrix = _family(system, [nominal])
    return json.loads(
        _drtk.delay_margin_json(f, matrix, float(start), float(up_to), float(nominal), w_max)
    )


def _parameters(params: Dict[str, Sequence[float]]) -> list:
    """``{name: (lo, hi)}`` or ``{name: (lo, hi, start)}`` as the extension's tuples."""
    out = []
    for name, r in params.items():
        r = [float(v) for v in r]
        if len(r) not in (2, 3):
            raise ValueError(f"params[{name!r}]: expected (lo, hi) or (lo, hi, start)")
        out.append((str(name), r[0], r[1], r[2] if len(r) == 3 else None))
    return out


def optimise(
    system: Any,
    params: Dict[str, Sequence[float]],
    wd: Optional[float] = None,
    starts: int = 4,
    seed: int = 1,
    max_evaluations: int = 4000,
    tolerance: float = 1e-6,
    sigma_min: float = -1e4,
) -> Dict[str, Any]:
    """Minimises the spectral abscissa of ``system(*p)`` (a quasipolynomial ``(coefs, delays)``
    or a matrix system ``{"A": ..., "hA": ...}``) over the box ``params = {name: (lo, hi[,
    start])}`` (in order: the arguments of ``system``) or, with ``wd``, its decay margin (the
    largest real part other than the pair at ``+-i wd``, which the family must keep). Every
    accepted iterate's value comes from a verified spectrum; the same object as ``drtk optimise
    --json`` without the file's fields: ``status``, ``parameters``, ``value``, ``active``,
    ``evaluation``, ``starts`` (docs/theory.md section 18).

    >>> o = drtk.optimise(lambda b: ([[0, 1], [b, 0]], [0, 1]), {"b": (-3, 1)})  # s + b e^{-s}
    >>> round(o["value"], 6), round(o["parameters"][0], 6)
    (-1.0, 0.367879)
    """
    names = _parameters(params)
    at = [p[3] if p[3] is not None else 0.5 * (p[1] + p[2]) for p in names]
    f, matrix = _family(system, at)
    return json.loads(
        _drtk.optimise_json(
            f, matrix, names, None if wd is None else float(wd), int(starts), int(seed),
            int(max_evaluations), float(tolerance), float(sigma_min),
        )
    )


def optimise_controller(
    A: Iterable[Any],
    hA: Optional[Any] = None,
    B: Optional[Iterable[Any]] = None,
    hB: Optional[Any] = None,
    C: Optional[Iterable[Any]] = None,
    hC: Optional[Any] = None,
    order: int = 0,
    params: Optional[Dict[str, Sequence[float]]] = None,
    gain_range: Sequence[float] = (-10.0, 10.0),
    starts: int = 4,
    seed: int = 1,
    max_evaluations: int = 4000,
    tolerance: float = 1e-6,
    sigma_min: float = -1e4,
) -> Dict[str, Any]:
    """The controller of order ``order`` for ``x' = sum A_i x(t - hA_i) + sum B_j u(t -
    hB_j)``, ``y = sum C_k x(t - hC_k)`` minimising the closed loop's spectral abscissa: ``u =
    K y`` for order 0, else ``K = [[Dc, Cc], [Bc, Ac]]`` of ``xc' = Ac xc + Bc y``, ``u = Cc xc +
    Dc y``. Over ``params = {"K[i,j]": (lo, hi[, start])}`` (the other entries 0) or, without,
    every entry in ``gain_range`` from 0. As ``drtk optimise --order --json``: ``K``, ``order``
    and the search (``value``, ``active``, ``status``, ...)."""
    system = _io_system(A, hA, B, hB, C, hC, None, None)
    lo, hi = (float(v) for v in gain_range)
    return json.loads(
        _drtk.optimise_controller_json(
            json.dumps(system), int(order), _parameters(params or {}), (lo, hi), int(starts),
            int(seed), int(max_evaluations), float(tolerance), float(sigma_min),
        )
    )


def chart(
    system: Any,
    x: tuple,
    y: tuple,
    lines: int = 6,
    raster: int = 240,
    w_max: Optional[float] = None,
) -> Dict[str, Any]:
    """The stability chart of ``system(x, y)`` over the box ``x = (name, lo, hi)``, ``y = (name,
    lo, hi)``: every curve where a root crosses the imaginary axis (points with ``w`` and the
    gradient of the crossing root's real part), the regions with certified right-half-plane
    counts and the checks between them. The same object as ``drtk chart --json``, with the
    raster under ``cells``: a ``(raster, raster)`` array of region numbers, row ``j`` at ``y``
    and column ``i`` at ``x`` (-1 on a curve). Only ``status == "verified"`` is a proof
    (docs/theory.md section 15.5)."""
    (xn, x0, x1), (yn, y0, y1) = x, y
    f, matrix = _family(system, [float(x0), float(y0)])
    text, cells = _drtk.chart_json(
        f, matrix, (str(xn), float(x0), float(x1)), (str(yn), float(y0), float(y1)),
        int(lines), int(raster), w_max,
    )
    c = json.loads(text)
    c["cells"] = np.asarray(cells, dtype=np.int64).reshape(int(raster), int(raster))
    return c
