"""The run's report: ``report.md`` with the tables of ``scores.csv`` and the experiment's figures.

The report only presents: every number it shows is read from the artifacts of the stages before it
(the checks of the paper's claims among them, which the ``score`` stage computes into ``scores.csv``),
so that the report and ``scores.csv`` can never disagree.  Entry point: :func:`pipeline.report.build.build`.

=================  ================================================================================
module             job
=================  ================================================================================
``markdown``       number formatting, tables, figure links of the run-directory copy
``provenance``     the command line and the code's git state in the header
``accuracy``       experiment 1 (``kind=self``): MSE tables, the paper's ordering, Figure 3
``styles``         experiment 2 (``kind=styles``): MSE ratios, blend continuity, Figures 6 and 5b
``obstacle``       experiment 3 (``kind=transfer``): plan clearance, Figures 8 a-d
``simulation``     the simulated runs' table, the simulate stage's warnings, experiment 3's claim
``skill_records``  one's own skill (``exp.report=skill``): its fits, growth and runs, from the artifacts
``advice``         one's own skill: the verdict against the bounds, and the config keys to change
``own_skill``      one's own skill: the section, verdict first, its tables and ``skill_<case>.png``
``build``          the whole report: header, the experiment's section, growth, simulation, scores, config
=================  ================================================================================
"""
