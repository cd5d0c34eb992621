"""Recovery from task execution problems (3.3): plan fixes, plan kernels, complete replanning.

Pure library code, called by the Automated Monitor once the human has answered *replan*
(3.2.1); it neither waits for nor sends anything. Program flow of one recovery::

    violated EMT condition, current world model, current plan, interrupted subtask
      -> fixes.PlanFixes.recognise     the problem event p_k of P and its instantiated fix F_k
      -> kernel.replay_suffix          does F_k + the rest of the plan replay to the goal?
      -> kernel.latest_kernel          else: the latest point of the old plan still valid
      -> planners.PLANNERS[planner]    else: a complete replan from the current world
      => repair.Recovery               kind, the new remainder of the plan, reason, seconds

``fixes`` reads the problem events P and plan fixes FX (``recovery.toml``); ``kernel`` finds
the triangle-table kernels of a plan (STRIPS/PLANEX, Fikes, Hart and Nilsson 1972) by one
backward regression; ``repair`` chooses between fix, kernel and replan.
"""
