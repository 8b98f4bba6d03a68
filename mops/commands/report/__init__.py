"""``mops report``: the generic report of a run folder (``report/``), module by module.

* :mod:`~mops.commands.report.write`: :func:`~mops.commands.report.write.write_report`, the whole report
  (and the live part of it);
* :mod:`~mops.commands.report.live`: :class:`~mops.commands.report.live.LiveReport`, the report rewritten
  while ``mops run`` goes;
* :mod:`~mops.commands.report.tables`: the markdown tables (steps, criteria, evaluations);
* :mod:`~mops.commands.report.parcoords`: the interactive parallel coordinates (plotly) and the ranges
  brushed on them;
* :mod:`~mops.commands.report.grouped`: parallel coordinates grouped by set-up (thesis Fig. 6.12), plotly
  and PNG;
* :mod:`~mops.commands.report.convergence`: the min-max value over the evaluations;
* :mod:`~mops.commands.report.pngs`: the PNGs of the scaled criteria and the convergence;
* :mod:`~mops.commands.report.page`: ``index.html``, the one page of the report;
* :mod:`~mops.commands.report.style`: colours and sizes the figures share;
  :mod:`~mops.commands.report.files`: atomic writes.
"""
