"""PDDL in and out: export a job's ground task, import a STRIPS+typing domain and problem as a
job, and Fast Downward as a planner.

* ``names``         report names to legal PDDL names and back
* ``export``        a job's ground task as PDDL (built and printed with the ``pddl`` package)
* ``plans``         PDDL plan files read back into the job's actions
* ``importer``      PDDL domain and problem to operator rules, state, types and goal
* ``places``        where a construct is written in a PDDL file, for error messages
* ``files``         writing an export, or an imported job, to a folder
* ``fast_downward`` Fast Downward as a ``Planner`` (the ``fd`` extra)
"""
