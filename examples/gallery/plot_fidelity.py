"""
The fidelity of the simulated table: claims C1-C7
=================================================

``ppr.fidelity`` states seven claims the paper's evidence makes about its table, with
thresholds, and decides each on simulated evidence. This example decides them on Table 1 +
LuGre at its nominal parameters (one table, computed here), then shows the recorded robust
scores of every preset (16 neighbours within +-5 % of every friction parameter x 8 tables,
recorded by ``python -m ppr.fidelity.rescore``; a claim holds when it holds at the preset's
nominal point and on at least 50 % of the draws, and at the stretch with 90 % or more).
"""

import matplotlib.pyplot as plt
import numpy as np

import ppr
from ppr import fidelity
from ppr.fidelity import recording

evidence = fidelity.gather(ppr.Plant.paper())
for claim in fidelity.CLAIMS:
    value = claim.decide(evidence)
    verdict = "holds" if value.holds else "misses"
    print(f"{claim.id} {verdict:>6}: {claim.statement}\n          {value.detail}")

# %%
# The recorded robust scores: the pass rate of every claim for every preset (the paper
# preset, the friction families calibrated to the claims, and ``gms_keeps_table1``, which keeps
# every printed value of Table 1). ``recording.stale`` lists what no longer matches the
# installed code; an empty list means the recording is current.
scores = recording.load()
print("scored", scores["scored_utc"], "with ppr", scores["ppr_version"],
      "; stale:", recording.stale(scores))
names = sorted(scores["presets"])
ids = [c.id for c in fidelity.CLAIMS]
rates = np.array([[next(c["pass_rate"] for c in scores["presets"][n]["claims"] if c["id"] == i)
                   for i in ids] for n in names])
for n in names:
    entry = scores["presets"][n]
    print(f"{n:>16}: holds {entry['claims_holding']}, at the stretch {entry['claims_holding_stretch']}")

fig, ax = plt.subplots(figsize=(7, 4))
im = ax.imshow(100 * rates, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
ax.set_xticks(range(len(ids)), ids)
ax.set_yticks(range(len(names)), names)
for (row, col), rate in np.ndenumerate(rates):
    ax.text(col, row, f"{100 * rate:.0f}", ha="center", va="center", fontsize=8)
fig.colorbar(im, ax=ax, label="pass rate [%] (holds: nominal and >= 50; stretch >= 90)")
ax.set_title("robust pass rates, recorded")
fig.tight_layout()
