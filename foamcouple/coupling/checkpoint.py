"""The coupled run's checkpoint and iteration journal in a case (:mod:`foamcouple.resume`): after each outer
iteration the tracker state, the sources and the history are written atomically; a restart removes what an
interrupted iteration left (time directories newer than the checkpoint) and repeats only that iteration."""

from __future__ import annotations

import numpy as np

from foamcouple import resume
from foamcouple.case import Case
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.modulation import MODULATION_MODELS
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

#: the loop's own arrays besides the tracker's state and the ``previous_*`` values
ARRAYS = ("force", "sp")
TURBULENCE_ARRAYS = ("sk", "sk_sp", "seps", "seps_sp")  # with coupling.turbulence_modulation


class Checkpoint:
    """The checkpoint and the journal of the coupled run of ``scene`` in ``case``."""

    def __init__(self, scene: Scene, case: Case, mesh: AxisymmetricMesh) -> None:
        self.scene, self.case, self.mesh = scene, case, mesh

    def begin(self, iteration: int, gas_time: str) -> None:
        """Journal: outer iteration ``iteration`` starts from the gas at ``gas_time``."""
        self.case.begin_iteration(iteration, gas_time)

    def save(self, meta: dict, arrays: dict[str, np.ndarray]) -> None:
        """The checkpoint (``meta`` gets the scene's fingerprint and the number of the tracker's counters), then
        the journal's end of the iteration."""
        meta = meta | {"fingerprint": resume.scene_fingerprint(self.scene), "n_counters": len(arrays["counters"])}
        self.case.write_checkpoint(meta, arrays)
        self.case.end_iteration()

    def load(self) -> tuple[dict, dict[str, np.ndarray]] | None:
        """The validated checkpoint's (meta, arrays) (None without one), after removing what an interrupted
        iteration left; a case with coupled results but no checkpoint is refused (:mod:`foamcouple.resume`), and
        one whose counters are not the tracker's."""
        names = set(Tracker.state_names()) | set(ARRAYS)
        if MODULATION_MODELS.pick(self.scene.coupling.turbulence_modulation).active:
            names |= set(TURBULENCE_ARRAYS)
        loaded = self.case.read_checkpoint(fingerprint=resume.scene_fingerprint(self.scene),
                                           n_cells=self.mesh.n_cells, array_names=names, n_rows=self.mesh.cells_axial)
        if loaded is None:
            resume.refuse_orphan_results(self.case)
            resume.clean_interrupted(self.case, self.case.times[0].name)
            return None
        if loaded[0]["n_counters"] != Tracker.counter_count():
            raise self.case.checkpoint_damaged("the counters do not fit the tracker")
        resume.clean_interrupted(self.case, loaded[0]["gas_time"])
        return loaded
