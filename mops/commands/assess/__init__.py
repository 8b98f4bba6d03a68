"""``mops assess RUN_DIR``: the certification assessment of a run's final design (thesis Sec. 6.7, Fig. 6.18).

* :mod:`~mops.commands.assess.normal`: :func:`~mops.commands.assess.normal.assess`, the normal-model
  assessment on Monte Carlo landings (the GPD tail limit beside) and the landings closest to each limit;
* :mod:`~mops.commands.assess.subset`: :func:`~mops.commands.assess.subset.assess_subset`
  (``--method subset``), each quantity's probability of passing its limit by subset simulation
  (docs/rare-events.md); :mod:`~mops.commands.assess.landings` keeps its landings on disk,
  :mod:`~mops.commands.assess.budget` plans its estimates, :mod:`~mops.commands.assess.memory` sizes
  how many run at once;
* :mod:`~mops.commands.assess.figure`: the exceedance panels (thesis Fig. 6.18);
* :mod:`~mops.commands.assess.tables`: the tables of limits, of the closest landings, of the subset estimates;
* :mod:`~mops.commands.assess.files`: ``RUN_DIR/assess/`` (:func:`~mops.commands.assess.files.write`,
  :func:`~mops.commands.assess.files.write_subset`);
* :mod:`~mops.commands.assess.folder`: the run folder's assessment block and last completed step.

The analysis result must give ``result[sample]`` (one value per landing, landings 0 .. n - 1 of the
seed) and, where it flags them, ``result.failed``; this package imports nothing from ``criteria``,
``models`` or ``setups``.
"""
