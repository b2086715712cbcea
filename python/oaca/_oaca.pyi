"""Type stubs of oaca's compiled core. Every array argument accepts any array-like of
numbers (converted to float64); NaN or infinity raises ValueError."""

import os
from typing import Dict, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]
_LawCodes = npt.NDArray[np.uint8]

__all__ = ["Controller", "LAWS", "Oaca", "Robot", "StatefulOaca", "__version__", "_run", "_sweep"]
__version__: str
#: The law names, indexed by the codes of ``update_many`` and ``run``'s ``laws``.
LAWS: Tuple[str, ...]

@final
class Oaca:
    """OACA on one axis, stateless: ``update(e, de)`` gives the error acceleration to hold
    over the coming period and the law that chose it.

    ``alpha`` is the critically damped gain (1/s) and ``period`` the control period (s),
    with ``alpha * period <= 1``. ``accel_bound`` bounds ``|dde|`` (None: no bound). Within
    ``position_tolerance`` of zero, with ``|de| <= alpha`` times it, the axis counts as
    arrived and PD applies. ``margin`` (0 to 0.5) holds back that share of the braking bound
    for model error. ``disturbance`` (below ``(1 - margin) * accel_bound``) bounds an
    acceleration error the stops are planned for: they end in a band of ``band`` around
    zero (law ``"band"``).
    """

    def __new__(
        cls,
        alpha: float,
        period: float,
        accel_bound: Optional[float] = None,
        position_tolerance: float = 0.0,
        margin: float = 0.0,
        disturbance: float = 0.0,
    ) -> "Oaca": ...
    def update(self, e: float, de: float) -> Tuple[float, str]:
        """``(dde, law)`` for the error ``e`` and its rate ``de``."""
    def update_many(self, e: _ArrayLike, de: _ArrayLike) -> Tuple[_FloatArray, _LawCodes]:
        """``update`` on every element of ``e`` and ``de`` (same shape): ``(dde, laws)``,
        ``laws`` as uint8 codes into ``LAWS``."""
    def covers(self, e: float, de: float) -> bool:
        """Whether ``(e, de)`` is in the region where the law avoids a crossing."""
    @property
    def alpha(self) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def accel_bound(self) -> float:
        """``inf`` when there is no bound."""
    @property
    def position_tolerance(self) -> float: ...
    @property
    def margin(self) -> float: ...
    @property
    def disturbance(self) -> float: ...
    @property
    def band(self) -> float:
        """The band a stop ends in under the disturbance, and the most it crosses zero by."""

@final
class StatefulOaca:
    """OACA on one axis with one period of memory, the axis every controller runs: it
    finishes a stop the last period began. Call ``update`` once per period, in order; the
    parameters are ``Oaca``'s."""

    def __new__(
        cls,
        alpha: float,
        period: float,
        accel_bound: Optional[float] = None,
        position_tolerance: float = 0.0,
        margin: float = 0.0,
        disturbance: float = 0.0,
    ) -> "StatefulOaca": ...
    def update(self, e: float, de: float) -> Tuple[float, str]:
        """``(dde, law)`` for this period's error ``e`` and rate ``de``."""
    def update_many(self, e: _ArrayLike, de: _ArrayLike) -> Tuple[_FloatArray, _LawCodes]:
        """``update`` on the elements in order, as successive periods (C order)."""
    def reset(self) -> None:
        """Forgets the last period."""
    @property
    def law(self) -> Oaca:
        """The stateless law this axis runs."""

@final
class Robot:
    """A robot's dynamics: the article's two-link arm or a URDF robot, the models
    ``oaca run`` loads. Each method takes one state (vectors of ``nv`` values) or a batch
    (``(N, nv)`` arrays) and returns one result or ``N`` of them, the batch first."""

    @staticmethod
    def from_urdf(
        path: Union[str, "os.PathLike[str]"],
        gravity: Tuple[float, float, float] = (0.0, 0.0, -9.81),
        tool: Optional[str] = None,
        tool_offset: Optional[Tuple[float, float, float]] = None,
    ) -> "Robot":
        """A URDF robot; ``tool`` is the link carrying the tool point (default: the last
        link) and ``tool_offset`` the point in its frame (m)."""
    @staticmethod
    def two_link(gravity: float = 9.81) -> "Robot":
        """The article's two-link planar arm, gravity ``(0, -gravity, 0)``."""
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def links(self) -> List[str]:
        """The frames ``fk`` and ``jacobian`` can name."""
    def rnea(self, q: _ArrayLike, v: _ArrayLike, a: _ArrayLike) -> _FloatArray:
        """Inverse dynamics ``M(q) a + C(q, v) v + g(q)``: ``(nv,)`` or ``(N, nv)``."""
    def crba(self, q: _ArrayLike) -> _FloatArray:
        """The mass matrix ``M(q)``: ``(nv, nv)`` or ``(N, nv, nv)``."""
    def aba(self, q: _ArrayLike, v: _ArrayLike, tau: _ArrayLike) -> _FloatArray:
        """Forward dynamics ``M(q)^-1 (tau - C(q, v) v - g(q))``."""
    def gravity(self, q: _ArrayLike) -> _FloatArray:
        """The gravity torque ``g(q)``."""
    def fk(self, q: _ArrayLike, link: Optional[str] = None) -> _FloatArray:
        """The frame's world placement, a 4x4 homogeneous matrix (``(N, 4, 4)`` for a
        batch): the link ``link``, or the tool point for ``None``."""
    def jacobian(self, q: _ArrayLike, link: Optional[str] = None) -> _FloatArray:
        """The frame origin's Jacobian ``(6, nv)``, rows ``[v; w]`` in world axes
        (Pinocchio's ``LOCAL_WORLD_ALIGNED``)."""
    def limits(self, limits: Optional[Dict[str, object]] = None) -> Dict[str, _FloatArray]:
        """The limits a controller keeps, resolved as a config's ``[limits]`` (``torque``,
        ``position``, ``velocity``: a list, ``"urdf"`` or ``"none"``; unset: the URDF's).
        Returns ``torque``, ``lower``, ``upper`` and ``velocity``, infinite where none."""

@final
class Controller:
    """A controller for ``robot``, called once per control period by your loop. The
    keywords are a config's ``[controller]`` keys, with ``period`` and ``limits`` (a dict
    of ``[limits]``; unset entries take the URDF's values). ``kind``: ``"oaca"``, ``"pd"``,
    ``"ij-pd"`` or ``"ij-pid"`` (the last two tuned at ``posture``). ``space="task"``
    controls the tool point; a redundant arm's null space pulls towards ``posture``."""

    def __new__(
        cls,
        robot: Robot,
        kind: str = "oaca",
        *,
        alpha: float,
        period: float,
        space: str = "joint",
        accel_bound: Union[None, float, Sequence[float]] = None,
        position_tolerance: float = 1e-6,
        margin: float = 0.0,
        disturbance: Union[None, float, Sequence[float]] = None,
        plan_floor: bool = False,
        damping: Optional[float] = None,
        limits: Optional[Dict[str, object]] = None,
        posture: Optional[Sequence[float]] = None,
    ) -> "Controller": ...
    def update(
        self,
        q: _ArrayLike,
        dq: _ArrayLike,
        ref_pos: _ArrayLike,
        ref_vel: _ArrayLike,
        ref_acc: _ArrayLike,
    ) -> Tuple[_FloatArray, Tuple[str, ...]]:
        """One period: ``(tau, laws)``, the joint torques to hold and each axis's law."""
    def reset(self) -> None:
        """Forgets every period so far: the controller is as new."""
    @property
    def kind(self) -> str: ...
    @property
    def space(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def axes(self) -> int: ...
    @property
    def period(self) -> float: ...

def _run(config: object, out: Optional[str] = None) -> Tuple[Dict[str, object], str]: ...
def _sweep(
    path: str,
    out: str,
    shard: Optional[Tuple[int, int]] = None,
    jobs: Optional[int] = None,
    restart: bool = False,
) -> str: ...
