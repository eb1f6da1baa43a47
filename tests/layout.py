"""Checks of a figure laid out with fixed margins (no layout engine): every axes, with its
labels, tick labels and colour bar, lies inside the page and no two overlap."""

import itertools

from matplotlib.backends.backend_agg import FigureCanvasAgg

#: Slack of the checks, pixels at the figure's dpi.
SLACK_PX = 1.0


def assert_laid_out(fig, n_axes: int | None = None) -> None:
    """Draw ``fig`` and check it (module docstring); ``n_axes``: how many axes it must have."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    page = fig.bbox
    boxes = [(ax.get_title() or ax.get_label(), ax.get_tightbbox(renderer)) for ax in fig.axes]
    if n_axes is not None:
        assert len(boxes) == n_axes
    for name, box in boxes:
        assert box.x0 >= page.x0 - SLACK_PX and box.y0 >= page.y0 - SLACK_PX, name
        assert box.x1 <= page.x1 + SLACK_PX and box.y1 <= page.y1 + SLACK_PX, name
    for (na, a), (nb, b) in itertools.combinations(boxes, 2):
        overlap_x = min(a.x1, b.x1) - max(a.x0, b.x0)
        overlap_y = min(a.y1, b.y1) - max(a.y0, b.y0)
        assert overlap_x <= SLACK_PX or overlap_y <= SLACK_PX, (na, nb)
