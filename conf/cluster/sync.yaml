# In-process loop: no workers, no pickling. For debugging (breakpoints, full tracebacks).
kind: sync
retries: 0
