"""Design review: requirements evaluated, margins compared against a baseline.

* :func:`~acs.review.review.review_design` -> :class:`~acs.review.review.DesignReview` —
  design, loop analysis on the design plant and the full linear model, hinge-angle sweep,
  linear/nonlinear step, scenario flights and every requirement evaluated
  (:mod:`acs.review.review`);
* :mod:`acs.review.requirements` — how each requirement quantity is evaluated;
* :mod:`acs.review.baseline` — margins against a stored baseline, per-quantity tolerances.

Pure computation: reading designs and writing reports is :mod:`acs.io` / :mod:`acs.report`.
"""
