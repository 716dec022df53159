"""Agents: training, and the scoring harness that scores baselines and trained agents alike.

The harness (``python -m agents.evaluate``) is a few small modules and one package:

* :mod:`agents.suites`: fixed, seeded, versioned scenario suites (``paper``, ``slew``, ``tumble``,
  ``orbital``), generated in code and identical on every machine;
* :mod:`agents.metrics`: per-episode metrics and their aggregates (mean, 95% interval, Wilson
  interval for the success rate);
* :mod:`agents.policies`: the policy registry (baseline names, shipped trained agents, SB3 zips);
* :mod:`agents.evaluate` (a package: results, references, the batched runner, scoring, report,
  validation, cli): ``evaluate(policy, suite)``, the leaderboard and the command line;
  :mod:`agents.plots` draws its figures.

``agents`` is used from the checkout (it is not installed): ``python -m agents.evaluate``.
"""
