"""Progress bars for long work (tqdm on stderr), one rule for every entry point.

``progress=None`` (the default everywhere) shows a bar only when stderr is a terminal and
the work lasts more than a moment; ``True`` always shows it, ``False`` never (the command
line's ``--quiet``).
"""

from __future__ import annotations

import sys

__all__ = ["progress_bar"]


def progress_bar(progress: bool | None, total: int, desc: str, unit: str, *, delay: float = 1.0):
    """Return a tqdm bar on stderr, or None when progress is not to be shown.

    Parameters
    ----------
    progress : bool or None
        True: show; False: do not; None: show when stderr is a terminal, after `delay`.
    total : int
        Number of units of work.
    desc : str
        Label of the bar.
    unit : str
        Unit name (``'run'``, ``'step'``).
    delay : float, default 1.0
        With ``progress=None``, seconds before the bar appears (short work shows none).

    Returns
    -------
    tqdm.tqdm or None
        The bar; close it when done.
    """
    show = sys.stderr.isatty() if progress is None else bool(progress)
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        unit=unit,
        desc=desc,
        file=sys.stderr,
        delay=delay if progress is None else 0.0,
        leave=True,
    )
