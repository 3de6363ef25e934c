"""Parameter sweeps on Dask: the spec (:mod:`~dualarm.study.sweep.spec`) and its axes
(:mod:`~dualarm.study.sweep.axes`), the cases (:mod:`~dualarm.study.sweep.cases`), the engine
(:mod:`~dualarm.study.sweep.run`) and the table (:mod:`~dualarm.study.sweep.table`)."""
