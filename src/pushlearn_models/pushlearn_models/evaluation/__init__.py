"""Offline evaluation of pushlearn's models (thesis §5.2-5.3).

- ``protocol``: the chapter-5 experiments as data (``RunSpec`` plans; ``RunSpec.to_json``
  is the ``run_info`` text the runners publish, ``parse_run_info`` reads it back).
- ``metrics``: end-of-run errors, pooled mean/std over all and interacting positions,
  move-to-target scoring (Tables 5.6/5.7).
- ``baseline``: the brute-force nearest-neighbour model (Lau et al., §2.3.2).
- ``offline``: ``runs_from_bag`` and the replay of runs into fresh core models;
  ``inprocess``: the same runs straight from the physics core.
- ``results`` / ``report`` / ``cli``: ``results.json``, ``report.md`` and figures;
  the ``evaluate`` command (``scripts/evaluate.sh BAG... --out DIR``).
"""
