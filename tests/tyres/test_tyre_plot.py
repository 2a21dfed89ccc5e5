"""Figure 4 helper: layout, data and headless rendering."""

import io
import math

import numpy as np
import pytest

from tyres import PAPER_COEFFICIENTS, make_tyre, plot_characteristics

import matplotlib  # noqa: E402,F401  (a core dependency)


def _labelled_lines(ax, labels):
    return {ln.get_label(): ln for ln in ax.get_lines() if ln.get_label() in labels}


def test_figure4_layout_and_data():
    tyres = {"linear": make_tyre("linear", PAPER_COEFFICIENTS), "nonlinear": make_tyre("paper", PAPER_COEFFICIENTS)}
    fig, axes = plot_characteristics(tyres, alpha_max_deg=10.0, gamma_max_deg=60.0, n_points=201)
    assert axes.shape == (2, 2)
    for ax in axes.flat:
        assert set(_labelled_lines(ax, tyres)) == set(tyres)
    assert "deg" in axes[0, 0].get_xlabel() and "gamma" in axes[0, 0].get_xlabel()
    assert "alpha" in axes[0, 1].get_xlabel() and "[m]" in axes[1, 1].get_ylabel()

    # side-slip force panel of the nonlinear tyre: eq. 7 at 5 deg
    line = _labelled_lines(axes[0, 1], tyres)["nonlinear"]
    x, y = line.get_xdata(), line.get_ydata()
    assert x.min() == -10.0 and x.max() == 10.0
    i = int(np.argmin(abs(x - 5.0)))
    assert x[i] == pytest.approx(5.0)
    assert y[i] == pytest.approx(0.62 * math.tanh(13.751 * math.radians(5.0) / 0.62), rel=1e-12)
    # twisting-torque panel of the linear tyre: C_mgamma * gamma at the end point
    line = _labelled_lines(axes[1, 0], tyres)["linear"]
    assert line.get_ydata()[-1] == pytest.approx(0.0344 * math.radians(60.0), rel=1e-12)

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"


def test_accepts_existing_axes_and_rejects_bad_ones():
    from matplotlib.figure import Figure

    fig = Figure()
    axes = fig.subplots(2, 2)
    fig2, axes2 = plot_characteristics({"paper": make_tyre("paper", PAPER_COEFFICIENTS)}, ax=axes)
    assert fig2 is fig and axes2[1, 1] is axes[1, 1]
    with pytest.raises(ValueError, match="2x2"):
        plot_characteristics({"paper": make_tyre("paper", PAPER_COEFFICIENTS)}, ax=fig.subplots(1, 2))
    with pytest.raises(ValueError, match="non-empty"):
        plot_characteristics({})
