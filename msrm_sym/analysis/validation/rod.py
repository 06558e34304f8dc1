"""The Cosserat rod (PyElastica) of a PCC robot: mapping, discretisation and batched runs.

A robot of n identical modules is one cantilevered rod of length n l along the base's +z
(docs/model.md, "Validation against a Cosserat rod", gives the mapping and why one rod):

* bending stiffness ``EI = k_psi l`` (the bending energy ``0.5 k_psi (l kappa)^2`` of a
  module is ``0.5 EI kappa^2 l`` of an arc), torsion ``GJ = EI / (1 + 0.5)``;
* shear and extension stiffness ``S = shear_ratio EI / l^2`` on all three axes;
* the mass as ``mass_location`` says: ``"tip"`` puts ``m`` on the node at each module tip
  (a carrier of ``carrier_fraction m`` per module gives the elements inertia and has no
  weight), ``"arc_com"`` spreads ``m`` uniformly over the module (an arc's centre of mass is
  where the PCC model puts it);
* ``tip_inertia=True`` adds ``J_psi`` to the bending inertia of each module's last element.

The clamp is cell-centred: element 0 straddles the base, from ``-h/2`` to ``h/2``, and is
held (position of node 0, directors of element 0), so every element's direction is the
continuum tangent at its midpoint and the tip position converges at second order in h.

:class:`RodBatch` runs many rods as one PyElastica system (one memory block), with the
clamps, loads and damping applied to the whole block at once: relaxation to equilibrium
(fictitious inertia, damped) or physical dynamics (undamped).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from ...params import RobotParams

__all__ = ["MISSING_EXTRA", "RodDesign", "RodCase", "RodState", "RelaxationResult",
           "RodTrajectory", "RodBatch", "require_elastica", "rod_design", "tip_angle"]

#: The one-line reason when PyElastica is missing.
MISSING_EXTRA = ("the validation against a Cosserat rod needs PyElastica: "
                 "pip install msrm_sym[validation]")
#: Poisson's ratio of the rod's material for its torsion stiffness (incompressible).
POISSON_RATIO = 0.5
#: Time step times the rod's estimated highest frequency (RodBatch's Gershgorin-type
#: estimate; docs/model.md, "Validation against a Cosserat rod", gives the margin).
TIME_STEP_FRACTION = 1.0
_INERTIAS = ("physical", "relaxation")
#: First root of 1 + cos b cosh b = 0: the uniform cantilever's first mode.
CANTILEVER_ROOT = 1.8751040687119611


def require_elastica():
    """PyElastica's ``elastica`` module, or an ImportError naming the extra.

    Returns
    -------
    module
        ``elastica``.

    Raises
    ------
    ImportError
        Without PyElastica, with :data:`MISSING_EXTRA` as its message.
    """
    try:
        import elastica  # the optional extra [validation], imported when first needed
    except ImportError:
        raise ImportError(MISSING_EXTRA) from None
    return elastica


@dataclasses.dataclass(frozen=True, eq=False)
class RodDesign:
    """The discretised rod of an n-module robot (what :func:`rod_design` returns).

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    module_length : float
        Arc length l of one module [m].
    bending_stiffness : float
        EI [N m^2].
    torsional_stiffness : float
        GJ [N m^2].
    shear_stiffness : float
        S, the shear and axial stiffness [N].
    radius : float
        Cross-section radius [m] (the carrier's rotary inertia).
    node_s : numpy.ndarray
        Arc length of the nodes (n_elements + 1,) [m]; node 0 at ``-h/2``.
    node_mass : numpy.ndarray
        Inertial mass of each node (n_elements + 1,) [kg].
    weight_mass : numpy.ndarray
        Mass gravity acts on, per node (n_elements + 1,) [kg].
    element_inertia : numpy.ndarray
        Bending rotary inertia of each element (n_elements,) [kg m^2].
    module_tip_nodes : tuple of int
        Node index of each module's tip.
    mass_location : str
        ``"tip"`` or ``"arc_com"``.
    tip_inertia : float
        J_psi added at each module tip [kg m^2] (0: none).
    """

    n_modules: int
    module_length: float
    bending_stiffness: float
    torsional_stiffness: float
    shear_stiffness: float
    radius: float
    node_s: np.ndarray
    node_mass: np.ndarray
    weight_mass: np.ndarray
    element_inertia: np.ndarray
    module_tip_nodes: tuple[int, ...]
    mass_location: str
    tip_inertia: float

    @property
    def n_elements(self) -> int:
        """Number of elements of the rod."""
        return int(self.node_s.size - 1)

    @property
    def element_lengths(self) -> np.ndarray:
        """Rest length of each element (n_elements,) [m]."""
        return np.diff(self.node_s)

    @property
    def length(self) -> float:
        """Length of the robot, n l [m] (from the base at s = 0 to the tip)."""
        return self.n_modules * self.module_length


def _module_elements(n_modules: int, length: float, per_module: int) -> np.ndarray:
    """Node arc lengths: a clamp element of length h = l / (k - 1/2) straddling s = 0 and
    k - 1 more of h in module 1, then k of l / k in each further module."""
    h = length / (per_module - 0.5)
    nodes = [-h / 2, *(h / 2 + h * np.arange(per_module))]
    for i in range(1, n_modules):
        nodes += list(i * length + length / per_module * np.arange(1, per_module + 1))
    return np.asarray(nodes, dtype=float)


def _lump(node_s: np.ndarray, density: np.ndarray) -> np.ndarray:
    """Node masses of a piecewise-constant line density (per element, [kg/m]) counted on
    s >= 0 only, half of each element's share to each of its nodes."""
    inside = np.clip(node_s[1:], 0, None) - np.clip(node_s[:-1], 0, None)
    element_mass = density * inside
    out = np.zeros(node_s.size)
    out[:-1] += element_mass / 2
    out[1:] += element_mass / 2
    return out


def rod_design(params: RobotParams, elements_per_module: int = 20, *,
               n_modules: int | None = None, shear_ratio: float = 1e4,
               carrier_fraction: float = 0.02, tip_inertia: bool = False) -> RodDesign:
    """The rod of the robot ``params`` (module doc), discretised.

    Parameters
    ----------
    params : RobotParams
        The robot; its module values (l, m, k_psi, J_psi, tendon radius as the rod's
        radius) and ``mass_location``.
    elements_per_module : int
        Elements per module k >= 2 (the clamp element counts in module 1).
    n_modules : int, optional
        Number of modules (default ``params.n_modules``).
    shear_ratio : float
        S l^2 / EI, > 0: how much stiffer shear and extension are than bending.
    carrier_fraction : float
        With ``mass_location="tip"``: the carrier's mass per module over m, in (0, 1].
    tip_inertia : bool
        Add J_psi to the bending inertia of each module's last element.

    Returns
    -------
    RodDesign
        The discretised rod.

    Raises
    ------
    ValueError
        For ``elements_per_module`` < 2, ``n_modules`` < 1, a ``shear_ratio`` <= 0 or a
        ``carrier_fraction`` outside (0, 1].
    """
    n = params.n_modules if n_modules is None else n_modules
    if isinstance(elements_per_module, bool) or int(elements_per_module) != elements_per_module \
            or elements_per_module < 2:
        raise ValueError(f"elements_per_module must be an integer >= 2, got "
                         f"{elements_per_module!r}")
    if int(n) != n or n < 1:
        raise ValueError(f"n_modules must be an integer >= 1, got {n!r}")
    if not shear_ratio > 0:
        raise ValueError(f"shear_ratio must be > 0, got {shear_ratio!r}")
    if not 0 < carrier_fraction <= 1:
        raise ValueError(f"carrier_fraction must lie in (0, 1], got {carrier_fraction!r}")
    n, k = int(n), int(elements_per_module)
    l, m = params.length, params.mass
    ei = params.k_psi * l
    node_s = _module_elements(n, l, k)
    mids = 0.5 * (node_s[1:] + node_s[:-1])
    tips = tuple(int(np.argmin(abs(node_s - (i + 1) * l))) for i in range(n))
    if params.mass_location == "tip":
        line = np.full(mids.size, carrier_fraction * m / l)
        node_mass = _lump(node_s, line)
        weight = np.zeros(node_s.size)
        for tip in tips:
            node_mass[tip] += m
            weight[tip] += m
    else:
        line = np.full(mids.size, m / l)
        node_mass = _lump(node_s, line)
        weight = node_mass.copy()
    # the clamped node carries no inertia that matters; keep it positive for PyElastica
    node_mass[0] = max(node_mass[0], node_mass[1:].min())
    r = params.tendon_radius
    element_inertia = line * np.diff(node_s) * r**2 / 4
    j_tip = params.J_psi if tip_inertia else 0.0
    for tip in tips:
        element_inertia[tip - 1] += j_tip
    return RodDesign(n_modules=n, module_length=l, bending_stiffness=ei,
                     torsional_stiffness=ei / (1 + POISSON_RATIO),
                     shear_stiffness=shear_ratio * ei / l**2, radius=r, node_s=node_s,
                     node_mass=node_mass, weight_mass=weight,
                     element_inertia=element_inertia, module_tip_nodes=tips,
                     mass_location=params.mass_location, tip_inertia=j_tip)


@dataclasses.dataclass(eq=False)
class RodState:
    """Configuration of a rod: node positions, element directors, curvatures.

    Parameters
    ----------
    positions : numpy.ndarray
        Node positions (3, n_elements + 1) [m], base frame.
    directors : numpy.ndarray
        Element directors (3, 3, n_elements), rows d1, d2, d3.
    kappa : numpy.ndarray
        Curvature at the interior nodes in the material frame (3, n_elements - 1) [1/m].
    """

    positions: np.ndarray
    directors: np.ndarray
    kappa: np.ndarray


def tip_angle(state: RodState, design: RodDesign) -> float:
    """Bending angle of the rod's tip: its tangent against the base's +z [rad].

    The last element's tangent (its midpoint's) turned on by half its length at the
    curvature of the last interior node.

    Parameters
    ----------
    state : RodState
        The rod's configuration.
    design : RodDesign
        The rod it is a configuration of.

    Returns
    -------
    float
        The angle in [0, pi] [rad].
    """
    tangent = state.directors[2, :, -1]
    last = float(np.hypot(state.kappa[0, -1], state.kappa[1, -1]))
    angle = math.acos(float(np.clip(tangent[2], -1.0, 1.0)))
    return angle + last * design.element_lengths[-1] / 2


@dataclasses.dataclass(eq=False)
class RodCase:
    """One rod of a batch: its design, loads and start.

    Parameters
    ----------
    design : RodDesign
        The rod.
    tip_force : array_like
        Force on the tip node (3,) [N], base frame (fixed direction).
    tip_moment : array_like
        Moment on the last element (3,) [N m], base frame (fixed direction).
    gravity : array_like
        Gravitational acceleration (3,) [m/s^2] in the base frame; acts on
        ``design.weight_mass``.
    force_window : tuple of float
        ``(on, off)`` [s]: the tip force acts for on <= t < off.
    start : RodState or None
        The configuration to start from at rest (None: straight).
    label : str
        A name for tables.
    """

    design: RodDesign
    tip_force: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    tip_moment: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    gravity: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    force_window: tuple[float, float] = (0.0, math.inf)
    start: RodState | None = None
    label: str = ""

    def __post_init__(self) -> None:
        for name in ("tip_force", "tip_moment", "gravity"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ValueError(f"{name} must be a finite vector of shape (3,), got "
                                 f"{getattr(self, name)!r}")
            setattr(self, name, value)

    def load_scale(self) -> float:
        """A force that measures this case's loads [N] (for the residual).

        Returns
        -------
        float
            The largest of |tip force|, |tip moment| / l, the weight and EI / l^2.
        """
        d = self.design
        return max(float(np.linalg.norm(self.tip_force)),
                   float(np.linalg.norm(self.tip_moment)) / d.module_length,
                   float(d.weight_mass.sum() * np.linalg.norm(self.gravity)),
                   d.bending_stiffness / d.module_length**2)


@dataclasses.dataclass(eq=False)
class RelaxationResult:
    """Equilibria of a batch, damped to rest, and how they converged.

    Parameters
    ----------
    states : list of RodState
        Each case's equilibrium.
    converged : numpy.ndarray
        Per case, whether the residual fell below the tolerance (bool).
    times : numpy.ndarray
        Pseudo-times of the convergence checks (K,) [s].
    residual : numpy.ndarray
        Per case and check (R, K): the largest node force and element torque / l
        imbalance over the case's load scale.
    tip_change : numpy.ndarray
        Per case and check (R, K): how far the tip moved since the last check, over l.
    steps : int
        Time steps taken.
    time_step : float
        Time step [s].
    """

    states: list[RodState]
    converged: np.ndarray
    times: np.ndarray
    residual: np.ndarray
    tip_change: np.ndarray
    steps: int
    time_step: float


@dataclasses.dataclass(eq=False)
class RodTrajectory:
    """Module tip positions of every case of a batch over time.

    Parameters
    ----------
    times : numpy.ndarray
        Sample times (T,) [s].
    tips : numpy.ndarray
        Module tip positions (R, T, n_modules_max, 3) [m], base frame (NaN where a case
        has fewer modules).
    time_step : float
        Time step [s].
    steps : int
        Time steps taken.
    """

    times: np.ndarray
    tips: np.ndarray
    time_step: float
    steps: int


@functools.lru_cache(maxsize=1)
def _elastica_types():
    """PyElastica's classes and this module's subclasses of them (built on first use)."""
    ea = require_elastica()

    class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
        """A system collection with clamps, forcing and damping."""

    class BlockClamp(ea.ConstraintBase):
        """Holds node 0 and element 0 of every rod of the block."""

        def __init__(self, batch, **kwargs):
            super().__init__(**kwargs)
            self.batch = batch

        def constrain_values(self, system, time):
            self.batch.clamp_values()

        def constrain_rates(self, system, time):
            self.batch.clamp_rates()

    class BlockLoads(ea.NoForces):
        """Tip forces, tip moments and gravity on every rod of the block."""

        def __init__(self, batch):
            super().__init__()
            self.batch = batch

        def apply_forces(self, system, time=0.0):
            self.batch.apply_loads(float(time))

    class BlockDamper(ea.DamperBase):
        """Exponential damping of every rod's velocities (per-rod rate)."""

        def __init__(self, batch, **kwargs):
            super().__init__(**kwargs)
            self.batch = batch

        def dampen_rates(self, system, time):
            self.batch.damp()

    return ea, Simulator, BlockClamp, BlockLoads, BlockDamper


class RodBatch:
    """Many rods as one PyElastica system, relaxed to equilibrium or run in time.

    Parameters
    ----------
    cases : list of RodCase
        The rods and their loads.
    inertia : {"relaxation", "physical"}
        ``"relaxation"``: fictitious inertia (1 kg per module spread uniformly, a rotary
        inertia that keeps the rotations no faster than the translations) damped at twice
        each rod's unloaded first-mode frequency (critical), for equilibria;
        ``"physical"``: the designs' masses and inertias, undamped.

    Raises
    ------
    ValueError
        For no cases or an unknown ``inertia``.
    ImportError
        Without PyElastica (:data:`MISSING_EXTRA`).
    """

    def __init__(self, cases: list[RodCase], inertia: str = "relaxation"):
        if not cases:
            raise ValueError("cases must hold at least one RodCase")
        if inertia not in _INERTIAS:
            raise ValueError(f"inertia must be one of {_INERTIAS}, got {inertia!r}")
        ea, simulator_type, clamp_type, loads_type, damper_type = _elastica_types()
        self.cases = list(cases)
        self.inertia = inertia
        self.simulator = simulator_type()
        self.rods = [self._rod(ea, case) for case in self.cases]
        for rod in self.rods:
            self.simulator.append(rod)
        first = self.rods[0]
        self.simulator.constrain(first).using(clamp_type, batch=self)
        self.simulator.add_forcing_to(first).using(loads_type, batch=self)
        if inertia == "relaxation":
            self.simulator.dampen(first).using(damper_type, batch=self)
        self.time_step = TIME_STEP_FRACTION / max(self._omega_max(r) for r in self.rods)
        self.ready = False  # finalize applies the constraints once, before the block exists
        self.simulator.finalize()
        self._index_block()
        self.stepper = ea.PositionVerlet()
        self.time = 0.0

    # ------------------------------------------------------------------ building
    def _rod(self, ea, case: RodCase):
        d = case.design
        positions = np.zeros((3, d.node_s.size))
        positions[2] = d.node_s
        area, second = math.pi * d.radius**2, math.pi * d.radius**4 / 4
        young = d.bending_stiffness / second
        shear_modulus = d.torsional_stiffness / (2 * second)
        density = max(d.node_mass.sum(), 1e-12) / (d.length * area)
        rod = ea.CosseratRod.straight_rod(
            d.n_elements, positions[:, 0].copy(), np.array([0.0, 0.0, 1.0]),
            np.array([1.0, 0.0, 0.0]), float(d.node_s[-1] - d.node_s[0]), d.radius, density,
            youngs_modulus=young, shear_modulus=shear_modulus, position=positions)
        for axis in range(3):
            rod.shear_matrix[axis, axis, :] = d.shear_stiffness
        h = d.element_lengths
        if self.inertia == "physical":
            rod.mass[:] = d.node_mass
            bending = d.element_inertia.copy()
        else:
            line = d.n_modules * 1.0 / d.length  # any density: equilibria do not depend on it
            rod.mass[:] = _lump(d.node_s - d.node_s[0], np.full(h.size, line))
            bending = line * h * h**2 / 2  # shear-rotation frequency = axial frequency
        rod.mass_second_moment_of_inertia[:] = 0.0
        rod.inv_mass_second_moment_of_inertia[:] = 0.0
        for axis, value in enumerate((bending, bending, 2 * bending)):
            rod.mass_second_moment_of_inertia[axis, axis, :] = value
            rod.inv_mass_second_moment_of_inertia[axis, axis, :] = 1.0 / value
        if case.start is not None:
            rod.position_collection[:] = case.start.positions
            rod.director_collection[:] = case.start.directors
        return rod

    def _omega_max(self, rod) -> float:
        """A Gershgorin bound of the rod's highest frequency [rad/s]."""
        h = rod.rest_lengths
        s = float(rod.shear_matrix[0, 0, 0])
        ei = float(rod.bend_matrix[0, 0].max())
        voronoi = rod.rest_voronoi_lengths
        spring = np.zeros(rod.mass.size)
        spring[:-1] += 2 * s / h
        spring[1:] += 2 * s / h
        translation = float(np.max((spring + 2 * s) / rod.mass))
        bend = np.zeros(h.size)
        bend[:-1] += 4 * ei / voronoi
        bend[1:] += 4 * ei / voronoi
        inertia = rod.mass_second_moment_of_inertia[0, 0]
        rotation = float(np.max((2 * s * h + bend) / inertia))
        return math.sqrt(max(translation, rotation))

    def _first_mode(self, case: RodCase, rod) -> float:
        """First bending frequency [rad/s] of the unloaded uniform cantilever with the rod's
        mean line density (exact for the relaxation's uniform inertia)."""
        d = case.design
        density = float(rod.mass[1:].sum()) / d.length
        return CANTILEVER_ROOT**2 * math.sqrt(d.bending_stiffness / (density * d.length**4))

    def _index_block(self) -> None:
        blocks = list(self.simulator.final_systems())
        if len(blocks) != 1:
            raise RuntimeError(f"expected one memory block of rods, got {len(blocks)}")
        block = self.block = blocks[0]
        node0 = np.asarray(block.start_idx_in_rod_nodes[: len(self.rods)], dtype=np.intp)
        elem0 = np.asarray(block.start_idx_in_rod_elems[: len(self.rods)], dtype=np.intp)
        for rod, n0 in zip(self.rods, node0):  # the block's order is the rods' order
            if not np.shares_memory(rod.position_collection, block.position_collection) or \
                    not np.array_equal(block.position_collection[:, n0],
                                       rod.position_collection[:, 0]):
                raise RuntimeError("the rods are not laid out in the memory block in order")
        self.base_nodes, self.base_elements = node0, elem0
        self.tip_nodes = np.array([n0 + c.design.n_elements for n0, c in zip(node0, self.cases)])
        self.tip_elements = self.tip_nodes - 1
        self.node_index = [n0 + np.arange(c.design.node_s.size)
                           for n0, c in zip(node0, self.cases)]
        self.element_index = [e0 + np.arange(c.design.n_elements)
                              for e0, c in zip(elem0, self.cases)]
        self.module_tips = [n0 + np.asarray(c.design.module_tip_nodes)
                            for n0, c in zip(node0, self.cases)]
        self.base_positions = block.position_collection[:, node0].copy()
        self.base_directors = block.director_collection[:, :, elem0].copy()
        self.forces = np.stack([c.tip_force for c in self.cases], axis=1)
        self.moments = np.stack([c.tip_moment for c in self.cases], axis=1)
        self.windows = np.array([c.force_window for c in self.cases], dtype=float)
        steady = np.zeros_like(block.position_collection)  # weights and constant tip forces
        for index, case in zip(self.node_index, self.cases):
            steady[:, index] = np.outer(case.gravity, case.design.weight_mass)
        always = (self.windows[:, 0] <= 0) & np.isinf(self.windows[:, 1])
        steady[:, self.tip_nodes[always]] += self.forces[:, always]
        self.steady = steady if np.any(steady) else None
        self.switched = []  # (on, off, the force on the block's nodes) of each timed force
        for k in np.nonzero(~always & np.any(self.forces != 0, axis=0))[0]:
            timed = np.zeros_like(steady)
            timed[:, self.tip_nodes[k]] = self.forces[:, k]
            self.switched.append((self.windows[k, 0], self.windows[k, 1], timed))
        self.twisted = np.nonzero(np.any(self.moments != 0, axis=0))[0]
        self.load_scales = np.array([c.load_scale() for c in self.cases])
        self.first_modes = np.array([self._first_mode(c, r) for c, r in zip(self.cases,
                                                                            self.rods)])
        node_factor = np.ones(block.velocity_collection.shape[1])
        elem_factor = np.ones(block.omega_collection.shape[1])
        for rate, nodes, elems in zip(2 * self.first_modes, self.node_index,
                                      self.element_index):
            node_factor[nodes] = elem_factor[elems] = math.exp(-rate * self.time_step)
        self.node_factor, self.element_factor = node_factor, elem_factor
        self.ready = True

    # ------------------------------------------------------------------ the block hooks
    def clamp_values(self) -> None:
        """Put every rod's node 0 and element 0 back at the clamp."""
        if not self.ready:
            return
        self.block.position_collection[:, self.base_nodes] = self.base_positions
        self.block.director_collection[:, :, self.base_elements] = self.base_directors

    def clamp_rates(self) -> None:
        """Zero the velocities of every rod's node 0 and element 0."""
        if not self.ready:
            return
        self.block.velocity_collection[:, self.base_nodes] = 0.0
        self.block.omega_collection[:, self.base_elements] = 0.0

    def apply_loads(self, time: float) -> None:
        """Add the tip forces, tip moments and weights at ``time``.

        Parameters
        ----------
        time : float
            The time the stage evaluates the loads at [s].
        """
        if not self.ready:
            return
        block = self.block
        if self.steady is not None:
            block.external_forces += self.steady
        for on, off, timed in self.switched:
            if on <= time < off:
                block.external_forces += timed
        if self.twisted.size:
            elements = self.tip_elements[self.twisted]
            directors = block.director_collection[:, :, elements]
            block.external_torques[:, elements] += np.einsum(
                "ijr,jr->ir", directors, self.moments[:, self.twisted])

    def damp(self) -> None:
        """Scale the velocities by each rod's damping factor for one step."""
        if not self.ready:
            return
        self.block.velocity_collection *= self.node_factor
        self.block.omega_collection *= self.element_factor

    # ------------------------------------------------------------------ running
    def _steps(self, count: int) -> None:
        step, sim, dt = self.stepper.step, self.simulator, self.time_step
        t = self.time
        for _ in range(count):
            t = step(sim, t, dt)
        self.time = float(t)
        if not np.all(np.isfinite(self.block.position_collection)):
            raise RuntimeError(f"the rod simulation diverged by t = {self.time:.4g} s "
                               f"(time step {dt:.3g} s)")

    def state(self, index: int) -> RodState:
        """The current configuration of case ``index``.

        Parameters
        ----------
        index : int
            Position of the case in ``cases``.

        Returns
        -------
        RodState
            Copies of its positions, directors and curvatures.
        """
        rod = self.rods[index]
        return RodState(rod.position_collection.copy(), rod.director_collection.copy(),
                        rod.kappa.copy())

    def relax(self, tolerance: float = 1e-7, max_time: float | None = None,
              check_every: int = 500) -> RelaxationResult:
        """Damp every rod to rest under its loads.

        Stops when, for every case, the largest force (and torque / l) imbalance is below
        ``tolerance`` times its load scale, or at ``max_time``.

        Parameters
        ----------
        tolerance : float
            Residual over load scale at which a case counts as at rest.
        max_time : float, optional
            Pseudo-time limit [s] (default 40 periods of the slowest first mode).
        check_every : int
            Steps between convergence checks.

        Returns
        -------
        RelaxationResult
            The equilibria and the convergence history.

        Raises
        ------
        ValueError
            For a batch built with physical inertia.
        RuntimeError
            When the simulation diverges.
        """
        if self.inertia != "relaxation":
            raise ValueError("relax needs a batch built with inertia='relaxation'")
        if max_time is None:
            max_time = 40 * 2 * math.pi / float(self.first_modes.min())
        block = self.block
        times, residuals, changes = [], [], []
        last = block.position_collection[:, self.tip_nodes].copy()
        lengths = np.array([c.design.module_length for c in self.cases])
        while True:
            self._steps(check_every)
            force = block.mass * np.linalg.norm(block.acceleration_collection, axis=0)
            torque = np.linalg.norm(np.einsum("ijk,jk->ik", block.mass_second_moment_of_inertia,
                                              block.alpha_collection), axis=0)
            res = np.array([max(force[n[1:]].max(), torque[e[1:]].max() / lengths[i])
                            for i, (n, e) in enumerate(zip(self.node_index,
                                                           self.element_index))])
            res /= self.load_scales
            tips = block.position_collection[:, self.tip_nodes]
            change = np.linalg.norm(tips - last, axis=0) / lengths
            last = tips.copy()
            times.append(self.time)
            residuals.append(res)
            changes.append(change)
            if np.all(res < tolerance) or self.time >= max_time:
                break
        residual = np.array(residuals).T
        return RelaxationResult(
            states=[self.state(i) for i in range(len(self.cases))],
            converged=residual[:, -1] < tolerance, times=np.array(times), residual=residual,
            tip_change=np.array(changes).T, steps=int(round(self.time / self.time_step)),
            time_step=self.time_step)

    def run(self, duration: float, sample_every: float = 1e-3) -> RodTrajectory:
        """Advance every rod by ``duration`` and sample the module tips.

        Parameters
        ----------
        duration : float
            Time to simulate [s], > 0.
        sample_every : float
            Sampling period of the tips [s] (rounded to whole steps).

        Returns
        -------
        RodTrajectory
            Module tip positions, starting with the state before the first step.

        Raises
        ------
        ValueError
            For a non-positive ``duration`` or ``sample_every``.
        RuntimeError
            When the simulation diverges.
        """
        if not duration > 0 or not sample_every > 0:
            raise ValueError(f"duration and sample_every must be > 0, got {duration!r}, "
                             f"{sample_every!r}")
        per_sample = max(1, int(round(sample_every / self.time_step)))
        samples = int(math.ceil(duration / (per_sample * self.time_step)))
        width = max(c.design.n_modules for c in self.cases)
        tips = np.full((len(self.cases), samples + 1, width, 3), np.nan)
        times = np.zeros(samples + 1)
        start = self.time

        def record(k: int) -> None:
            times[k] = self.time - start
            for i, index in enumerate(self.module_tips):
                tips[i, k, : index.size] = self.block.position_collection[:, index].T

        record(0)
        for k in range(1, samples + 1):
            self._steps(per_sample)
            record(k)
        return RodTrajectory(times, tips, self.time_step, samples * per_sample)
