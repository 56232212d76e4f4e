"""Batches of trials on all local cores or a cluster: one trial function
(:mod:`~morphomove.batch.trial`), seeds from one root (:mod:`~morphomove.batch.seeds`), the
engines (:mod:`~morphomove.batch.backends`: a process pool locally, Ray, Dask), the paper's
tables over seeds (:mod:`~morphomove.batch.tables`) and parameter sweeps
(:mod:`~morphomove.batch.sweep`, results in :mod:`~morphomove.batch.store`, statistics in
:mod:`~morphomove.batch.summary`).

Layer: above ``mission`` (a trial runs an experiment or a plan), below ``viz`` and ``cli``.
"""
