"""The Dynamic Task Allocator (DTA): who does each subtask of the job, the human or the robot.

``resources`` reads the resources and their capability parameters (3.1); ``estimates`` turns
them into each resource's expected time and probability of success on a subtask; ``policies``
holds the allocation policies by name; ``allocator`` allocates a task tree (2.3.8) exactly
over the whole sequence on the one arm, honours the human's overrides and reallocates at
run time (3.2.1).
"""
