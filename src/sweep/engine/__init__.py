"""The sweep engine: plan -> batches on a backend -> checksummed stores, resumable.

* :mod:`sweep.engine.run` — the driver of ``railsweep run`` (:func:`~sweep.engine.run.build`:
  config -> :class:`sweep.plan.Plan` and the study contexts; :func:`~sweep.engine.run.run`);
* :mod:`sweep.engine.worker` — one batch in a worker (:func:`~sweep.engine.worker.run_batch`);
* :mod:`sweep.engine.search` — which cases of a limit line run (grid or adaptive);
* :mod:`sweep.engine.store` — the Zarr store of one study: template, writes, resume, provenance;
* :mod:`sweep.engine.lock` — one driver per store;
* :mod:`sweep.engine.verify` — check and repair a store;
* :mod:`sweep.engine.single` — single runs (``respond``, ``simulate``) outside the sweep.

The engine knows studies only through :mod:`sweep.studies` (plans and case inputs) and the
objects of :mod:`sweep.plan`; dispatch goes through :mod:`sweep.backends`.
"""
