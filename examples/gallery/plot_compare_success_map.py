"""
Which controller for which friction: ``compare``'s success map
==============================================================

``ppr.compare`` runs controllers on Table 1's plant under each friction model (LuGre,
elasto-plastic, stiction spring, GMS), on steps from rest of 9 sizes from 5 um to 0.5 mm in
both directions, with the static and Coulomb levels and the contact stiffness of every trial
drawn within +-10 %. Trial i meets the same table in every cell. A trial counts as settled
when the true position reaches and keeps ``|e| <= 1 um`` within 2 s.

The full run (``ppr compare``, 56 trials per signed step) takes about 3 minutes; here three
of the built-in controllers and two trials per signed step (36 per cell) keep it to seconds,
so the shares below have wide intervals: the table prints them.
"""

import ppr
from ppr.comparison.figures import success_map

c = ppr.compare(
    builtin=["PPR (Table 2)", "PID (1, 10, 0.003)", "LuGre observer + PD (tuned)"],
    trials_per_step=2,
    seed=0,
)

# %%
# The table: per controller and friction model the share settled with its 95 % interval,
# the median and 95th-percentile settling time ("never" where it falls on trials that never
# settle), the overshoot, the final error and the longest stuck period.
print(c.table())

# %%
# The success map: one panel per controller, the share of trials settled for each signed
# step (columns) and friction model (rows). ``success_map`` draws on a matplotlib ``Figure``
# without pyplot (``ppr.comparison.write(c, folder)`` saves it as ``success_map.png``); the gallery shows
# figures that pyplot manages, so the image is shown through pyplot here.
import io

import matplotlib.pyplot as plt

fig = success_map(c)
buffer = io.BytesIO()
fig.savefig(buffer, format="png", dpi=110)
buffer.seek(0)
image = plt.imread(buffer)
shown = plt.figure(figsize=(image.shape[1] / 110, image.shape[0] / 110))
ax = shown.add_axes((0, 0, 1, 1))
ax.imshow(image)
ax.set_axis_off()
