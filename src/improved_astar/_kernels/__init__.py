"""The compiled core (numba): every hot loop of the library, one module per concept.

Nothing here is public: :mod:`improved_astar.search` and :mod:`improved_astar.smoothing` wrap
these kernels in plain Python APIs and own validation; the kernels trust their inputs.

* :mod:`.grid`: the padded, flattened grid layout every grid kernel shares, node states,
  the 8 moves, heuristics, path traces;
* :mod:`.heap`: the binary heaps of the open lists;
* :mod:`.costs`: eq. 5, the angle cost, compiled (its one home);
* :mod:`.astar` (basic A*, jump point search), :mod:`.paper` (eq. 3-5 literally),
  :mod:`.thetastar`, :mod:`.improved_thetastar` (Theta* with the angle-change penalty),
  :mod:`.visibility` (the penalty solved exactly on the visibility graph of cell centres),
  :mod:`.dijkstra` (landmark distance fields), :mod:`.lattice` (the
  heading lattice and its backward distance search; its layout in :mod:`.lattice_layout`,
  its lazy validity protocol in :mod:`.lattice_lazy`);
* :mod:`.dispatch`: calling a compiled kernel without numba's per-call typing;
* :mod:`.rk4`: the RK4 smoother's integration loop on a grid.

What was measured and kept or dropped is in ``docs/PERFORMANCE.md``.
"""
