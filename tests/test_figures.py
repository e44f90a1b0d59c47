import numpy as np

from deltagas.figures import FIGURES, figure_data


def test_figure_data_curves_and_panels():
    data = figure_data(alphas=np.linspace(0.3, 1.0, 8))
    assert set(data) == set(FIGURES)
    # printed and verified forms coincide for eta (Figs. 2, 3, 7) and differ where nu_kappa or chi enter
    for name in ("fig2", "fig3", "fig7"):
        assert {s.panel for s in data[name]} == {""}
    for name in ("fig1", "fig4", "fig5", "fig6", "fig8", "fig9"):
        assert {s.panel for s in data[name]} == {"verified", "seed"}
    # blue dots at the steady states lie on the curves
    for s in data["fig3"]:
        if s.kind == "point":
            line = next(t for t in data["fig3"] if t.kind == "line" and t.name == s.name.replace("steady ", ""))
            assert np.interp(s.x[0], line.x, line.y) == np.float64(s.y[0]) or abs(
                np.interp(s.x[0], line.x, line.y) - s.y[0]) < 1e-6
    # Fig. 2: the three trajectories of the seed and the normal solution
    names = [s.name for s in data["fig2"]]
    assert sum(n.startswith("trajectory") for n in names) == 3 and "normal solution" in names
    for s in data.values():
        for t in s:
            if t.kind == "line":
                assert np.all(np.isfinite(t.y))
