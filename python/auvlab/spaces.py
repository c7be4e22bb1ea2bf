"""Space objects with Gymnasium's semantics, in pure Python (numpy only): Box, Discrete and Tuple.

They behave as gymnasium.spaces' classes of the same names (sample, contains, seed, shape, dtype, low/high,
n, equality, repr), so code written against Gymnasium's spaces runs on auvlab without gymnasium installed;
`auvlab.gym` converts them to real gymnasium.spaces objects where gymnasium is installed.

One departure, to keep `contains(a)` true exactly for the actions `Env.step` accepts: Discrete.contains
refuses bools (Gymnasium accepts True as 1; `Env.step` refuses a bool maneuver with a TypeError).
"""
import operator

import numpy as np

__all__ = ["Space", "Box", "Discrete", "MultiDiscrete", "Tuple", "np_random"]


def np_random(seed=None):
    """(Generator, seed) as gymnasium.utils.seeding.np_random: a PCG64 generator from a SeedSequence of
    SEED (a non-negative integer, or None for fresh entropy) and the entropy it used."""
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or int(seed) < 0:
            raise ValueError(f"seed must be a non-negative integer or None, not {seed!r}")
        seed = int(seed)
    sequence = np.random.SeedSequence(seed)
    return np.random.Generator(np.random.PCG64(sequence)), sequence.entropy


class Space:
    """The base of the spaces: a shape, a dtype and a random generator for sample()."""

    def __init__(self, shape=None, dtype=None, seed=None):
        self._shape = None if shape is None else tuple(shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self):
        return self._shape

    @property
    def np_random(self):
        """The generator sample() draws from; seeded from entropy on first use unless seed() was called."""
        if self._np_random is None:
            self.seed()
        return self._np_random

    @property
    def is_np_flattenable(self):
        return True

    def seed(self, seed=None):
        """Reseeds the generator; returns the seed used (Gymnasium 1.x)."""
        self._np_random, used = np_random(seed)
        return used

    def sample(self, mask=None):  # pragma: no cover - abstract
        raise NotImplementedError

    def contains(self, x):  # pragma: no cover - abstract
        raise NotImplementedError

    def __contains__(self, x):
        return self.contains(x)


def _bound_repr(a):
    return str(a.flat[0]) if a.size and np.all(a == a.flat[0]) else str(a)


class Box(Space):
    """A box in R^n: Box(low, high, shape=None, dtype=np.float32, seed=None), as gymnasium.spaces.Box."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.shape(low) else np.shape(high)
        shape = tuple(int(s) for s in shape)
        self.low = np.full(shape, low, dtype=dtype) if np.isscalar(low) else np.asarray(low, dtype=dtype)
        self.high = np.full(shape, high, dtype=dtype) if np.isscalar(high) else np.asarray(high, dtype=dtype)
        if self.low.shape != shape or self.high.shape != shape:
            raise ValueError(f"low {self.low.shape} and high {self.high.shape} must have the shape {shape}")
        if np.any(self.low > self.high):
            raise ValueError("low must not exceed high")
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner="both"):
        below, above = bool(np.all(np.isfinite(self.low))), bool(np.all(np.isfinite(self.high)))
        return {"both": below and above, "below": below, "above": above}[manner]

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("Box.sample takes no mask")
        if not self.is_bounded():
            raise ValueError("sample() of an unbounded Box is not supported here")
        if self.dtype.kind == "f":
            x = self.np_random.uniform(self.low, self.high, size=self.shape)
            return np.clip(x.astype(self.dtype), self.low, self.high)
        x = np.floor(self.np_random.uniform(self.low, self.high.astype(np.float64) + 1.0, size=self.shape))
        return np.clip(x, self.low, self.high).astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.allclose(self.low, other.low) and np.allclose(self.high, other.high))

    def __hash__(self):
        return hash(("Box", self.shape, str(self.dtype)))

    def __repr__(self):
        return f"Box({_bound_repr(self.low)}, {_bound_repr(self.high)}, {self.shape}, {self.dtype})"


class Discrete(Space):
    """{start, ..., start + n - 1}: Discrete(n, seed=None, start=0), as gymnasium.spaces.Discrete."""

    def __init__(self, n, seed=None, start=0):
        self.n = np.int64(operator.index(n))
        self.start = np.int64(operator.index(start))
        if self.n <= 0:
            raise ValueError(f"n must be positive, not {n}")
        super().__init__((), np.int64, seed)

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("Discrete.sample takes no mask here")
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x):
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, int):
            value = x
        elif isinstance(x, (np.generic, np.ndarray)) and np.issubdtype(x.dtype, np.integer) and x.shape == ():
            value = int(x)
        else:
            return False
        return bool(self.start <= value < self.start + self.n)

    def __eq__(self, other):
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start

    def __hash__(self):
        return hash(("Discrete", int(self.n), int(self.start)))

    def __repr__(self):
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"


class MultiDiscrete(Space):
    """Independent discrete values, value k in [0, nvec[k]): MultiDiscrete(nvec, dtype=np.int64, seed=None),
    as gymnasium.spaces.MultiDiscrete (the batch of Discrete spaces a vector env acts in)."""

    def __init__(self, nvec, dtype=np.int64, seed=None):
        self.nvec = np.array(nvec, dtype=dtype, copy=True)
        if np.any(self.nvec <= 0):
            raise ValueError("nvec must be positive")
        super().__init__(self.nvec.shape, dtype, seed)

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("MultiDiscrete.sample takes no mask here")
        return (self.np_random.random(self.nvec.shape) * self.nvec).astype(self.dtype)

    def contains(self, x):
        if isinstance(x, (list, tuple)):
            x = np.array(x)
        if not isinstance(x, np.ndarray) or x.shape != self.shape or x.dtype.kind not in "iu":
            return False
        return bool(np.all(x >= 0) and np.all(x < self.nvec))

    def __eq__(self, other):
        return isinstance(other, MultiDiscrete) and self.dtype == other.dtype and np.array_equal(self.nvec, other.nvec)

    def __hash__(self):
        return hash(("MultiDiscrete", self.nvec.tobytes()))

    def __repr__(self):
        return f"MultiDiscrete({self.nvec})"


class Tuple(Space):
    """The product of spaces: Tuple((s1, s2, ...), seed=None), as gymnasium.spaces.Tuple; a sample is a
    Python tuple."""

    def __init__(self, spaces, seed=None):
        self.spaces = tuple(spaces)
        if not all(isinstance(s, Space) for s in self.spaces):
            raise TypeError("Tuple takes Space objects")
        super().__init__(None, None, None)
        if seed is not None:
            self.seed(seed)

    @property
    def is_np_flattenable(self):
        return all(s.is_np_flattenable for s in self.spaces)

    def seed(self, seed=None):
        """None: each subspace from fresh entropy; an integer: this space's generator from it and each
        subspace from a draw of that generator; a sequence: one seed per subspace. Returns the seeds."""
        if seed is None:
            return [s.seed(None) for s in self.spaces]
        if isinstance(seed, (list, tuple)):
            if len(seed) != len(self.spaces):
                raise ValueError(f"{len(seed)} seeds for {len(self.spaces)} subspaces")
            return [s.seed(v) for s, v in zip(self.spaces, seed)]
        used = super().seed(seed)
        subseeds = self._np_random.integers(np.iinfo(np.int32).max, size=len(self.spaces))
        return [used] + [s.seed(int(v)) for s, v in zip(self.spaces, subseeds)]

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("Tuple.sample takes no mask here")
        return tuple(s.sample() for s in self.spaces)

    def contains(self, x):
        if isinstance(x, (list, np.ndarray)):
            x = tuple(x)
        return (isinstance(x, tuple) and len(x) == len(self.spaces)
                and all(s.contains(part) for s, part in zip(self.spaces, x)))

    def __getitem__(self, i):
        return self.spaces[i]

    def __len__(self):
        return len(self.spaces)

    def __eq__(self, other):
        return isinstance(other, Tuple) and self.spaces == other.spaces

    def __hash__(self):
        return hash(("Tuple",) + self.spaces)

    def __repr__(self):
        return "Tuple(" + ", ".join(repr(s) for s in self.spaces) + ")"
