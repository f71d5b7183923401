"""Walking limit lines: ``search=grid`` (every step) and ``search=adaptive`` (stop at the limit).

A *limit line* is the ladder of one study along which the derailment limit is sought: the
amplitude ladder (``step``) of one vehicle-khy-feq-wave (vibration) or speed-shape-angle-
frequency-phase (coupled), the angle ladder of one vehicle-speed-shape (differential). The
limit is the smallest step whose case derails with status ``ok``
(:func:`sweep.analysis.limits.limit_index`; the analysis uses the same function on every store).

``grid`` runs every step. ``adaptive`` finds the same limit with far fewer cases. Derailment
is not strictly monotone along a line: near the limit an isolated derailing step can sit up to
three safe steps below the steady derailing range (seen on the quick preset). So instead of
assuming monotonicity, adaptive assumes and *checks* a weaker rule, A(m) with
``m = ADAPTIVE_MARGIN``: "below the top of the ladder, a derailing step is never followed by
``m`` consecutive safe steps". Under A(m) the smallest derailing step ``L`` is found exactly by

1. starting at a guess (the previous line's limit in the batch, else the middle);
2. galloping (1, 2, 4 ... steps) up from a safe guess to a derailing step, or down from a
   derailing guess to a safe step, and bisecting to the lowest derailing step ``hi`` above a
   safe one (the bisection is only a fast way to a derailing step near the limit; step 3 is
   what makes the answer exact);
3. walking down from the lowest derailing step found until ``m`` consecutive safe steps (or
   step 0) are seen: every derailing step met on the way becomes the new candidate. Under
   A(m) no derailing step can lie below ``m`` consecutive safe steps, so ``L`` is exact.
4. a line without a derailing step is declared safe once its top ``m`` steps are safe.

An evaluated safe step above ``L`` means the line is not monotone (stored as
``monotone=false``; the limit stays exact as long as A(m) holds). Unrun steps are stored with
status ``skipped``; the store records ``limit_index`` and ``monotone`` per line. With a good
guess a line costs ``m + 1`` cases instead of the full ladder.
"""

from __future__ import annotations

from collections.abc import Callable

ADAPTIVE_MARGIN = 4  # consecutive safe steps that close a walk down (largest gap seen on quick: 3)


def _monotone(seen: dict[int, bool], limit: int) -> bool:
    """Evaluated steps at or above ``limit`` all derail (limit -1: none derails)."""
    if limit < 0:
        return not any(seen.values())
    return all(d for i, d in seen.items() if i >= limit)


def walk_line(n: int, evaluate: Callable[[int], bool], search: str = "grid",
              guess: int | None = None, margin: int = ADAPTIVE_MARGIN) -> tuple[int, bool]:
    """Find the smallest derailing step of one line.

    Parameters
    ----------
    n : int
        Number of steps on the line.
    evaluate : callable
        ``evaluate(k) -> bool``: run step ``k`` (0-based) and say whether it derailed (with
        status ok). Called at most once per step.
    search : str
        ``'grid'`` or ``'adaptive'``.
    guess : int, optional
        Where the adaptive walk starts (e.g. the previous line's limit).
    margin : int
        ``m`` of rule A(m) (adaptive only) [1].

    Returns
    -------
    limit : int
        Smallest derailing step, -1 if none.
    monotone : bool
        Every evaluated step at or above the limit derails.
    """
    seen: dict[int, bool] = {}

    def d(i: int) -> bool:
        if i not in seen:
            seen[i] = bool(evaluate(i))
        return seen[i]

    if n <= 0:
        return -1, True
    if search == "grid":
        flags = [d(i) for i in range(n)]
        lim = flags.index(True) if True in flags else -1
        return lim, _monotone(seen, lim)
    if search != "adaptive":
        raise ValueError(f"search={search!r}; valid values are grid, adaptive")
    m = max(1, int(margin))
    g = n // 2 if guess is None else min(max(int(guess), 0), n - 1)
    hi = -1
    if d(g):  # gallop down to a safe step, then bisect up to the lowest derailing one above it
        hi, step = g, 1
        while hi - step >= 0:
            j = hi - step
            if not d(j):
                hi = _bisect(d, j, hi)
                break
            hi, step = j, step * 2
    else:  # gallop up to a derailing step, then bisect down to the lowest one above a safe one
        lo, step = g, 1
        while lo + step < n:
            j = lo + step
            if d(j):
                hi = j
                break
            lo, step = j, step * 2
        if hi < 0 and lo < n - 1 and d(n - 1):
            hi = n - 1
        if hi >= 0:
            hi = _bisect(d, lo, hi)
    if hi < 0:  # nothing derailed so far: the top m steps must be safe
        for k in range(n - 1, max(n - 1 - m, -1), -1):
            if d(k):
                hi = k
                break
        if hi < 0:
            return -1, _monotone(seen, -1)
    limit, safe_run, k = hi, 0, hi - 1
    while k >= 0 and safe_run < m:
        if d(k):
            limit, safe_run = k, 0
        else:
            safe_run += 1
        k -= 1
    return limit, _monotone(seen, limit)


def first_derailing(derails, n: int) -> int:
    """Lowest index of ``range(n)`` at which ``derails(i)`` is true, by bisection on a monotone
    line (the top is run first); -1 when the top does not derail.

    For workflows that walk a ladder outside the stores (the stores' lines use
    :func:`walk_line`, which also checks monotonicity).

    Examples
    --------
    >>> first_derailing(lambda i: i >= 7, 20), first_derailing(lambda i: False, 20)
    (7, -1)
    """
    if n < 1 or not derails(n - 1):
        return -1
    return _bisect(derails, -1, n - 1)


def _bisect(d, lo: int, hi: int) -> int:
    """Lowest derailing step in ``(lo, hi]`` given ``d(lo)`` safe and ``d(hi)`` derailing."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if d(mid):
            hi = mid
        else:
            lo = mid
    return hi
