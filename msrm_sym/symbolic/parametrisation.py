"""Module coordinates: the interface the rest of the model uses, and the paper's (kappa, phi).

Everything downstream (kinematics, dynamics, controllers, code generation) sees a module only
through its *curvature vector* ``(kappa_x, kappa_y) = kappa (cos phi, sin phi)``, its squared
curvature, and the parametrisation's own lumped energies. A second parametrisation
(docs/design.md §5b, curvature-vector coordinates, singularity-free at the straight pose) is a new
subclass here and nothing else changes.
"""

from __future__ import annotations

import abc
import dataclasses
import math

import casadi as ca

#: Tendon angles sigma_j = pi/2 + (j - 1) 2 pi / 3 (docs/design.md §2).
TENDON_ANGLES: tuple[float, float, float] = tuple(
    math.pi / 2 + j * 2 * math.pi / 3 for j in range(3)
)


@dataclasses.dataclass(frozen=True)
class ModuleParams:
    """Symbolic per-module parameters: one block of the parameter vector (params.py).

    Parameters
    ----------
    tendon_radius : casadi.SX
        Distance r of the tendons from the backbone [m].
    length : casadi.SX
        Arc length l of the module [m].
    mass : casadi.SX
        Lumped mass m of the module [kg].
    k_psi : casadi.SX
        Bending stiffness on theta = kappa l [N m/rad].
    k_phi : casadi.SX
        Torsional stiffness on phi [N m/rad].
    J_psi : casadi.SX
        Bending inertia on theta [kg m^2].
    J_phi : casadi.SX
        Torsional inertia on phi [kg m^2].
    damping_psi : casadi.SX
        Viscous damping on theta [N m s].
    damping_phi : casadi.SX
        Viscous damping on phi [N m s].
    """

    tendon_radius: ca.SX
    length: ca.SX
    mass: ca.SX
    k_psi: ca.SX
    k_phi: ca.SX
    J_psi: ca.SX
    J_phi: ca.SX
    damping_psi: ca.SX
    damping_phi: ca.SX


class Parametrisation(abc.ABC):
    """Two coordinates per module and what depends on their choice."""

    #: short name, used in the manifest and the symbol names
    name: str
    #: names of the two coordinates of one module, e.g. ("kappa", "phi")
    coordinate_names: tuple[str, str]
    #: units of the two coordinates
    coordinate_units: tuple[str, str]

    @abc.abstractmethod
    def curvature(self, q_i: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """Curvature vector and squared curvature of a module with coordinates q_i.

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).

        Returns
        -------
        tuple of casadi.SX
            (kappa_x, kappa_y, kappa^2) [1/m, 1/m, 1/m^2].
        """

    def signed_curvature(self, q_i: ca.SX) -> ca.SX | None:
        """A signed curvature kappa [1/m], smooth in q_i, with kappa^2 = curvature(q_i)[2].

        None where the chart has none (|kappa| is not smooth at the straight pose).

        With it the arc's closed forms take theta = kappa l instead of sqrt(kappa^2 l^2), with
        no square root and no division from its derivatives (symbolic/smooth.py).

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).

        Returns
        -------
        casadi.SX or None
            kappa [1/m], or None (the default).
        """
        return None

    @abc.abstractmethod
    def lumped_kinetic_energy(self, q_i: ca.SX, qd_i: ca.SX, p: ModuleParams) -> ca.SX:
        """Kinetic energy of the lumped inertias J_psi, J_phi (Eq. 7, T1) [J].

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        qd_i : casadi.SX
            Their velocities (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            T1 [J].
        """

    @abc.abstractmethod
    def elastic_energy(self, q_i: ca.SX, p: ModuleParams) -> ca.SX:
        """Spring energy (Eq. 6, U1) [J].

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            U1 [J].
        """

    @abc.abstractmethod
    def dissipation(self, q_i: ca.SX, qd_i: ca.SX, p: ModuleParams) -> ca.SX:
        """Rayleigh dissipation function of the viscous damping [W].

        Its qd-gradient is the damping force.

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        qd_i : casadi.SX
            Their velocities (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            The dissipation function [W].
        """

    @abc.abstractmethod
    def from_cables(self, cables: ca.SX, p: ModuleParams) -> ca.SX:
        """Module coordinates (2,) from its three cable lengths (inverse of Eq. 3).

        Parameters
        ----------
        cables : casadi.SX
            The module's three cable lengths (l_1, l_2, l_3) (3,) [m].
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            q_i (2,).
        """


class KappaPhi(Parametrisation):
    """The paper's chart: curvature kappa [1/m] and bending-plane angle phi [rad].

    Singular at kappa = 0 (phi undefined there); the torsional inertia keeps M regular.
    """

    name = "kappa_phi"
    coordinate_names = ("kappa", "phi")
    coordinate_units = ("1/m", "rad")

    def signed_curvature(self, q_i):
        """The curvature coordinate kappa itself [1/m].

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).

        Returns
        -------
        casadi.SX
            kappa = q_i[0] [1/m].
        """
        return q_i[0]

    def curvature(self, q_i):
        """Curvature vector kappa (cos phi, sin phi) and kappa^2 of q_i = (kappa, phi).

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).

        Returns
        -------
        tuple of casadi.SX
            (kappa_x, kappa_y, kappa^2) [1/m, 1/m, 1/m^2].
        """
        kappa, phi = q_i[0], q_i[1]
        return kappa * ca.cos(phi), kappa * ca.sin(phi), kappa * kappa

    def lumped_kinetic_energy(self, q_i, qd_i, p):
        """T1 = 0.5 J_psi (l kappa_dot)^2 + 0.5 J_phi phi_dot^2 (Eq. 7) [J].

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        qd_i : casadi.SX
            Their velocities (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            T1 [J].
        """
        theta_dot = p.length * qd_i[0]
        return 0.5 * p.J_psi * theta_dot**2 + 0.5 * p.J_phi * qd_i[1] ** 2

    def elastic_energy(self, q_i, p):
        """U1 = 0.5 k_psi (kappa l)^2 + 0.5 k_phi phi^2 (Eq. 6) [J].

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            U1 [J].
        """
        theta = p.length * q_i[0]
        return 0.5 * p.k_psi * theta**2 + 0.5 * p.k_phi * q_i[1] ** 2

    def dissipation(self, q_i, qd_i, p):
        """0.5 damping_psi (l kappa_dot)^2 + 0.5 damping_phi phi_dot^2 [W].

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        qd_i : casadi.SX
            Their velocities (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            The Rayleigh dissipation function [W].
        """
        theta_dot = p.length * qd_i[0]
        return 0.5 * p.damping_psi * theta_dot**2 + 0.5 * p.damping_phi * qd_i[1] ** 2

    def from_cables(self, cables, p):
        """(kappa, phi) from the three cable lengths (Eq. 3 inverse, atan2 quadrant).

        Parameters
        ----------
        cables : casadi.SX
            The module's three cable lengths (l_1, l_2, l_3) (3,) [m].
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            (kappa [1/m], phi [rad]), (2,).
        """
        l1, l2, l3 = cables[0], cables[1], cables[2]
        # Difference form of the radicand: the expanded one of Eq. 3 cancels digits.
        radicand = 0.5 * ((l1 - l2) ** 2 + (l2 - l3) ** 2 + (l3 - l1) ** 2)
        kappa = 2.0 * ca.sqrt(radicand) / (p.tendon_radius * (l1 + l2 + l3))
        # atan2 keeps the quadrant that Eq. 3's atan loses; sign convention of docs/design.md §2.
        phi = ca.atan2(math.sqrt(3.0) * (l2 + l3 - 2.0 * l1), 3.0 * (l2 - l3))
        return ca.vertcat(kappa, phi)


class CurvatureVector(Parametrisation):
    """Singularity-free coordinates (docs/design.md §5b): the curvature vector.

    (kappa_x, kappa_y) = kappa (cos phi, sin phi) [1/m, 1/m], as in Della Santina et al. 2020.

    Its Jacobian has full rank at the straight pose. The paper's torsion terms
    (0.5 k_phi phi^2, 0.5 J_phi phidot^2) have no meaning here (phi is undefined when
    straight), so this model has bending energy and bending inertia only:
    U1 = 0.5 k_psi l^2 |kappa|^2, T1 = 0.5 J_psi l^2 |kappa_dot|^2 (and k_phi, J_phi,
    damping_phi are unused).
    """

    name = "curvature_vector"
    coordinate_names = ("kappa_x", "kappa_y")
    coordinate_units = ("1/m", "1/m")

    def curvature(self, q_i):
        """The coordinates themselves, (kappa_x, kappa_y), and their squared norm.

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).

        Returns
        -------
        tuple of casadi.SX
            (kappa_x, kappa_y, kappa_x^2 + kappa_y^2) [1/m, 1/m, 1/m^2].
        """
        return q_i[0], q_i[1], q_i[0] ** 2 + q_i[1] ** 2

    def lumped_kinetic_energy(self, q_i, qd_i, p):
        """T1 = 0.5 J_psi l^2 |kappa_dot|^2 [J] (no torsional inertia in this chart).

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        qd_i : casadi.SX
            Their velocities (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            T1 [J].
        """
        return 0.5 * p.J_psi * p.length**2 * (qd_i[0] ** 2 + qd_i[1] ** 2)

    def elastic_energy(self, q_i, p):
        """U1 = 0.5 k_psi l^2 |kappa|^2 [J] (no torsion spring in this chart).

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            U1 [J].
        """
        return 0.5 * p.k_psi * p.length**2 * (q_i[0] ** 2 + q_i[1] ** 2)

    def dissipation(self, q_i, qd_i, p):
        """0.5 damping_psi l^2 |kappa_dot|^2 [W] (damping_phi is unused).

        Parameters
        ----------
        q_i : casadi.SX
            The module's two coordinates (2,).
        qd_i : casadi.SX
            Their velocities (2,).
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            The Rayleigh dissipation function [W].
        """
        return 0.5 * p.damping_psi * p.length**2 * (qd_i[0] ** 2 + qd_i[1] ** 2)

    def from_cables(self, cables, p):
        """(kappa_x, kappa_y) from the three cable lengths (Eq. 3 inverse, linear here).

        The arc length is taken as the mean cable length.

        Parameters
        ----------
        cables : casadi.SX
            The module's three cable lengths (l_1, l_2, l_3) (3,) [m].
        p : ModuleParams
            The module's parameter block.

        Returns
        -------
        casadi.SX
            (kappa_x, kappa_y) [1/m], (2,).
        """
        l1, l2, l3 = cables[0], cables[1], cables[2]
        length = (l1 + l2 + l3) / 3.0  # the cable map is linear in the curvature vector
        kappa_x = (l2 - l3) / (math.sqrt(3.0) * length * p.tendon_radius)
        kappa_y = (l2 + l3 - 2.0 * l1) / (3.0 * length * p.tendon_radius)
        return ca.vertcat(kappa_x, kappa_y)


PARAMETRISATIONS: dict[str, type[Parametrisation]] = {
    KappaPhi.name: KappaPhi,
    CurvatureVector.name: CurvatureVector,
}


def get_parametrisation(name: str) -> Parametrisation:
    """The parametrisation registered under ``name``.

    Parameters
    ----------
    name : {"kappa_phi", "curvature_vector"}
        A key of :data:`PARAMETRISATIONS`.

    Returns
    -------
    Parametrisation
        A new instance of the registered class.

    Raises
    ------
    ValueError
        If ``name`` is not registered.
    """
    try:
        return PARAMETRISATIONS[name]()
    except KeyError:
        raise ValueError(
            f"unknown parametrisation {name!r}; valid choices: {sorted(PARAMETRISATIONS)}"
        ) from None
