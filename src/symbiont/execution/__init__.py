"""Running a job: the executive, the modules on the bus, and the simulated cell (issue 4)."""
