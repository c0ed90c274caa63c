"""The coupled run's range guards (issue 9): wall-cell y+, alpha beyond the model's range or beyond
``collisions.alpha_max``, a time step longer than a cell crossing, nanbu_babovsky's one-sided bias; each
warning said once per run."""

from __future__ import annotations

import warnings

import numpy as np

from foamcouple.collider import ring_one_sided_bias_warning
from foamcouple.coupling.window import WindowResult
from foamcouple.errors import WARNING_PREFIX, FoamcoupleError, warn
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene

YPLUS_RANGE = (30, 300)  # where standard wall functions hold
DILUTE_LIMIT = 0.05  # alpha above which a gas without (1 - alpha) and g0 = none are out of their range


class Guards:
    """The warnings and the stop of one coupled run."""

    def __init__(self, scene: Scene, mesh: AxisymmetricMesh) -> None:
        self.scene, self.mesh = scene, mesh
        self._warned = self._warned_dense = self._warned_dt = False

    def wall_cells(self, gas: GasField) -> None:
        """Warn when the wall cells' y+ (from the wall functions' u_tau = C_mu^{1/4} k^{1/2}) leaves 30-300
        over more than the first and last tenth of the riser (the log law the wall functions assume)."""
        if self.scene.gas.model != "kEpsilon":
            return
        mesh = self.mesh
        nr = mesh.cells_radial
        y = mesh.radius - 0.5 * (mesh.r_faces[-1] + mesh.r_faces[-2])
        u_tau = self.scene.dispersion.C_mu**0.25 * np.sqrt(np.maximum(gas.k[nr - 1::nr], 0.0))
        low, high = np.percentile(y * u_tau / self.scene.gas.kinematic_viscosity, [10, 90])
        if low < YPLUS_RANGE[0] or high > YPLUS_RANGE[1]:
            warnings.warn(f"wall-cell y+ spans {low:.3g}-{high:.3g} (10-90 % of the rows), outside the "
                          f"{YPLUS_RANGE[0]}-{YPLUS_RANGE[1]} the wall functions assume: change "
                          "geometry.cells_radial or geometry.radial_grading", stacklevel=3)

    def one_sided(self, window: WindowResult, parcel_weight: float) -> None:
        """nanbu_babovsky's one-sided updates undercount collisions where parcels stay long in dense cells
        (:func:`foamcouple.collider.ring_one_sided_bias_warning`): say so once."""
        if self._warned or not self.scene.has_collisions:
            return
        collisions = self.scene.collisions
        warning = ring_one_sided_bias_warning(
            collisions.scheme, self.mesh, parcel_weight, window.number_density, window.collision_rate,
            window.granular_temperature, window.velocity, alpha=window.alpha, restitution=collisions.restitution)
        if warning:
            warn(warning.removeprefix(WARNING_PREFIX))
            self._warned = True

    def check_range(self, window: WindowResult) -> None:
        """Alpha beyond the model's range warns, beyond collisions.alpha_max stops the run; a time step longer
        than a cell crossing warns (statistics and sources are path integrals, but the gas and the collisions
        are sampled once per step)."""
        scene = self.scene
        alpha_max = float(np.max(window.alpha))
        if alpha_max > scene.collisions.alpha_max:
            raise FoamcoupleError(f"cells reached alpha = {alpha_max:.3g} > collisions.alpha_max = "
                                  f"{scene.collisions.alpha_max:g}: lower particles.mass_flux")
        inlet = scene.particles.mass_flux / (scene.particles.density * max(scene.particles.velocity, 1e-300))
        if max(alpha_max, inlet) > DILUTE_LIMIT and not self._warned_dense:
            warnings.warn(f"alpha reaches {max(alpha_max, inlet):.3g} (inlet {inlet:.3g}), above {DILUTE_LIMIT:g}: "
                          "the gas does not see (1 - alpha) and collisions.g0 = "
                          f"'{scene.collisions.g0}'; lower particles.mass_flux or set collisions.g0", stacklevel=3)
            self._warned_dense = True
        dz = self.mesh.length / self.mesh.cells_axial
        crossing = dz / max(float(np.max(np.abs(window.velocity[:, 2]))), 1e-300)
        if scene.particles.dt > crossing and not self._warned_dt:
            warnings.warn(f"particles.dt = {scene.particles.dt:g} s exceeds the shortest cell crossing time "
                          f"dz/|v_p| = {crossing:.3g} s: lower particles.dt", stacklevel=3)
            self._warned_dt = True
