"""The report's figures, one module per figure (matplotlib, Agg, PNG).

Every figure function takes plain arrays (never a run directory) and a path, writes one PNG and returns
the path; :mod:`pipeline.report` gathers the arrays from the stage artifacts.

==========================  ============================================================================
``accuracy``                experiment 1, the paper's Figure 3: demonstration vs each method, per kernel count
``accuracy_summary``        experiment 1: MSE of every method over all shapes (box plot, log scale)
``styles``                  experiment 2, Figure 6: 'a' in the centre, the grown styles every 5 increments
``interpolation``           experiment 2: the blend of two styles by (30) over alpha in [0, 1]
``drawing``                 experiment 2, Figure 5b: the learned letters as drawn by the simulated arm
``obstacle_growth``         experiment 3, Figure 8b: every increment from the 1-block to the 2-/3-block skills
``obstacle_targets``        experiment 3, Figures 8c/8d: the skills generalised to the nine targets
                            (top, side)
``growth``                  every experiment: Algorithm 1's error e per increment
``own_skill``               one's own skill (``exp.report=skill``): demonstration, skill and executed paths
                            in the demonstration's frame, and their distance from it over time
``log_overview``            ``python -m pipeline.tools.inspect_logs``: a recording's position, button and
                            demonstrations
``skill_history``           ``python -m pipeline.skills history``: e per increment across a stored skill's
                            versions, and its network size and first-second error per version
==========================  ============================================================================
"""
