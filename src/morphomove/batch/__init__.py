"""Batches of trials on all local cores or a cluster, through one runner.

A trial is a :class:`~morphomove.batch.trial.TrialSpec` of a kind
(:mod:`~morphomove.batch.kinds`, the built-ins ``walk``, ``plan``, ``flight`` and ``compare`` in
:mod:`~morphomove.batch.builtin_kinds`); every batch command (``compare``, ``experiment NAME``,
``sweep``) submits its specs to :func:`~morphomove.batch.backends.run_trials`, which runs them
on an engine (:mod:`~morphomove.batch.backends`: a process pool locally, Ray, Dask) and keeps
them for ``--resume`` (:mod:`~morphomove.batch.cache`). Seeds come from one root
(:mod:`~morphomove.batch.seeds`); the tables over seeds are :mod:`~morphomove.batch.tables`,
the experiments :mod:`~morphomove.batch.experiments`, the planner comparison
:mod:`~morphomove.batch.compare`; parameter sweeps are :mod:`~morphomove.batch.sweep` (results
in :mod:`~morphomove.batch.store`, statistics in :mod:`~morphomove.batch.summary`). Their JSON
carries :data:`~morphomove.versioning.SCHEMA_VERSION`.

Layer: above ``mission`` (a trial runs an experiment or a plan), below ``viz`` and ``cli``.
"""
