"""Notebook-style example: sweep the spring over (k, L_s) for a fixed task cylinder, pick the
design by the paper's rule, and plot T_min over (k, L_s) with the T_min = f_min contour.

    pip install ./python matplotlib
    python python/examples/design.py          # writes design_t_min.png
"""

import numpy as np

import wsmap

k = np.linspace(200, 6000, 59)        # N/m
ls = np.linspace(0.3, 1.5, 61)        # m
fmin = 10.0
r = wsmap.sweep(k, ls, task="cylinder:r=0.15,top=0.75,bottom=0.85", grid=16, fmin=fmin, min_height=0.05)

best = r["optimum"]
if best is None:
    print("no (k, L_s) meets the rule")
else:
    print(f"optimum: k = {best['k']:.0f} N/m, L_s = {best['ls']:.3f} m, "
          f"T_min = {best['t_min']:.2f} N, T_max = {best['t_max']:.2f} N")

# Rows are L_s-major (L_s outer, k inner): reshape to (n_ls, n_k).
t_min = r["t_min"].reshape(len(ls), len(k))

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("no figure: matplotlib is not installed (pip install matplotlib)")
    raise SystemExit(0)

fig, ax = plt.subplots(figsize=(7, 5))
# Diverging colours centred on f_min: slack designs red, feasible ones blue.
norm = matplotlib.colors.TwoSlopeNorm(vmin=min(t_min.min(), fmin - 1), vcenter=fmin, vmax=max(t_min.max(), fmin + 1))
cs = ax.contourf(k, ls, t_min, levels=30, cmap="RdBu", norm=norm)
ax.contour(k, ls, t_min, levels=[fmin], colors="k", linewidths=1.5)
if best is not None:
    ax.plot(best["k"], best["ls"], "k*", markersize=12, label="optimum")
    ax.legend()
fig.colorbar(cs, label="T_min over the task, N")
ax.set_xlabel("k, N/m")
ax.set_ylabel("L_s, m")
ax.set_title(f"T_min over (k, L_s); black line: T_min = f_min = {fmin} N")
fig.savefig("design_t_min.png", dpi=120)
print("wrote design_t_min.png")
