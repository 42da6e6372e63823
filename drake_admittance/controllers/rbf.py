"""Gaussian radial-basis-function features (eqs. 13–15)."""

from dataclasses import dataclass, field

import numpy as np

from drake_admittance.common.validation import per_joint, require_positive

# |z − o| is clipped to this per input before the products: beyond it every
# feature is 0 already (for any width η below 1e148), and ‖u‖² cannot
# overflow into ∞ − ∞ in the expanded distance.
_U_BOUND = 1e150
# Most hidden nodes a config may ask for: the Baxter controller then has
# 2n²m + nm ≈ 10⁵ weights, far beyond any useful network, but still a
# diagram that builds in seconds rather than exhausting memory.
MAX_NODES = 1000


@dataclass
class RbfConfig:
    """Layout of the RBF networks' hidden nodes.

    The default follows the convention common in this literature for
    "7 NN nodes for each input dimension": m = ``num_nodes`` centres, centre k
    having every input coordinate at the k-th of m evenly spaced points of
    that input's range (m nodes in all, not a lattice of m^dim nodes).
    """

    # Number m of Gaussian nodes of every network.
    num_nodes: int = 7
    # Position range per joint [rad]; empty means the joint limits of the
    # nominal model (±π where a joint has none).
    q_min: list[float] = field(default_factory=list)
    # Upper end of the position range per joint [rad]; empty: the joint limits.
    q_max: list[float] = field(default_factory=list)
    # Velocity range ±v_max per joint for the C network's q̇ inputs [rad/s].
    v_max: float = 1.5
    # Width η of every Gaussian, relative to the distance between adjacent
    # centres (η = width_factor · ‖c_{k+1} − c_k‖).
    width_factor: float = 1.0

    def check(self, n: int, where: str) -> None:
        if not 1 <= self.num_nodes <= MAX_NODES:
            raise ValueError(
                f"{where}.num_nodes: must be in [1, {MAX_NODES}], got {self.num_nodes}")
        require_positive(self.v_max, f"{where}.v_max")
        require_positive(self.width_factor, f"{where}.width_factor")
        if bool(self.q_min) != bool(self.q_max):
            given, missing = ("q_min", "q_max") if self.q_min else ("q_max", "q_min")
            raise ValueError(f"{where}.{missing}: must be given with {given}")
        if self.q_min:
            lower = per_joint(self.q_min, n, f"{where}.q_min")
            upper = per_joint(self.q_max, n, f"{where}.q_max")
            bad = np.flatnonzero(~(upper > lower))
            if bad.size:
                raise ValueError(
                    f"{where}.q_max: must be > q_min on every joint; not on joint(s) "
                    f"{bad.tolist()}")


class RbfFeatures:
    """S(z) = [exp(−‖z − c_k‖² / η²)]_k for centres c_k on the diagonal of a box.

    ``lower`` and ``upper`` are the box corners (one entry per input). The
    feature vector has ``num_nodes`` entries and is bounded by √m (eq. 15).

    The centres are c_k = lower + s_k Δ with Δ = upper − lower and
    s_k = k/(m − 1) (s_0 = 0 when m = 1). About the box's midpoint o they are
    c_k = o + t_k Δ with t_k = s_k − ½, so with u = z − o::

        ‖z − c_k‖² = ‖u‖² − 2 t_k uᵀΔ + t_k² ‖Δ‖²,

    and S needs only the two products ‖u‖² and uᵀΔ. Inputs at infinity give
    S = 0, NaN inputs NaN, as the direct formula does. Calling the instance
    evaluates S by :class:`SharedRbfFeatures` (the one implementation), so,
    like it, not from concurrent threads.
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, num_nodes: int, width_factor: float):
        lower = np.asarray(lower, dtype=float)
        upper = np.asarray(upper, dtype=float)
        if num_nodes < 1:
            raise ValueError(f"rbf.num_nodes: must be >= 1, got {num_nodes}")
        if not width_factor > 0:
            raise ValueError(f"rbf.width_factor: must be > 0, got {width_factor}")
        if np.any(~(upper > lower)):
            raise ValueError("rbf: every input range needs lower < upper")
        self.lower = lower
        self.upper = upper
        steps = np.linspace(0.0, 1.0, num_nodes)
        # centres[k] = lower + steps[k] (upper − lower)
        self.centres = lower[None, :] + steps[:, None] * (upper - lower)[None, :]
        spacing = np.linalg.norm(upper - lower) / max(num_nodes - 1, 1)
        self.width = width_factor * spacing
        self._inv_width_sq = 1.0 / self.width**2
        self._midpoint = 0.5 * (lower + upper)
        self._span = upper - lower
        self._t = steps - 0.5
        # ln S_k = p_k uᵀΔ − r_k − ‖u‖²/η² (see the class docstring).
        self._p = 2.0 * self._inv_width_sq * self._t
        self._r = self._inv_width_sq * self._t**2 * (self._span @ self._span)
        self._evaluator: SharedRbfFeatures | None = None

    @property
    def num_nodes(self) -> int:
        return self.centres.shape[0]

    @property
    def num_inputs(self) -> int:
        return self.centres.shape[1]

    def log_coefficients(self, num_inputs: int) -> np.ndarray:
        """Q [m, 2N + 1] with ln S(z) = Q [u∘u, u, 1], u = z̄ − ō, for an input
        z̄ of N = ``num_inputs`` entries whose first d = :attr:`num_inputs` are
        z; ō is the box's midpoint o on those d entries and arbitrary after
        them (their coefficients are zero)::

            ln S_k = −(‖u‖² − 2 t_k uᵀΔ + t_k² ‖Δ‖²) / η².
        """
        d, w = self.num_inputs, self._inv_width_sq
        if num_inputs < d:
            raise ValueError(f"rbf: an input of {num_inputs} entries has fewer than {d}")
        Q = np.zeros((self.num_nodes, 2 * num_inputs + 1))
        Q[:, :d] = -w
        Q[:, num_inputs : num_inputs + d] = self._p[:, None] * self._span[None, :]
        Q[:, -1] = -self._r
        return Q

    def __call__(self, z: np.ndarray) -> np.ndarray:
        if self._evaluator is None:
            self._evaluator = SharedRbfFeatures([self])
        return self._evaluator(np.asarray(z, dtype=float))[0]


class SharedRbfFeatures:
    """The features of several :class:`RbfFeatures` that read leading parts
    of one input z, evaluated together: network j reads the first d_j entries
    of z, and its box is the leading d_j-dimensional part of the widest one's
    (same lower and upper corners there).

    The partial sums ‖u‖² and uᵀΔ over those leading entries are shared, so
    every ln S⁽ʲ⁾ is one row block of a single matrix product
    Q [u∘u, u, 1] (see :meth:`RbfFeatures.log_coefficients`). The result is
    [S⁽¹⁾(z[:d_1]), S⁽²⁾(z[:d_2]), …], shape [networks, m] when all have m
    nodes (one row per network).

    **Members.** ``features`` may instead be a list of K such lists, one per
    member of an ensemble (the same networks and node count, each member
    with its own boxes and widths). The input is then z [K, d] (row k for
    member k) and the result [K, networks, m]: member k's ln S is its own
    Q_k [u_k∘u_k, u_k, 1]. One member's list is K = 1 of the same code, and
    an input z [d] gives [networks, m].

    The instance holds a scratch buffer for [u∘u, u, 1], so it must not be
    called from concurrent threads.
    """

    def __init__(self, features: list[RbfFeatures] | list[list[RbfFeatures]]):
        members = features if isinstance(features[0], (list, tuple)) else [features]
        if len({len(f) for f in members}) != 1:
            raise ValueError("rbf: every member needs the same networks")
        Q, midpoints = [], []
        for member in members:
            widest = max(member, key=lambda f: f.num_inputs)
            d = widest.num_inputs
            for f in member:
                k = f.num_inputs
                if not (np.array_equal(f.lower, widest.lower[:k])
                        and np.array_equal(f.upper, widest.upper[:k])):
                    raise ValueError(
                        "rbf: shared features need boxes with common leading ranges")
            if len({f.num_nodes for f in member}) != 1:
                raise ValueError("rbf: shared features need the same number of nodes")
            midpoints.append(widest._midpoint)
            Q.append(np.vstack([f.log_coefficients(d) for f in member]))
        if len({q.shape for q in Q}) != 1 or len({m.size for m in midpoints}) != 1:
            raise ValueError("rbf: every member needs the same inputs and number of nodes")
        self._num_members = len(members)
        self._midpoint = np.array(midpoints)  # [K, d]
        self._Q = np.array(Q)  # [K, networks · m, 2d + 1]
        self._shape = (len(members[0]), members[0][0].num_nodes)
        self._member_shape = (self._num_members, *self._shape)
        self._y = np.empty((self._num_members, 2 * d + 1))
        self._y[:, -1] = 1.0
        self._d = d
        # One member's Q and [u∘u, u, 1]: one matrix-vector product.
        self._Q_single, self._y_single = self._Q[0], self._y[0]

    @property
    def num_members(self) -> int:
        return self._num_members

    def __call__(self, z: np.ndarray) -> np.ndarray:
        """[networks, m] for z [d] (one member), [K, networks, m] for z [K, d]."""
        d, y = self._d, self._y
        u = np.subtract(z, self._midpoint, out=y[:, d : 2 * d])
        np.minimum(np.maximum(u, -_U_BOUND, out=u), _U_BOUND, out=u)
        np.multiply(u, u, out=y[:, :d])
        if self._num_members == 1:
            log_s = self._Q_single @ self._y_single
        else:
            log_s = np.matmul(self._Q, y[:, :, None])[:, :, 0]
        return np.exp(log_s).reshape(self._shape if z.ndim == 1 else self._member_shape)
