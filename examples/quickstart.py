import matplotlib.pyplot as plt

import cpfleet

mission = cpfleet.load_preset("demo", robots=2)  # or "problem_1" ... "problem_6" (Table 1)
result = cpfleet.solve(mission, mode="ga", time_limit=5, seed=0, workers=2)  # ga: goal allocation
print(result.summary())  # status, makespan, proven lower bound, gap, plan validity
result.write_plan("plan.txt")  # a PDDL2.1 timed plan, checked by cpfleet's checker
cpfleet.plot_gantt(result, mission)  # every plot takes (solution, mission), returns its Axes
plt.savefig("gantt.png")
