"""The contracts between the stages: for every stage, the files it writes, the typed records in them,
and how to save and load them.

A stage reads the artifacts of the stages before it only through these modules, and never imports
another stage.  The checks, the report and the recording read artifacts the same way.

=================  ==========================================================================
module             written by (read by)
=================  ==========================================================================
``stage``          the :class:`~pipeline.contracts.stage.StageContext` every stage receives
``demos``          ``ingest``: the demonstrations cut from the logs
``plan``           ``align``: aligned demonstrations and the experiment's tasks
``rollouts``       ``fit_dmp`` and ``grow_idmp``: every method's rollout against its target
``models``         ``fit_dmp`` and ``grow_idmp``: which model file holds which case's model
``runs``           ``simulate``: the executed runs, their arrays and the carried network
``scores``         ``score``: the tidy ``scores.csv`` and ``metrics.json``
``report``         ``report``: ``report.md`` and its figures
=================  ==========================================================================
"""
