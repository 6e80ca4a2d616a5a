"""Serial chains described by Denavit-Hartenberg parameters.

Lengths are millimetres, angles radians. A link's ``theta`` (revolute) or ``d`` (prismatic) is its
value at q = 0; the joint variable q and the constant ``offset`` are added to it, so a D-H table
reads the same as in a textbook and ``offset`` keeps the Robotics Toolbox meaning.

Conventions:
- ``standard`` (Denavit-Hartenberg, Spong): A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)
- ``modified`` (Craig):                      A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from tm_tui.core.errors import JointLimitError

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
CONVENTIONS = ("standard", "modified")


@dataclass(frozen=True)
class DHLink:
    """One row of a D-H table."""

    d: float = 0.0
    theta: float = 0.0
    a: float = 0.0
    alpha: float = 0.0
    joint: str = REVOLUTE
    offset: float = 0.0
    qlim: tuple[float, float] | None = None
    name: str = ""

    def __post_init__(self) -> None:
        if self.joint not in (REVOLUTE, PRISMATIC):
            raise ValueError(f"joint must be 'revolute' or 'prismatic', not {self.joint!r}")
        if self.qlim is not None:
            low, high = (float(v) for v in self.qlim)
            if not low <= high:
                raise ValueError(f"qlim of {self.name or 'link'}: lower {low} above upper {high}")
            object.__setattr__(self, "qlim", (low, high))

    @property
    def is_revolute(self) -> bool:
        return self.joint == REVOLUTE

    def params(self, q: float) -> tuple[float, float]:
        """The (d, theta) this link takes at joint value q."""
        if self.joint == REVOLUTE:
            return self.d, self.theta + self.offset + q
        return self.d + self.offset + q, self.theta


def _homogeneous(c0, c1, c2, p) -> np.ndarray:
    """Assemble 4x4 (or N x 4 x 4) transforms from rotation columns and position."""
    shape = np.shape(p)[:-1]
    out = np.zeros((*shape, 4, 4))
    out[..., :3, 0] = c0
    out[..., :3, 1] = c1
    out[..., :3, 2] = c2
    out[..., :3, 3] = p
    out[..., 3, 3] = 1.0
    return out


@dataclass(frozen=True)
class DHChain:
    """A serial manipulator: links from base to tool, optional base and tool transforms."""

    links: tuple[DHLink, ...]
    convention: str = "standard"
    base: np.ndarray | None = field(default=None, compare=False)
    tool: np.ndarray | None = field(default=None, compare=False)
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "links", tuple(self.links))
        if self.convention not in CONVENTIONS:
            raise ValueError(
                f"convention must be 'standard' or 'modified', not {self.convention!r}"
            )
        for attr in ("base", "tool"):
            value = getattr(self, attr)
            if value is not None:
                value = np.asarray(value, dtype=float)
                if value.shape != (4, 4):
                    raise ValueError(f"{attr} must be a 4x4 transform")
                object.__setattr__(self, attr, value)
        # cos/sin of the fixed twists, used on every call
        object.__setattr__(
            self, "_twist", tuple((math.cos(lk.alpha), math.sin(lk.alpha)) for lk in self.links)
        )

    @property
    def n(self) -> int:
        return len(self.links)

    def __len__(self) -> int:
        return len(self.links)

    @property
    def qlim(self) -> np.ndarray:
        """(2, n) array of limits; unlimited joints get -inf/+inf."""
        out = np.empty((2, self.n))
        for i, lk in enumerate(self.links):
            out[:, i] = lk.qlim if lk.qlim is not None else (-np.inf, np.inf)
        return out

    # --- single configuration -------------------------------------------------------------

    def _q(self, q: Sequence[float]) -> list[float]:
        q = [float(v) for v in np.ravel(q)]
        if len(q) != self.n:
            raise ValueError(f"expected {self.n} joint values, got {len(q)}")
        return q

    def A(self, i: int, qi: float) -> np.ndarray:
        """The 4x4 transform of link i (0-based) relative to its parent at joint value qi."""
        lk = self.links[i]
        d, th = lk.params(float(qi))
        ct, st = math.cos(th), math.sin(th)
        ca, sa = self._twist[i]
        a = lk.a
        if self.convention == "standard":
            rows = [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
            ]
        else:
            rows = [
                [ct, -st, 0.0, a],
                [st * ca, ct * ca, -sa, -sa * d],
                [st * sa, ct * sa, ca, ca * d],
            ]
        rows.append([0.0, 0.0, 0.0, 1.0])
        return np.array(rows)

    def _walk(self, q: list[float], keep: bool):
        """Multiply the link transforms in plain floats (fast for one configuration).

        The frame is kept as its rotation columns c0, c1, c2 and origin p; each link updates
        them in place of a 4x4 product. Returns the final frame and, when keep, every frame.
        """
        if self.base is None:
            c0, c1, c2, p = [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]
        else:
            b = self.base
            c0, c1, c2, p = (list(map(float, b[:3, j])) for j in range(4))
        frames = [(c0, c1, c2, p)] if keep else None
        standard = self.convention == "standard"
        for lk, (ca, sa), qi in zip(self.links, self._twist, q, strict=True):
            d, th = lk.params(qi)
            ct, st = math.cos(th), math.sin(th)
            a = lk.a
            if standard:
                u = [ct * c0[k] + st * c1[k] for k in range(3)]
                v = [ct * c1[k] - st * c0[k] for k in range(3)]
                p = [p[k] + d * c2[k] + a * u[k] for k in range(3)]
                c0 = u
                c1, c2 = (
                    [ca * v[k] + sa * c2[k] for k in range(3)],
                    [ca * c2[k] - sa * v[k] for k in range(3)],
                )
            else:
                p = [p[k] + a * c0[k] for k in range(3)]
                w1 = [ca * c1[k] + sa * c2[k] for k in range(3)]
                c2 = [ca * c2[k] - sa * c1[k] for k in range(3)]
                c0, c1 = (
                    [ct * c0[k] + st * w1[k] for k in range(3)],
                    [ct * w1[k] - st * c0[k] for k in range(3)],
                )
                p = [p[k] + d * c2[k] for k in range(3)]
            if keep:
                frames.append((c0, c1, c2, p))
        return (c0, c1, c2, p), frames

    def fkine(self, q: Sequence[float]) -> np.ndarray:
        """Base-to-tool pose (4x4) at configuration q."""
        (c0, c1, c2, p), _ = self._walk(self._q(q), keep=False)
        T = _homogeneous(c0, c1, c2, p)
        return T @ self.tool if self.tool is not None else T

    def fkine_all(self, q: Sequence[float]) -> np.ndarray:
        """Every frame, (n + 1, 4, 4): the base frame first, then each link's frame.

        The tool transform is not included; ``fkine`` applies it.
        """
        _, frames = self._walk(self._q(q), keep=True)
        c0, c1, c2, p = (np.array([f[j] for f in frames]) for j in range(4))
        return _homogeneous(c0, c1, c2, p)

    # --- many configurations ----------------------------------------------------------------

    def fkine_batch(self, Q: np.ndarray, *, all_frames: bool = False) -> np.ndarray:
        """Poses for an (N, n) array of configurations: (N, 4, 4), vectorised over N.

        With ``all_frames`` returns (N, n + 1, 4, 4) like ``fkine_all`` for each row.
        """
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.n:
            raise ValueError(f"expected an (N, {self.n}) array, got shape {Q.shape}")
        N = Q.shape[0]
        base = np.eye(4) if self.base is None else self.base
        # frame columns as (3, N) rows: contiguous, so every update is a flat vector operation
        c0, c1, c2, p = (np.repeat(base[:3, j, None], N, axis=1) for j in range(4))
        frames = [(c0, c1, c2, p)] if all_frames else None
        standard = self.convention == "standard"
        QT = np.ascontiguousarray(Q.T)
        for i, (lk, (ca, sa)) in enumerate(zip(self.links, self._twist, strict=True)):
            if lk.is_revolute:
                th = QT[i] + (lk.theta + lk.offset)
                ct, st = np.cos(th), np.sin(th)
                d = lk.d
            else:
                ct, st = math.cos(lk.theta), math.sin(lk.theta)
                d = QT[i] + (lk.d + lk.offset)
            if standard:
                u = ct * c0 + st * c1
                v = ct * c1 - st * c0
                p = p + d * c2
                if lk.a:
                    p += lk.a * u
                c0, c1, c2 = u, ca * v + sa * c2, ca * c2 - sa * v
            else:
                if lk.a:
                    p = p + lk.a * c0
                w1 = ca * c1 + sa * c2
                c2 = ca * c2 - sa * c1
                c0, c1 = ct * c0 + st * w1, ct * w1 - st * c0
                p = p + d * c2
            if all_frames:
                frames.append((c0, c1, c2, p))
        if all_frames:
            out = np.zeros((N, self.n + 1, 4, 4))
            for k, frame in enumerate(frames):
                for j, col in enumerate(frame):
                    out[:, k, :3, j] = col.T
            out[:, :, 3, 3] = 1.0
            return out
        out = np.zeros((N, 4, 4))
        for j, col in enumerate((c0, c1, c2, p)):
            out[:, :3, j] = col.T
        out[:, 3, 3] = 1.0
        return out @ self.tool if self.tool is not None else out

    # --- differential kinematics ----------------------------------------------------------------

    def jacob0(self, q: Sequence[float]) -> np.ndarray:
        """The 6 x n geometric Jacobian in the base frame: rows vx, vy, vz, wx, wy, wz.

        Linear velocity is that of the tool point (mm per rad, or mm per mm for prismatic).
        """
        q = self._q(q)
        frames = self.fkine_all(q)
        tip = self.fkine(q)[:3, 3]
        J = np.zeros((6, self.n))
        for i, lk in enumerate(self.links):
            # standard: joint i turns about z of the frame before it; modified: about its own z
            frame = frames[i] if self.convention == "standard" else frames[i + 1]
            z, o = frame[:3, 2], frame[:3, 3]
            if lk.is_revolute:
                J[:3, i] = np.cross(z, tip - o)
                J[3:, i] = z
            else:
                J[:3, i] = z
        return J

    def manipulability(self, q: Sequence[float], axes: str = "all") -> float:
        """Yoshikawa's measure: the product of the Jacobian's singular values.

        Equals sqrt(det(J J^T)) for a full-rank J with n >= 6 and stays meaningful for n < 6.
        ``axes`` selects ``all`` rows, ``trans`` (linear) or ``rot`` (angular).
        """
        J = self.jacob0(q)
        rows = {"all": slice(0, 6), "trans": slice(0, 3), "rot": slice(3, 6)}[axes]
        return float(np.prod(np.linalg.svd(J[rows], compute_uv=False)))

    # --- limits ---------------------------------------------------------------------------------

    def joint_name(self, i: int) -> str:
        return self.links[i].name or f"joint {i + 1}"

    def within_limits(self, q: Sequence[float]) -> LimitCheck:
        """Check q against every link's qlim; the result names the first joint out of range."""
        for i, (lk, qi) in enumerate(zip(self.links, self._q(q), strict=True)):
            if lk.qlim is None:
                continue
            low, high = lk.qlim
            if not low <= qi <= high:
                return LimitCheck(False, i, self.joint_name(i), qi, lk.qlim, lk.is_revolute)
        return LimitCheck(True)

    def check_limits(self, q: Sequence[float]) -> None:
        """Raise JointLimitError naming the first joint out of range."""
        result = self.within_limits(q)
        if not result:
            raise result.error()


@dataclass(frozen=True)
class LimitCheck:
    """Result of ``DHChain.within_limits``: truthy when every joint is inside its range."""

    ok: bool
    index: int | None = None
    joint: str = ""
    value: float = 0.0
    limit: tuple[float, float] | None = None
    revolute: bool = True

    def __bool__(self) -> bool:
        return self.ok

    def error(self) -> JointLimitError:
        low, high = self.limit or (0.0, 0.0)
        if self.revolute:
            return JointLimitError(
                self.joint, math.degrees(self.value), math.degrees(low), math.degrees(high), "deg"
            )
        return JointLimitError(self.joint, self.value, low, high, "mm")

    @property
    def message(self) -> str:
        return "all joints within limits" if self.ok else str(self.error())
