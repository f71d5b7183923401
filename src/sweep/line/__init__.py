"""Line-section screening (paper §4.2, Fig. 11): line files, screening, running check.

* :mod:`sweep.line.linefile` — the line CSV: reading and one-line validation errors;
* :mod:`sweep.line.synthetic` — the shipped SYNTHETIC ~5 km example line (how it was made);
* :mod:`sweep.line.inputs` — a loaded line (model + ground motions) and cached responses;
* :mod:`sweep.line.screening` — the proposed method along the line (RSI per structure/factor);
* :mod:`sweep.line.check` — the inputs of one running-check case (the car on the moving track);
* :mod:`sweep.report.line` — the Fig. 11-style figure and the agreement table;
* :mod:`sweep.cli.line` — ``railsweep line``.

The running check itself is the ``line`` study of the sweep engine (:mod:`sweep.studies.line`).
"""
